// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_LEVEL_SELECTION_H
#define CGAL_WM_LEVEL_SELECTION_H

/// \file level_selection.h
/// Where a watermark goes (docs/algorithm.md §4): the ladder of levels searched, the analysed
/// original on one level, the key-driven choice of the marked coarse vertices, and the test
/// that singles out vertices responding too weakly to carry a bit in the closed loop.

#include <cgal_wm/defaults.h>
#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/pyramid_levels.h>
#include <cgal_wm/pyramid.h>
#include <cgal_wm/random.h>
#include <cgal_wm/record.h>
#include <cgal_wm/statistics.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// The levels an embedding may use, finest first, and the level the pyramid must reach.
struct Level_ladder {
  /// Candidate watermark levels (vertex counts), finest first.
  std::vector<std::size_t> levels;
  /// The coarsest level the pyramid is built down to.
  std::size_t pyramid_vertices = 0;
};

/// \ingroup cgal_wm_watermark
/// The level ladder of a mesh of `n` vertices. With `coarse_vertices == 0` it is N/4, 0.8·N/4,
/// 0.8²·N/4, … down to N/64 but at least 16 vertices (`defaults::ladder_*`), and the pyramid
/// reaches that bottom; otherwise it is the single level `coarse_vertices`.
/// \pre `n >= defaults::min_mesh_vertices` (not checked here)
/// \throws Invalid_mesh_error if `coarse_vertices` is not 0 and not in `[4, n)`.
inline Level_ladder watermark_level_ladder(std::size_t n, std::size_t coarse_vertices = 0)
{
  Level_ladder ladder;
  if (coarse_vertices) {
    if (coarse_vertices >= n || coarse_vertices < 4)
      throw Invalid_mesh_error("cgal_wm: the watermark level must have between 4 and " + std::to_string(n - 1) +
                               " vertices");
    ladder.pyramid_vertices = coarse_vertices;
    ladder.levels.push_back(coarse_vertices);
    return ladder;
  }
  ladder.pyramid_vertices = std::max<std::size_t>(defaults::ladder_min_vertices, n / defaults::ladder_bottom_divisor);
  for (double r = double(n) / double(defaults::ladder_top_divisor); r >= double(ladder.pyramid_vertices);
       r *= defaults::ladder_ratio)
    ladder.levels.push_back(std::size_t(r));
  if (ladder.levels.empty()) ladder.levels.push_back(ladder.pyramid_vertices);
  return ladder;
}

/// \ingroup cgal_wm_watermark
/// The original analysed down to one level of its pyramid: the coarse positions, and on the
/// level mesh each present vertex's 1-ring and shortest edge. Everything but `analysis()` is
/// computed in the constructor.
///
/// Thread safety: all members are const; `analysis()` computes the details once, under
/// `std::call_once`, so a level may be shared by threads. The pyramid must outlive the level.
template <typename Kernel>
class Watermark_level {
public:
  using Point_3 = typename Kernel::Point_3;
  using Index = internal::Index;

  /// Analyses `pyramid.original_positions()` down to `n` vertices.
  /// \pre `pyramid.coarse_vertex_count() <= n <= pyramid.fine_vertex_count()`
  Watermark_level(const Mesh_pyramid<Kernel>& pyramid, std::size_t n)
      : Watermark_level(pyramid, n,
                        internal::Level_walk<Mesh_pyramid<Kernel>>(pyramid).rings(pyramid.steps_to(n), pyramid.vertices_at(n)))
  {
  }

  /// \cond SKIP_IN_MANUAL
  // The same, with the level's 1-rings given (internal::Level_walk::rings(), from a walk the
  // levels of one search share).
  Watermark_level(const Mesh_pyramid<Kernel>& pyramid, std::size_t n, std::vector<std::vector<Index>> rings)
      : pyramid_(&pyramid), n_(n), coarse_(pyramid.replay(pyramid.original_positions(), n)),
        present_(pyramid.vertices_at(n))
  {
    const std::size_t N = pyramid.fine_vertex_count();
    CGAL_precondition(rings.size() == N);
    min_edge_.assign(present_.size(), 0.);
    row_.assign(N, absent);
    // the rings of the present vertices only, one after the other in present() order
    std::size_t entries = 0;
    for (const Index v : present_) entries += rings[v].size();
    ring_vertex_.reserve(entries);
    ring_begin_.reserve(present_.size() + 1);
    ring_begin_.push_back(0);
    for (std::size_t i = 0; i < present_.size(); ++i) {
      const Index v = present_[i];
      row_[v] = Index(i);
      double lm = std::numeric_limits<double>::infinity();
      for (Index u : rings[v]) lm = std::min(lm, std::sqrt(CGAL::to_double(CGAL::squared_distance(coarse_[v], coarse_[u]))));
      min_edge_[i] = std::isfinite(lm) ? lm : 0.;
      ring_vertex_.insert(ring_vertex_.end(), rings[v].begin(), rings[v].end());
      ring_begin_.push_back(ring_vertex_.size());
    }
  }
  /// \endcond

