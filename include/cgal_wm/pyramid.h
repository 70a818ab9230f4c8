// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_PYRAMID_H
#define CGAL_WM_PYRAMID_H

/// \file pyramid.h
/// The Burt–Adelson mesh pyramid: a progressive sequence of half-edge collapses ordered by
/// Garland–Heckbert quadrics, with Guskov's non-uniform relaxation as presmoothing and
/// subdivision operator and details in local frames (docs/algorithm.md §3).
///
/// Vertices are named by their index in the order of `vertices(tm)` of the mesh the pyramid
/// was built from; positions are passed around as `std::vector<Point_3>` in that order. A level
/// is named by its number of vertices: level `fine_vertex_count()` is the input,
/// level `coarse_vertex_count()` the coarsest.

#include <cgal_wm/defaults.h>
#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/collapse_policies.h>
#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/internal/named_parameters.h>
#include <cgal_wm/relaxation.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Kernel_traits.h>
#include <CGAL/Named_function_parameters.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Edge_collapse_visitor_base.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_pyramid Pyramid
/// Multiresolution analysis, synthesis and filtering of triangle meshes.

/// \ingroup cgal_wm_pyramid
/// The result of analysing positions down to some level of a `Mesh_pyramid`.
template <typename Kernel>
struct Pyramid_analysis {
  using Point_3 = typename Kernel::Point_3;
  using Vector_3 = typename Kernel::Vector_3;
  /// The level reached, as a vertex count.
  std::size_t level = 0;
  /// One position per fine vertex. Vertices present at `level` hold their analysed
  /// (presmoothed) position there; a vertex removed on the way holds its position at the level
  /// where it was removed, which synthesis never reads.
  std::vector<Point_3> positions;
  /// The details of the steps above `level`, one per row of each step (see
  /// `Mesh_pyramid::step_rows()`), in local-frame coordinates (tangent, bitangent, normal).
  std::vector<Vector_3> details;
};

template <typename Kernel>
class Mesh_pyramid;

namespace internal {
template <typename Kernel, typename TriangleMesh, typename NamedParameters>
Mesh_pyramid<Kernel> build_pyramid_impl(const TriangleMesh& tm, std::size_t coarse_vertices,
                                        const NamedParameters& np);
} // namespace internal

/// \ingroup cgal_wm_pyramid
/// A recorded Burt–Adelson pyramid: the collapse sequence and every relaxation weight it
/// needs, computed once from the positions of the mesh it was built from.
///
/// Every analysis with a pyramid is the same fixed linear operator on positions (plus the
/// detail computation in local frames): this is what lets detection replay the original's
/// pyramid on a suspect mesh. Build one with `build_pyramid()`.
///
/// \tparam Kernel a CGAL kernel with `double`-convertible coordinates (default `Epick`)
template <typename Kernel = CGAL::Exact_predicates_inexact_constructions_kernel>
class Mesh_pyramid {
public:
  using Point_3 = typename Kernel::Point_3;
  using Vector_3 = typename Kernel::Vector_3;
  using Index = internal::Index;
  using Face = internal::Face_indices;
  using Analysis = Pyramid_analysis<Kernel>;

  /// One half-edge collapse: vertex `removed` (the paper's n) goes into its neighbour
  /// `survivor` (m), which keeps its position.
  struct Step {
    Index removed;
    Index survivor;
  };

  Mesh_pyramid() = default;

  /// Number of vertices of the input mesh.
  std::size_t fine_vertex_count() const { return original_.size(); }
  /// Number of vertices of the coarsest level.
  std::size_t coarse_vertex_count() const { return original_.size() - steps_.size(); }
  /// Number of collapses, `fine_vertex_count() - coarse_vertex_count()`.
  std::size_t number_of_steps() const { return steps_.size(); }
  /// The collapses, finest first: step `s` takes level `fine_vertex_count() - s` to the level
  /// below.
  const std::vector<Step>& steps() const { return steps_; }
  /// The rows of step `s`, as `[first, last)` into the weight rows: the first row is the
  /// removed vertex, the others its 1-ring on the finer level of the step.
  std::pair<std::size_t, std::size_t> step_rows(std::size_t s) const
  {
    return {step_row_begin_[s], step_row_begin_[s + 1]};
  }
  /// The vertex of a weight row.
  Index row_vertex(std::size_t r) const { return row_vertex_[r]; }
  /// The relaxation weights of a row: `(vertex, weight)` pairs computed on the finer level of
  /// the step, from the original positions.
  std::vector<std::pair<Index, double>> row_weights(std::size_t r) const
  {
    std::vector<std::pair<Index, double>> out;
    for (std::size_t e = row_begin_[r]; e < row_begin_[r + 1]; ++e) out.emplace_back(entry_vertex_[e], entry_weight_[e]);
    return out;
  }
  /// Total number of weight rows (and of details of a complete analysis).
  std::size_t number_of_rows() const { return row_vertex_.size(); }

  /// The positions of the input mesh.
  const std::vector<Point_3>& original_positions() const { return original_; }
  /// The faces of the input mesh as vertex-index triples.
  const std::vector<Face>& fine_faces() const { return fine_faces_; }
  /// The faces of the coarsest level.
  const std::vector<Face>& coarse_faces() const { return coarse_faces_; }
  /// The analysis of the input mesh down to the coarsest level, computed at build time.
  const Analysis& original_analysis() const { return original_analysis_; }

  /// Number of steps between the input and `level`; throws `Mismatch_error` when the pyramid
  /// has no such level.
  std::size_t steps_to(std::size_t level) const
  {
    if (level < coarse_vertex_count() || level > fine_vertex_count())
      throw Mismatch_error("cgal_wm: level " + std::to_string(level) + " is not in the pyramid [" +
                           std::to_string(coarse_vertex_count()) + ", " +
                           std::to_string(fine_vertex_count()) + "]");
    return fine_vertex_count() - level;
  }

  /// `true` when vertex `v` is present at `level`.
  bool is_present(Index v, std::size_t level) const
  {
    return removal_step_[v] >= steps_to(level);
  }
  /// The vertices present at `level`, in increasing index order.
  std::vector<Index> vertices_at(std::size_t level) const
  {
    const std::size_t s = steps_to(level);
    std::vector<Index> out;
    out.reserve(level);
    for (Index v = 0; v < removal_step_.size(); ++v)
      if (removal_step_[v] >= s) out.push_back(v);
    return out;
  }

  /// Analyses `fine` (one position per fine vertex) down to `level` with the recorded
  /// sequence and weights: presmoothing, downsampling, subdivision and details at every step.
  /// \pre `fine.size() == fine_vertex_count()` (else `Mismatch_error`)
  Analysis analyze(const std::vector<Point_3>& fine, std::size_t level) const
  {
    return run_analysis(fine, level, true);
  }
  /// Same as `analyze(fine, coarse_vertex_count())`.
  Analysis analyze(const std::vector<Point_3>& fine) const { return analyze(fine, coarse_vertex_count()); }

  /// Replays the original's analysis on `fine` down to `level` without computing details:
  /// the returned positions at `level` are a linear function of `fine`, directly comparable
  /// vertex by vertex with those of the original. Detection uses this.
  /// \pre `fine.size() == fine_vertex_count()` (else `Mismatch_error`)
  std::vector<Point_3> replay(const std::vector<Point_3>& fine, std::size_t level) const
  {
    return run_analysis(fine, level, false).positions;
  }
  /// Same as `replay(fine, coarse_vertex_count())`.
  std::vector<Point_3> replay(const std::vector<Point_3>& fine) const { return replay(fine, coarse_vertex_count()); }

  /// Synthesises the fine positions from an analysis (possibly edited: moved coarse
  /// positions, scaled details). Synthesis of an unmodified analysis reproduces the analysed
  /// positions up to rounding.
  /// \pre `a` comes from this pyramid (else `Mismatch_error`)
  std::vector<Point_3> synthesize(const Analysis& a) const
  {
    const std::size_t S = steps_to(a.level);
    if (a.positions.size() != fine_vertex_count() || a.details.size() != step_row_begin_[S])
      throw Mismatch_error("cgal_wm: the analysis does not belong to this pyramid");
    std::vector<P3> s(a.positions.size());
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = internal::to_array(a.positions[i]);
    std::vector<P3> q;
    for (std::size_t st = S; st-- > 0;) {
      subdivide(st, s, q);
      const Frame F = frame(st, s);
      const std::size_t r0 = step_row_begin_[st], r1 = step_row_begin_[st + 1];
      for (std::size_t r = r0; r < r1; ++r) {
        const Vector_3& d = a.details[r];
        const double dx = CGAL::to_double(d.x()), dy = CGAL::to_double(d.y()), dz = CGAL::to_double(d.z());
        P3& out = s[row_vertex_[r]];
        for (int c = 0; c < 3; ++c) out[c] = q[r - r0][c] + F[0][c] * dx + F[1][c] * dy + F[2][c] * dz;
      }
    }
    std::vector<Point_3> out;
    out.reserve(s.size());
    for (const auto& p : s) out.emplace_back(p[0], p[1], p[2]);
    return out;
  }

  /// \name Linear operators on multi-channel scalar signals
  /// Both act in place on `values`, `channels` doubles per fine vertex (vertex-major). They are
  /// the linear parts of the pyramid: presmoothing only (`replay_channels`) and subdivision
  /// with zero details (`subdivide_channels`); with one channel per coordinate, replay gives
  /// the same numbers as `replay()`. The watermark embedding uses them to compute how a coarse
  /// edit reaches the re-analysed coarse level.
  /// @{