  /// The level, as a vertex count.
  std::size_t vertex_count() const { return n_; }
  /// The pyramid analysed.
  const Mesh_pyramid<Kernel>& pyramid() const { return *pyramid_; }
  /// The original's analysed positions (one per fine vertex; see `Mesh_pyramid::replay()`).
  const std::vector<Point_3>& coarse_positions() const { return coarse_; }
  /// The vertices present on the level, in the order of the level mesh.
  const std::vector<Index>& present() const { return present_; }
  /// A 1-ring: a range of vertex indices (`begin()`, `end()`, `size()`, `empty()`,
  /// `operator[]`), valid as long as the level.
  class Ring {
  public:
    Ring() = default;
    Ring(const Index* first, const Index* last) : first_(first), last_(last) {}
    const Index* begin() const { return first_; }
    const Index* end() const { return last_; }
    std::size_t size() const { return std::size_t(last_ - first_); }
    bool empty() const { return first_ == last_; }
    Index operator[](std::size_t i) const { return first_[i]; }

  private:
    const Index* first_ = nullptr;
    const Index* last_ = nullptr;
  };
  /// The 1-ring of `v` on the level mesh, in increasing index order (empty for a vertex not
  /// present). The rings of the present vertices are stored one after the other, so a level
  /// holds no per-vertex container.
  Ring ring(Index v) const
  {
    const std::ptrdiff_t r = row(v);
    if (r < 0) return Ring();
    const Index* base = ring_vertex_.data();
    return Ring(base + ring_begin_[std::size_t(r)], base + ring_begin_[std::size_t(r) + 1]);
  }
  /// The length of the shortest level edge at `v` (0 for a vertex not present).
  double min_edge(Index v) const
  {
    const std::ptrdiff_t r = row(v);
    return r < 0 ? 0. : min_edge_[std::size_t(r)];
  }
  /// The position of `v` in `present()`, or -1.
  std::ptrdiff_t row(Index v) const { return row_[v] == absent ? -1 : std::ptrdiff_t(row_[v]); }

  /// The original's analysis down to this level, with details; computed on first use, once.
  const Pyramid_analysis<Kernel>& analysis() const
  {
    std::call_once(analysis_once_, [this] { analysis_ = pyramid_->analyze(pyramid_->original_positions(), n_); });
    return analysis_;
  }

private:
  const Mesh_pyramid<Kernel>* pyramid_;
  std::size_t n_;
  std::vector<Point_3> coarse_;
  std::vector<Index> present_;
  std::vector<std::size_t> ring_begin_; // present vertex i's ring: [ring_begin_[i], ring_begin_[i + 1])
  std::vector<Index> ring_vertex_;
  std::vector<double> min_edge_; // per present vertex, in present() order
  static constexpr Index absent = std::numeric_limits<Index>::max();
  std::vector<Index> row_; // position in present(), or `absent`
  mutable std::once_flag analysis_once_;
  mutable Pyramid_analysis<Kernel> analysis_;
};

/// \ingroup cgal_wm_watermark
/// The coarse vertices chosen to carry bits.
struct Vertex_selection {
  /// The marked vertices in bit order (three bits each, x, y, z; the last one possibly fewer).
  std::vector<Marked_vertex> marked;
  /// The bits they carry: `min(bits asked, 3 * marked.size())`.
  std::size_t fitting_bits = 0;
};

/// \ingroup cgal_wm_watermark
/// Chooses the vertices to carry `bits` bits on `level`: the present vertices whose shortest
/// edge is longer than `min_edge`, in increasing index order, shuffled by the key's "order"
/// stream, then taken greedily with their 1-rings excluded, so that no two marked vertices
/// are neighbours; vertices flagged in `banned` (one flag per fine vertex) are skipped.
template <typename Kernel>
Vertex_selection select_marked_vertices(const Watermark_level<Kernel>& level, const std::string& key,
                                        std::size_t bits, double min_edge, const std::vector<char>* banned = nullptr)
{
  using Index = internal::Index;
  Vertex_selection s;
  std::vector<Index> candidates;
  for (Index v : level.present())
    if (level.min_edge(v) > min_edge) candidates.push_back(v);
  Keyed_generator g(key, "order");
  g.shuffle(candidates);
  std::vector<char> blocked(level.pyramid().fine_vertex_count(), 0);
  const std::size_t want = (bits + 2) / 3;
  for (Index v : candidates) {
    if (s.marked.size() == want) break;
    if (blocked[v] || (banned && (*banned)[v])) continue;
    blocked[v] = 1;
    for (Index u : level.ring(v)) blocked[u] = 1;
    s.marked.push_back({v, level.min_edge(v), 3});
  }
  s.fitting_bits = std::min(bits, 3 * s.marked.size());
  if (!s.marked.empty()) s.marked.back().bits = unsigned(s.fitting_bits - 3 * (s.marked.size() - 1));
  return s;
}

/// \ingroup cgal_wm_watermark
/// The weak responders among marked vertices, given each one's own coarse response (the
/// diagonal of the closed loop's response matrix): those below
/// `defaults::weak_response_fraction` (a quarter) of the median response. A vertex's
/// presmoothing replaces its value by a combination of its neighbours, so for a few vertices
/// a coarse edit barely reaches the re-analysed level; carrying a bit there would take huge
/// offsets. Returns their positions in `own_response`, in increasing order.
inline std::vector<std::size_t> weak_responders(const std::vector<double>& own_response)
{
  std::vector<std::size_t> weak;
  if (own_response.empty()) return weak;
  const double limit = defaults::weak_response_fraction * internal::median_of(own_response);
  for (std::size_t j = 0; j < own_response.size(); ++j)
    if (own_response[j] < limit) weak.push_back(j);
  return weak;
}

} // namespace cgal_wm

#endif // CGAL_WM_LEVEL_SELECTION_H