  /// Presmoothing of every step from the finest level down to `level`.
  void replay_channels(std::vector<double>& values, std::size_t channels, std::size_t level) const
  {
    const std::size_t S = steps_to(level);
    if (values.size() != channels * fine_vertex_count())
      throw Mismatch_error("cgal_wm: signal size does not match the pyramid");
    std::vector<double> tmp;
    for (std::size_t st = 0; st < S; ++st) {
      const std::size_t r0 = step_row_begin_[st], r1 = step_row_begin_[st + 1];
      tmp.assign((r1 - r0) * channels, 0.);
      for (std::size_t r = r0 + 1; r < r1; ++r) {
        double* out = &tmp[(r - r0) * channels];
        for (std::size_t e = row_begin_[r]; e < row_begin_[r + 1]; ++e) {
          const double w = entry_weight_[e];
          const double* in = &values[std::size_t(entry_vertex_[e]) * channels];
          for (std::size_t c = 0; c < channels; ++c) out[c] += w * in[c];
        }
      }
      for (std::size_t r = r0 + 1; r < r1; ++r)
        std::copy(&tmp[(r - r0) * channels], &tmp[(r - r0) * channels] + channels,
                  &values[std::size_t(row_vertex_[r]) * channels]);
    }
  }

  /// Synthesis with all details zero from `level` up to the finest level.
  void subdivide_channels(std::vector<double>& values, std::size_t channels, std::size_t level) const
  {
    const std::size_t S = steps_to(level);
    if (values.size() != channels * fine_vertex_count())
      throw Mismatch_error("cgal_wm: signal size does not match the pyramid");
    std::vector<double> q;
    for (std::size_t st = S; st-- > 0;) {
      const std::size_t r0 = step_row_begin_[st], r1 = step_row_begin_[st + 1];
      const Index n = row_vertex_[r0];
      q.assign((r1 - r0) * channels, 0.);
      for (std::size_t e = row_begin_[r0]; e < row_begin_[r0 + 1]; ++e) {
        const double w = entry_weight_[e];
        const double* in = &values[std::size_t(entry_vertex_[e]) * channels];
        for (std::size_t c = 0; c < channels; ++c) q[c] += w * in[c];
      }
      for (std::size_t r = r0 + 1; r < r1; ++r) {
        double* out = &q[(r - r0) * channels];
        for (std::size_t e = row_begin_[r]; e < row_begin_[r + 1]; ++e) {
          const double w = entry_weight_[e];
          const double* in = entry_vertex_[e] == n ? &q[0] : &values[std::size_t(entry_vertex_[e]) * channels];
          for (std::size_t c = 0; c < channels; ++c) out[c] += w * in[c];
        }
      }
      for (std::size_t r = r0; r < r1; ++r)
        std::copy(&q[(r - r0) * channels], &q[(r - r0) * channels] + channels,
                  &values[std::size_t(row_vertex_[r]) * channels]);
    }
  }
  /// @}

private:
  using P3 = std::array<double, 3>;
  using Frame = std::array<P3, 3>; // tangent, bitangent, normal

  template <typename K, typename TM, typename NP>
  friend Mesh_pyramid<K> internal::build_pyramid_impl(const TM&, std::size_t, const NP&);

  Analysis run_analysis(const std::vector<Point_3>& fine, std::size_t level, bool with_details) const
  {
    if (fine.size() != fine_vertex_count())
      throw Mismatch_error("cgal_wm: " + std::to_string(fine.size()) + " positions given to a pyramid of " +
                           std::to_string(fine_vertex_count()) + " vertices");
    const std::size_t S = steps_to(level);
    std::vector<P3> s(fine.size());
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = internal::to_array(fine[i]);
    Analysis a;
    a.level = level;
    if (with_details) a.details.resize(step_row_begin_[S]);
    std::vector<P3> before, smoothed, q;
    for (std::size_t st = 0; st < S; ++st) {
      const std::size_t r0 = step_row_begin_[st], r1 = step_row_begin_[st + 1];
      before.resize(r1 - r0);
      smoothed.resize(r1 - r0);
      for (std::size_t r = r0; r < r1; ++r) before[r - r0] = s[row_vertex_[r]];
      // 1. presmooth the 1-ring (Jacobi: every row reads level-n values)
      for (std::size_t r = r0 + 1; r < r1; ++r) smoothed[r - r0] = apply_row(r, s);
      for (std::size_t r = r0 + 1; r < r1; ++r) s[row_vertex_[r]] = smoothed[r - r0];
      if (!with_details) continue;
      // 2.-3. downsample (implicit: the removed vertex is no longer read) and subdivide
      subdivide(st, s, q);
      // 4. details in the local frame of level n-1
      const Frame F = frame(st, s);
      for (std::size_t r = r0; r < r1; ++r) {
        const P3 d = internal::sub(before[r - r0], q[r - r0]);
        a.details[r] = Vector_3(internal::dot(F[0], d), internal::dot(F[1], d), internal::dot(F[2], d));
      }
    }
    a.positions.reserve(s.size());
    for (const auto& p : s) a.positions.emplace_back(p[0], p[1], p[2]);
    return a;
  }

  P3 apply_row(std::size_t r, const std::vector<P3>& s) const
  {
    P3 acc{{0., 0., 0.}};
    for (std::size_t e = row_begin_[r]; e < row_begin_[r + 1]; ++e) {
      const P3& p = s[entry_vertex_[e]];
      const double w = entry_weight_[e];
      acc[0] += w * p[0];
      acc[1] += w * p[1];
      acc[2] += w * p[2];
    }
    return acc;
  }

  // Subdivision of step st from level n-1 values `s` (the removed vertex's entry is not read):
  // q_n from its stencil, then every 1-ring row with q_n in place of the removed vertex.
  void subdivide(std::size_t st, const std::vector<P3>& s, std::vector<P3>& q) const
  {
    const std::size_t r0 = step_row_begin_[st], r1 = step_row_begin_[st + 1];
    const Index n = row_vertex_[r0];
    q.resize(r1 - r0);
    q[0] = apply_row(r0, s);
    for (std::size_t r = r0 + 1; r < r1; ++r) {
      P3 acc{{0., 0., 0.}};
      for (std::size_t e = row_begin_[r]; e < row_begin_[r + 1]; ++e) {
        const double w = entry_weight_[e];
        const P3& p = entry_vertex_[e] == n ? q[0] : s[entry_vertex_[e]];
        acc[0] += w * p[0];
        acc[1] += w * p[1];
        acc[2] += w * p[2];
      }
      q[r - r0] = acc;
    }
  }

  // Local frame of step st at the survivor, from level n-1 data only: area-weighted normal of
  // its faces on level n-1 and the tangent towards the first recorded neighbour. Fallbacks for
  // degenerate neighbourhoods: the world frame when the normal vanishes, the world axis least
  // aligned with the normal when the tangent does.
  Frame frame(std::size_t st, const std::vector<P3>& s) const
  {
    const P3& pm = s[steps_[st].survivor];
    P3 n{{0., 0., 0.}};
    double scale = 0.;
    for (std::size_t k = frame_begin_[st]; k < frame_begin_[st + 1]; k += 2) {
      const P3 a = internal::sub(s[frame_vertex_[k]], pm), b = internal::sub(s[frame_vertex_[k + 1]], pm);
      n[0] += a[1] * b[2] - a[2] * b[1];
      n[1] += a[2] * b[0] - a[0] * b[2];
      n[2] += a[0] * b[1] - a[1] * b[0];
      scale += internal::dot(a, a) + internal::dot(b, b);
    }
    Frame F;
    const double ln = internal::norm(n);
    if (!(ln > 1e-12 * scale)) {
      F[0] = {{1., 0., 0.}};
      F[1] = {{0., 1., 0.}};
      F[2] = {{0., 0., 1.}};
      return F;
    }
    for (int c = 0; c < 3; ++c) n[c] /= ln;
    P3 t = frame_begin_[st] < frame_begin_[st + 1] ? internal::sub(s[frame_vertex_[frame_begin_[st]]], pm) : P3{{0., 0., 0.}};
    auto project = [&](P3 v) {
      const double d = internal::dot(v, n);
      for (int c = 0; c < 3; ++c) v[c] -= d * n[c];
      return v;
    };
    t = project(t);
    double lt = internal::norm(t);
    if (!(lt > 1e-6 * std::sqrt(scale))) {
      P3 axis{{0., 0., 0.}};
      int c = 0;
      for (int k = 1; k < 3; ++k)
        if (std::abs(n[k]) < std::abs(n[c])) c = k;
      axis[c] = 1.;
      t = project(axis);
      lt = internal::norm(t);
    }
    for (int c = 0; c < 3; ++c) t[c] /= lt;
    F[0] = t;
    F[1] = {{n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2], n[0] * t[1] - n[1] * t[0]}};
    F[2] = n;
    return F;
  }

  std::vector<Point_3> original_;
  std::vector<Face> fine_faces_, coarse_faces_;
  std::vector<Step> steps_;
  std::vector<std::size_t> removal_step_; // step that removes each vertex; number_of_steps() if never
  // weight rows in compressed form
  std::vector<std::size_t> step_row_begin_{0};
  std::vector<Index> row_vertex_;
  std::vector<std::size_t> row_begin_{0};
  std::vector<Index> entry_vertex_;
  std::vector<double> entry_weight_;
  // faces around the survivor on level n-1, as (b, a) pairs with the normal (b - m) x (a - m)
  std::vector<std::size_t> frame_begin_{0};
  std::vector<Index> frame_vertex_;
  Analysis original_analysis_;
};

namespace internal {

template <typename SM, typename IdMap, typename Pyramid_data>
struct Pyramid_recorder : CGAL::Surface_mesh_simplification::Edge_collapse_visitor_base<SM> {
  // Copied by value into edge_collapse: all state lives behind the pointers.
  Pyramid_data* data;
  std::size_t* current_vertices;
  IdMap ids;
  Relaxation_options options;
  Index survivor = 0;
  bool* missed_collapse; // a collapse reported without OnCollapsing

  using vertex_descriptor = typename boost::graph_traits<SM>::vertex_descriptor;

  template <typename Profile, typename Point>
  void OnCollapsing(const Profile& p, const boost::optional<Point>& placement)
  {
    const SM& sm = p.surface_mesh();
    // A placement at p0 keeps v0's position (and identity) on v1's handle: v1 is the one
    // removed. See docs/algorithm.md §3 and CGAL_NOTES on the surviving handle.
    const bool keep_v0 = (*placement == p.p0());
    const vertex_descriptor removed = keep_v0 ? p.v1() : p.v0();
    const vertex_descriptor kept = keep_v0 ? p.v0() : p.v1();
    data->begin_step(get(ids, removed), get(ids, kept));
    std::vector<std::pair<vertex_descriptor, double>>& row = data->scratch;
    const auto vpm = p.vertex_point_map();
    relaxation_weights(removed, sm, vpm, options, row);
    if (row.size() == 1 && row[0].first == removed) {
      // The removed vertex has no usable difference: subdivide it as its 1-ring average,
      // since it has no value of its own on the coarser level.
      row.clear();
      for (auto u : CGAL::vertices_around_target(removed, sm)) row.emplace_back(u, 1.);
      for (auto& e : row) e.second = 1. / double(row.size());
    }
    data->add_row(get(ids, removed), row, ids);
    for (auto u : CGAL::vertices_around_target(removed, sm)) {
      relaxation_weights(u, sm, vpm, options, row);
      data->add_row(get(ids, u), row, ids);
    }
    survivor = get(ids, kept);
    *missed_collapse = false;
    pending = true;
  }

  template <typename Profile>
  void OnCollapsed(const Profile& p, const vertex_descriptor& v_kept)
  {
    if (!pending) {
      *missed_collapse = true;
      return;
    }
    pending = false;
    const SM& sm = p.surface_mesh();
    put(ids, v_kept, survivor);
    for (auto h : CGAL::halfedges_around_target(v_kept, sm)) {
      if (CGAL::is_border(h, sm)) continue;
      // face (a, m, b) with h: a -> m and next(h): m -> b
      data->add_frame_pair(get(ids, target(next(h, sm), sm)), get(ids, source(h, sm)));
    }
    data->end_step();
    --*current_vertices;
  }

  bool pending = false;
};

// build_pyramid() with the point kernel given: its implementation, and the constructor of
// Mesh_pyramid (the only function that fills one).
template <typename Kernel, typename TriangleMesh, typename NamedParameters>
Mesh_pyramid<Kernel> build_pyramid_impl(const TriangleMesh& tm, std::size_t coarse_vertices,
                                        const NamedParameters& np)
{
  namespace SMS = CGAL::Surface_mesh_simplification;
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  using WK = CGAL::Exact_predicates_inexact_constructions_kernel;
  using SM = CGAL::Surface_mesh<WK::Point_3>;
  using Pyramid = Mesh_pyramid<Kernel>;
  using Index = internal::Index;

  internal::check_input_mesh(tm);
  const auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                                    get_const_property_map(CGAL::vertex_point, tm));
  const auto vim = internal::make_vertex_indices(tm);

  Pyramid pyr;
  pyr.original_ = internal::read_positions<TriangleMesh, decltype(vpm), typename Kernel::Point_3>(tm, vpm);
  pyr.fine_faces_ = internal::read_faces(tm, vim);
  const std::size_t N = pyr.original_.size();
  if (coarse_vertices == 0 || coarse_vertices >= N)
    throw Invalid_mesh_error("cgal_wm: the coarse level must have between 1 and " + std::to_string(N - 1) +
                             " vertices for this mesh of " + std::to_string(N) + " vertices (asked: " +
                             std::to_string(coarse_vertices) + ")");

  std::vector<WK::Point_3> wpoints;
  wpoints.reserve(N);
  for (const auto& p : pyr.original_) wpoints.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
  SM sm = internal::make_surface_mesh(wpoints, pyr.fine_faces_);
  for (auto e : edges(sm))
    if (sm.point(source(e, sm)) == sm.point(target(e, sm)))
      throw Invalid_mesh_error("cgal_wm: the mesh has zero-length edges; merge the duplicated vertices "
                               "first (e.g. CGAL::Polygon_mesh_processing::remove_degenerate_edges)");

  using Id_map = SM::Property_map<SM::Vertex_index, Index>;
  Id_map ids = sm.add_property_map<SM::Vertex_index, Index>("v:cgal_wm_id", 0).first;
  for (auto v : vertices(sm)) put(ids, v, Index(v.idx()));

  // Recording sink, filled by the visitor.
  struct Data {
    Pyramid* p;
    std::vector<std::pair<SM::Vertex_index, double>> scratch;
    void begin_step(Index removed, Index survivor)
    {
      p->steps_.push_back({removed, survivor});
    }
    void add_row(Index v, const std::vector<std::pair<SM::Vertex_index, double>>& row, const Id_map& idm)
    {
      p->row_vertex_.push_back(v);
      for (const auto& [u, w] : row) {
        p->entry_vertex_.push_back(get(idm, u));
        p->entry_weight_.push_back(w);
      }
      p->row_begin_.push_back(p->entry_vertex_.size());
    }
    void add_frame_pair(Index b, Index a)
    {
      p->frame_vertex_.push_back(b);
      p->frame_vertex_.push_back(a);
    }
    void end_step()
    {
      p->step_row_begin_.push_back(p->row_vertex_.size());
      p->frame_begin_.push_back(p->frame_vertex_.size());
    }
  } data{&pyr, {}};

  const double min_angle_deg = choose_parameter(get_parameter(np, internal_np::min_triangle_angle), defaults::min_triangle_angle);
  const double max_normal_deg = choose_parameter(get_parameter(np, internal_np::max_normal_change), defaults::max_normal_change);
  internal::Quality_filter filter;
  filter.cos_min_angle = std::cos(min_angle_deg * M_PI / 180.);
  filter.cos_max_normal_change = std::cos(max_normal_deg * M_PI / 180.);

  std::size_t current = N;
  bool missed = false;
  SMS::GarlandHeckbert_plane_policies<SM, WK> gh(sm);
  internal::Half_edge_placement<SMS::GarlandHeckbert_plane_policies<SM, WK>> placement{&gh, !CGAL::is_closed(sm)};
  {
    // About 7 rows of 12 weights per step on a typical mesh; reserving avoids regrowth.
    const std::size_t S = N - coarse_vertices;
    pyr.steps_.reserve(S);
    pyr.step_row_begin_.reserve(S + 1);
    pyr.frame_begin_.reserve(S + 1);
    pyr.row_vertex_.reserve(8 * S);
    pyr.row_begin_.reserve(8 * S + 1);
    pyr.entry_vertex_.reserve(90 * S);
    pyr.entry_weight_.reserve(90 * S);
    pyr.frame_vertex_.reserve(14 * S);
  }
  internal::Vertex_count_stop stop{&current, coarse_vertices};
  internal::Pyramid_recorder<SM, decltype(ids), Data> visitor;
  visitor.data = &data;
  visitor.current_vertices = &current;
  visitor.ids = ids;
  visitor.options = internal::relaxation_options(np);
  visitor.options.may_have_border = !CGAL::is_closed(sm); // collapses never open a closed mesh
  visitor.missed_collapse = &missed;

  SMS::edge_collapse(sm, stop,
                     CGAL::parameters::get_cost(gh).get_placement(placement).filter(filter).visitor(visitor));
  if (missed)
    throw Invalid_mesh_error("cgal_wm: the simplification collapsed an edge outside the recorded sequence "
                             "(zero-length edge); clean the mesh first");

  for (auto f : faces(sm)) {
    internal::Face_indices t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(halfedge(f, sm), sm)) t[k++] = get(ids, v);
    pyr.coarse_faces_.push_back(t);
  }
  pyr.removal_step_.assign(N, pyr.steps_.size());
  for (std::size_t s = 0; s < pyr.steps_.size(); ++s) pyr.removal_step_[pyr.steps_[s].removed] = s;
  pyr.original_analysis_ = pyr.analyze(pyr.original_);
  return pyr;
}

} // namespace internal

/// \ingroup cgal_wm_pyramid
/// Builds the Burt–Adelson pyramid of `tm` down to `coarse_vertices` vertices.
///
/// The collapses are half-edge collapses chosen by CGAL's `edge_collapse` with the
/// Garland–Heckbert plane quadric cost evaluated at the kept endpoint; collapses that would
/// fold a triangle or create a needle or cap (see the named parameters) are refused. When the
/// refusals leave no collapsible edge before the requested level, the pyramid stops there:
/// check `coarse_vertex_count()`. The relaxation weights of every step are computed on the
/// finer mesh of the step from the input positions and recorded, and the input is analysed
/// down to the coarsest level (`original_analysis()`).
///
/// \tparam TriangleMesh a model of `FaceListGraph` and `HalfedgeGraph`
/// \param tm the input mesh
/// \param coarse_vertices the number of vertices of the coarsest level
/// \param np optional named parameters:
///   - `vertex_point_map` (default: the internal point map of `tm`);
///   - `cgal_wm::parameters::uniform_weights(bool)` (default `false`): connectivity-only
///     relaxation weights;
///   - `cgal_wm::parameters::relax_boundary(bool)` (default `true`): relax border vertices
///     along the border, or keep them fixed in presmoothing and subdivision;
///   - `cgal_wm::parameters::min_triangle_angle(double)` in degrees (default 10);
///   - `cgal_wm::parameters::max_normal_change(double)` in degrees (default 60).
/// \return the pyramid; its vertex indices follow the order of `vertices(tm)`.
/// \throws Invalid_mesh_error if `tm` is empty, not a triangle mesh, not manifold, has isolated
///   vertices or zero-length edges, or if `coarse_vertices` is not in `[1, num_vertices(tm))`.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
auto build_pyramid(const TriangleMesh& tm, std::size_t coarse_vertices,
                   const NamedParameters& np = CGAL::parameters::default_values())
{
  using VPM = typename CGAL::GetVertexPointMap<TriangleMesh, NamedParameters>::const_type;
  using Kernel = typename CGAL::Kernel_traits<typename boost::property_traits<VPM>::value_type>::Kernel;
  return internal::build_pyramid_impl<Kernel>(tm, coarse_vertices, np);
}

/// \ingroup cgal_wm_pyramid
/// Reads the positions of `tm` in the order of `vertices(tm)`.
/// \param np optional named parameters: `vertex_point_map` (default: internal point map).
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
auto get_positions(const TriangleMesh& tm, const NamedParameters& np = CGAL::parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  const auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                                    get_const_property_map(CGAL::vertex_point, tm));
  using Point = typename boost::property_traits<std::remove_const_t<decltype(vpm)>>::value_type;
  return internal::read_positions<TriangleMesh, decltype(vpm), Point>(tm, vpm);
}

/// \ingroup cgal_wm_pyramid
/// Writes `positions` to the vertices of `tm`, in the order of `vertices(tm)`.
/// \param np optional named parameters: `vertex_point_map` (default: internal point map).
/// \throws Mismatch_error if `positions.size() != num_vertices(tm)`
template <typename TriangleMesh, typename Point, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void set_positions(TriangleMesh& tm, const std::vector<Point>& positions,
                   const NamedParameters& np = CGAL::parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                              get_property_map(CGAL::vertex_point, tm));
  using Target = typename boost::property_traits<decltype(vpm)>::value_type;
  const auto nv = static_cast<std::size_t>(std::distance(vertices(tm).first, vertices(tm).second));
  if (nv != positions.size())
    throw Mismatch_error("cgal_wm: " + std::to_string(positions.size()) + " positions for a mesh of " +
                         std::to_string(nv) + " vertices");
  std::size_t i = 0;
  for (auto v : vertices(tm)) {
    const Point& p = positions[i++];
    put(vpm, v, Target(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())));
  }
}

/// \ingroup cgal_wm_pyramid
/// Checks that `tm` has the vertex count and the faces (as vertex-index triples in the order
/// of `vertices(tm)`, up to face order and rotation) of the mesh `pyramid` was built from.
/// \throws Mismatch_error naming the first difference.
template <typename Kernel, typename TriangleMesh>
void check_same_connectivity(const Mesh_pyramid<Kernel>& pyramid, const TriangleMesh& tm)
{
  const auto nv = static_cast<std::size_t>(std::distance(vertices(tm).first, vertices(tm).second));
  if (nv != pyramid.fine_vertex_count())
    throw Mismatch_error("cgal_wm: the mesh has " + std::to_string(nv) + " vertices, the pyramid's mesh " +
                         std::to_string(pyramid.fine_vertex_count()) +
                         "; it needs the original's connectivity (resample it first)");
  auto canonical = [](std::vector<internal::Face_indices> fs) {
    for (auto& f : fs) std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
    std::sort(fs.begin(), fs.end());
    return fs;
  };
  std::vector<internal::Face_indices> mine;
  try {
    mine = internal::read_faces(tm, internal::make_vertex_indices(tm));
  } catch (const Invalid_mesh_error& e) {
    throw Mismatch_error(e.what());
  }
  if (canonical(mine) != canonical(pyramid.fine_faces()))
    throw Mismatch_error("cgal_wm: the mesh's faces differ from those of the pyramid's mesh; it needs the "
                         "original's connectivity and vertex order (resample it first)");
}

/// \ingroup cgal_wm_pyramid
/// Replays the analysis of `pyramid` on `tm` (a mesh with the original's connectivity and
/// vertex order, e.g. after resampling) down to `level`, and returns its positions there.
/// \param np optional named parameters: `vertex_point_map` (default: internal point map).
/// \throws Mismatch_error if `tm` does not have the original's connectivity.
template <typename Kernel, typename TriangleMesh,
          typename NamedParameters = CGAL::parameters::Default_named_parameters>
std::vector<typename Kernel::Point_3>
replay_analysis(const Mesh_pyramid<Kernel>& pyramid, const TriangleMesh& tm, std::size_t level,
                const NamedParameters& np = CGAL::parameters::default_values())
{
  check_same_connectivity(pyramid, tm);
  std::vector<typename Kernel::Point_3> fine;
  for (const auto& p : get_positions(tm, np)) fine.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
  return pyramid.replay(fine, level);
}

/// \ingroup cgal_wm_pyramid
/// Multiresolution filtering and enhancement: multiplies by `factor` the details of every
/// step whose finer level lies in `(coarsest_level, finest_level]`, and resynthesises.
/// `factor = 0` removes those details (filtering), `factor = 2` doubles them (enhancement).
///
/// \param pyramid the pyramid
/// \param fine positions with the pyramid's connectivity (often `original_positions()`)
/// \param factor the detail scale
/// \param coarsest_level, finest_level the range of levels, as vertex counts;
///   `coarse_vertex_count() <= coarsest_level <= finest_level <= fine_vertex_count()`
/// \return the new fine positions.
/// \throws Mismatch_error if a level is outside the pyramid or `fine` has the wrong size.
template <typename Kernel>
std::vector<typename Kernel::Point_3>
scale_details(const Mesh_pyramid<Kernel>& pyramid, const std::vector<typename Kernel::Point_3>& fine,
              double factor, std::size_t coarsest_level, std::size_t finest_level)
{
  if (coarsest_level > finest_level) std::swap(coarsest_level, finest_level);
  const std::size_t s_begin = pyramid.steps_to(finest_level);
  const std::size_t s_end = pyramid.steps_to(coarsest_level);
  auto a = pyramid.analyze(fine, coarsest_level);
  for (std::size_t s = s_begin; s < s_end; ++s) {
    const auto [r0, r1] = pyramid.step_rows(s);
    for (std::size_t r = r0; r < r1; ++r) a.details[r] = a.details[r] * factor;
  }
  return pyramid.synthesize(a);
}

/// \ingroup cgal_wm_pyramid
/// Builds a mesh of level `a.level` of `pyramid` with the positions of `a` into `out`
/// (cleared first). Intermediate levels are obtained by replaying the recorded collapses on
/// the input connectivity.
/// \tparam TriangleMesh a model of `MutableFaceGraph`
/// \return the pyramid vertex index of each vertex of `out`, in the order of `vertices(out)`.
template <typename Kernel, typename TriangleMesh>
std::vector<internal::Index> extract_level_mesh(const Mesh_pyramid<Kernel>& pyramid,
                                                const Pyramid_analysis<Kernel>& a, TriangleMesh& out)
{
  using Index = internal::Index;
  const std::size_t S = pyramid.steps_to(a.level);
  if (a.positions.size() != pyramid.fine_vertex_count())
    throw Mismatch_error("cgal_wm: the analysis does not belong to this pyramid");
  std::vector<internal::Face_indices> level_faces;
  if (S == pyramid.number_of_steps()) {
    level_faces = pyramid.coarse_faces();
  } else {
    using SM = CGAL::Surface_mesh<CGAL::Exact_predicates_inexact_constructions_kernel::Point_3>;
    std::vector<SM::Point> pts(pyramid.fine_vertex_count(), SM::Point(0, 0, 0));
    SM sm = internal::make_surface_mesh(pts, pyramid.fine_faces());
    std::vector<SM::Vertex_index> handle(pts.size());
    auto id = sm.add_property_map<SM::Vertex_index, Index>("v:cgal_wm_id", 0).first;
    for (auto v : vertices(sm)) {
      handle[v.idx()] = v;
      id[v] = Index(v.idx());
    }
    for (std::size_t s = 0; s < S; ++s) {
      const auto& st = pyramid.steps()[s];
      const auto h = halfedge(handle[st.removed], handle[st.survivor], sm);
      if (!h.second || !CGAL::Euler::does_satisfy_link_condition(edge(h.first, sm), sm))
        throw Mismatch_error("cgal_wm: the pyramid's collapse sequence does not apply to its own mesh");
      // The connectivity of a half-edge collapse does not depend on the direction; only the
      // identity of the surviving handle does, and it is set here.
      const auto kept = CGAL::Euler::collapse_edge(edge(h.first, sm), sm);
      id[kept] = st.survivor;
      handle[st.survivor] = kept;
    }
    for (auto f : faces(sm)) {
      internal::Face_indices t{};
      int k = 0;
      for (auto v : CGAL::vertices_around_face(halfedge(f, sm), sm)) t[k++] = id[v];
      level_faces.push_back(t);
    }
  }
  clear(out);
  auto vpm = get(CGAL::vertex_point, out);
  using Target = typename boost::property_traits<decltype(vpm)>::value_type;
  using vd = typename boost::graph_traits<TriangleMesh>::vertex_descriptor;
  const std::vector<Index> present = pyramid.vertices_at(a.level);
  std::vector<vd> handle(pyramid.fine_vertex_count());
  for (Index v : present) {
    handle[v] = add_vertex(out);
    const auto& p = a.positions[v];
    put(vpm, handle[v], Target(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())));
  }
  for (const auto& f : level_faces) {
    const std::array<vd, 3> tri{{handle[f[0]], handle[f[1]], handle[f[2]]}};
    CGAL::Euler::add_face(tri, out);
  }
  return present;
}

} // namespace cgal_wm

#endif // CGAL_WM_PYRAMID_H
