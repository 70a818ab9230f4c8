// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_LEVEL_RESPONSE_H
#define CGAL_WM_INTERNAL_LEVEL_RESPONSE_H

// The additive model of a closed-loop edit on one level (docs/algorithm.md §4): for a coarse
// vertex, the response of every fine vertex to a unit edit of its coarse coordinate through
// zero-detail synthesis (`subdivide_channels`), the response of the replayed level to it
// (`replay_channels`), and the inner products of fine responses, which give the RMS
// displacement of any combination. They depend on the vertex alone, not on the key, so they
// are computed once per vertex and shared by every copy: a closed-loop copy is then a small
// solve and one sum of the marked vertices' fine responses.

#include <cgal_wm/internal/parallel.h>
#include <cgal_wm/internal/unit_responses.h>
#include <cgal_wm/level_selection.h>
#include <cgal_wm/pyramid.h>
#include <cgal_wm/record.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

namespace cgal_wm {
namespace internal {

// The responses of one level, filled on demand. Thread safety: every member may be called
// from several threads at once; a column or inner product, once computed, never changes, and
// its value does not depend on which copies asked first (each is computed channel by channel
// in a fixed order), so the marks of a key are the same in any schedule.
template <typename Kernel>
class Level_response {
public:
  using Point_3 = typename Kernel::Point_3;

  // `fine`: one value per fine vertex; `coarse`: one per vertex of `present()` of the level.
  struct Column {
    std::vector<double> fine, coarse;
  };

  // `min_edge`: the selection's threshold (select_marked_vertices()); the vertices above it
  // are the candidates, whose columns and inner products are all computed on first use when
  // they take at most 2^27 values (1 GiB), else column by column.
  Level_response(const Watermark_level<Kernel>& level, double min_edge) : level_(level)
  {
    for (Index v : level.present())
      if (level.min_edge(v) > min_edge) candidates_.push_back(v);
    if (candidates_.size() * level.pyramid().fine_vertex_count() > max_values) candidates_.clear();
  }

  const Watermark_level<Kernel>& level() const { return level_; }

  // The columns of `marked`, in that order; missing ones are computed first, on `threads`
  // threads, in blocks of channels of at most 2^25 values together. A column and an inner
  // product do not depend on the blocks or threads.
  std::vector<const Column*> columns(const std::vector<Marked_vertex>& marked, unsigned threads = 1) const
  {
    std::vector<const Column*> out(marked.size(), nullptr);
    if (lookup(marked, out)) return out;
    const std::lock_guard<std::mutex> compute(compute_mutex_); // one computation at a time
    if (lookup(marked, out)) return out;
    threads = std::max(1u, threads);
    if (!candidates_.empty() && columns_.empty()) {
      compute_columns(candidates_, threads);
      compute_all_products(threads);
      if (lookup(marked, out)) return out;
    }
    std::vector<Index> missing;
    for (std::size_t j = 0; j < marked.size(); ++j)
      if (!out[j] && std::find(missing.begin(), missing.end(), marked[j].vertex) == missing.end())
        missing.push_back(marked[j].vertex);
    compute_columns(missing, threads);
    lookup(marked, out);
    return out;
  }

  // The columns of `marked` if all are computed already (nothing is computed), else empty.
  std::vector<const Column*> known_columns(const std::vector<Marked_vertex>& marked) const
  {
    std::vector<const Column*> out(marked.size(), nullptr);
    if (!lookup(marked, out)) out.clear();
    return out;
  }

  // G(i, j) = <fine_i, fine_j> for the columns of `marked` (as returned by columns()).
  Eigen::MatrixXd gram(const std::vector<Marked_vertex>& marked, const std::vector<const Column*>& cols) const
  {
    const std::size_t M = marked.size();
    Eigen::MatrixXd G(M, M);
    std::vector<std::pair<std::size_t, std::size_t>> missing;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      for (std::size_t j = 0; j < M; ++j)
        for (std::size_t i = 0; i <= j; ++i) {
          const auto it = gram_.find(pair_key(marked[i].vertex, marked[j].vertex));
          if (it == gram_.end()) missing.emplace_back(i, j);
          else G(Eigen::Index(i), Eigen::Index(j)) = it->second;
        }
    }
    for (const auto& [i, j] : missing) {
      // always in the order of the smaller vertex index, so that G(i, j) == G(j, i) bit for bit
      const bool swap = marked[j].vertex < marked[i].vertex;
      const double* a = (swap ? cols[j] : cols[i])->fine.data();
      const double* b = (swap ? cols[i] : cols[j])->fine.data();
      double s = 0.;
      for (std::size_t i0 = 0; i0 < cols[i]->fine.size(); i0 += block) s += block_dot(a, b, i0, cols[i]->fine.size());
      G(Eigen::Index(i), Eigen::Index(j)) = s;
    }
    if (!missing.empty()) {
      const std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& [i, j] : missing)
        gram_.emplace(pair_key(marked[i].vertex, marked[j].vertex), G(Eigen::Index(i), Eigen::Index(j)));
    }
    for (std::size_t j = 0; j < M; ++j)
      for (std::size_t i = 0; i < j; ++i) G(Eigen::Index(j), Eigen::Index(i)) = G(Eigen::Index(i), Eigen::Index(j));
    return G;
  }

  // The original's positions plus the additive edit: `delta` holds 3 x M coarse offsets,
  // coordinate-major (as Coarse_edit), `cols` the columns of the M marked vertices.
  std::vector<Point_3> synthesize(const std::vector<const Column*>& cols, const std::vector<double>& delta) const
  {
    const auto& original = level_.pyramid().original_positions();
    const std::size_t N = original.size(), M = cols.size();
    std::vector<Point_3> out;
    out.reserve(N);
    double sum[3][block]; // the block's sums stay in the first-level cache
    for (std::size_t i0 = 0; i0 < N; i0 += block) {
      const std::size_t n = std::min(block, N - i0);
      for (auto& s : sum) std::fill(s, s + n, 0.);
      double *sx = sum[0], *sy = sum[1], *sz = sum[2];
      // Four columns a pass read the sums once for four products: half the time of one column
      // a pass at 100k vertices, where the columns' bandwidth bounds it. Every sum still adds
      // the columns one by one in their order, so the positions are the same bit for bit.
      std::size_t j = 0;
      for (; j + 4 <= M; j += 4) {
        const double *f0 = cols[j]->fine.data() + i0, *f1 = cols[j + 1]->fine.data() + i0,
                     *f2 = cols[j + 2]->fine.data() + i0, *f3 = cols[j + 3]->fine.data() + i0;
        const double x0 = delta[j], x1 = delta[j + 1], x2 = delta[j + 2], x3 = delta[j + 3];
        const double y0 = delta[M + j], y1 = delta[M + j + 1], y2 = delta[M + j + 2], y3 = delta[M + j + 3];
        const double z0 = delta[2 * M + j], z1 = delta[2 * M + j + 1], z2 = delta[2 * M + j + 2],
                     z3 = delta[2 * M + j + 3];
        for (std::size_t i = 0; i < n; ++i) {
          const double a = f0[i], b = f1[i], c = f2[i], d = f3[i];
          sx[i] = (((sx[i] + a * x0) + b * x1) + c * x2) + d * x3;
          sy[i] = (((sy[i] + a * y0) + b * y1) + c * y2) + d * y3;
          sz[i] = (((sz[i] + a * z0) + b * z1) + c * z2) + d * z3;
        }
      }
      for (; j < M; ++j) {
        const double* f = cols[j]->fine.data() + i0;
        const double dx = delta[j], dy = delta[M + j], dz = delta[2 * M + j];
        for (std::size_t i = 0; i < n; ++i) {
          const double v = f[i];
          sx[i] += v * dx;
          sy[i] += v * dy;
          sz[i] += v * dz;
        }
      }
      for (std::size_t i = 0; i < n; ++i) {
        const Point_3& p = original[i0 + i];
        out.emplace_back(CGAL::to_double(p.x()) + sum[0][i], CGAL::to_double(p.y()) + sum[1][i],
                         CGAL::to_double(p.z()) + sum[2][i]);
      }
    }
    return out;
  }

private:
  static std::uint64_t pair_key(Index a, Index b)
  {
    return (std::uint64_t(std::min(a, b)) << 32) | std::uint64_t(std::max(a, b));
  }

  static constexpr std::size_t block = 1024;
  static constexpr std::size_t max_values = std::size_t(1) << 27; // 1 GiB of columns

  // <a, b> over the vertex block starting at i0 (of n values), in four fixed lanes; an inner
  // product is the sum of its blocks in order, however it is scheduled.
  static double block_dot(const double* a, const double* b, std::size_t i0, std::size_t n)
  {
    const std::size_t end = std::min(n, i0 + block);
    double lane[4] = {0., 0., 0., 0.};
    std::size_t i = i0;
    for (; i + 4 <= end; i += 4)
      for (int l = 0; l < 4; ++l) lane[l] += a[i + std::size_t(l)] * b[i + std::size_t(l)];
    for (; i < end; ++i) lane[0] += a[i] * b[i];
    return (lane[0] + lane[1]) + (lane[2] + lane[3]);
  }

  // block_dot(a, b[t], i0, n) for t < 4 at once: the four products share the reads of `a` and
  // their lanes run side by side, each adding in block_dot's order (the same sums bit for bit).
  static void block_dot4(const double* a, const double* const* b, std::size_t i0, std::size_t n, double* out)
  {
    const std::size_t end = std::min(n, i0 + block);
    double lane[4][4] = {};
    std::size_t i = i0;
    for (; i + 4 <= end; i += 4)
      for (int t = 0; t < 4; ++t)
        for (int l = 0; l < 4; ++l) lane[t][l] += a[i + std::size_t(l)] * b[t][i + std::size_t(l)];
    for (; i < end; ++i)
      for (int t = 0; t < 4; ++t) lane[t][0] += a[i] * b[t][i];
    for (int t = 0; t < 4; ++t) out[t] = (lane[t][0] + lane[t][1]) + (lane[t][2] + lane[t][3]);
  }

  // Every inner product of the candidates' columns, block by block so that the blocks of all
  // columns stay in cache.
  void compute_all_products(unsigned threads) const
  {
    const std::size_t C = candidates_.size(), N = level_.pyramid().fine_vertex_count();
    std::vector<const double*> f(C);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      for (std::size_t a = 0; a < C; ++a) f[a] = columns_.at(candidates_[a])->fine.data();
    }
    std::vector<std::size_t> order(C); // by vertex index, the order gram() uses
    for (std::size_t a = 0; a < C; ++a) order[a] = a;
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return candidates_[x] < candidates_[y]; });
    std::vector<double> G(C * C, 0.);
    // rows x of G go to the threads in interleaved stripes (row x holds C - x products)
    const std::size_t stripes = std::min<std::size_t>(C, std::size_t(threads));
    parallel_for(stripes, threads, [&](std::size_t k) {
      for (std::size_t i0 = 0; i0 < N; i0 += block)
        for (std::size_t x = k; x < C; x += stripes) {
          std::size_t y = x;
          for (; y + 4 <= C; y += 4) {
            const double* b[4] = {f[order[y]], f[order[y + 1]], f[order[y + 2]], f[order[y + 3]]};
            double d[4];
            block_dot4(f[order[x]], b, i0, N, d);
            for (std::size_t t = 0; t < 4; ++t) G[x * C + y + t] += d[t];
          }
          for (; y < C; ++y) G[x * C + y] += block_dot(f[order[x]], f[order[y]], i0, N);
        }
    });
    const std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t x = 0; x < C; ++x)
      for (std::size_t y = x; y < C; ++y) gram_.emplace(pair_key(candidates_[order[x]], candidates_[order[y]]), G[x * C + y]);
  }

  // True when every column of `marked` is known; fills `out` with those that are.
  bool lookup(const std::vector<Marked_vertex>& marked, std::vector<const Column*>& out) const
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    bool all = true;
    for (std::size_t j = 0; j < marked.size(); ++j) {
      const auto it = columns_.find(marked[j].vertex);
      out[j] = it == columns_.end() ? nullptr : it->second.get();
      all = all && out[j];
    }
    return all;
  }

  void compute_columns(const std::vector<Index>& missing, unsigned threads) const
  {
    const std::size_t N = level_.pyramid().fine_vertex_count(), P = level_.present().size();
    std::vector<std::unique_ptr<Column>> made(missing.size());
    unit_responses(
        level_.pyramid(), level_.vertex_count(), missing, threads, std::size_t(1) << 25,
        [&](std::size_t j0, std::size_t B, const std::vector<double>& values) {
          for (std::size_t b = 0; b < B; ++b) {
            made[j0 + b] = std::make_unique<Column>();
            made[j0 + b]->fine.resize(N);
            made[j0 + b]->coarse.resize(P);
          }
          // vertex by vertex: the channels are read in memory order, each column written in order
          for (std::size_t i = 0; i < N; ++i)
            for (std::size_t b = 0; b < B; ++b) made[j0 + b]->fine[i] = values[i * B + b];
        },
        [&](std::size_t j0, std::size_t B, const std::vector<double>& values) {
          for (std::size_t i = 0; i < P; ++i)
            for (std::size_t b = 0; b < B; ++b)
              made[j0 + b]->coarse[i] = values[std::size_t(level_.present()[i]) * B + b];
        });
    const std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t j = 0; j < missing.size(); ++j) columns_.emplace(missing[j], std::move(made[j]));
  }

  const Watermark_level<Kernel>& level_;
  std::vector<Index> candidates_;
  mutable std::mutex mutex_, compute_mutex_;
  mutable std::unordered_map<Index, std::unique_ptr<const Column>> columns_;
  mutable std::unordered_map<std::uint64_t, double> gram_;
};

// The closed loop's additive model of the marked vertices: their columns, J (the replayed
// level's response, row i at marked vertex i) and G (inner products of the fine columns).
template <typename Kernel>
struct Additive_model {
  std::vector<const typename Level_response<Kernel>::Column*> columns;
  Eigen::MatrixXd J, G;
};

// J(i, j): the replayed level's response at marked vertex i to a unit offset at marked
// vertex j, read from `cols`, the columns of `marked` in their order (as columns() returns them).
template <typename Kernel>
Eigen::MatrixXd coarse_response(const Level_response<Kernel>& response, const std::vector<Marked_vertex>& marked,
                                const std::vector<const typename Level_response<Kernel>::Column*>& cols)
{
  const std::size_t M = marked.size();
  Eigen::MatrixXd J(static_cast<Eigen::Index>(M), static_cast<Eigen::Index>(M));
  for (std::size_t j = 0; j < M; ++j)
    for (std::size_t i = 0; i < M; ++i)
      J(Eigen::Index(i), Eigen::Index(j)) = cols[j]->coarse[std::size_t(response.level().row(marked[i].vertex))];
  return J;
}

template <typename Kernel>
Additive_model<Kernel> additive_model(const Level_response<Kernel>& response, const std::vector<Marked_vertex>& marked,
                                      unsigned threads = 1)
{
  Additive_model<Kernel> m;
  m.columns = response.columns(marked, threads);
  m.J = coarse_response(response, marked, m.columns);
  m.G = response.gram(marked, m.columns);
  return m;
}

// The responses of every level an embedder uses, each created on first request and kept.
template <typename Kernel>
class Response_store {
public:
  // `min_edge`: the selection threshold of the embedder (see Level_response).
  explicit Response_store(double min_edge) : min_edge_(min_edge) {}

  const Level_response<Kernel>& at(const Watermark_level<Kernel>& level) const
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    auto& slot = levels_[&level];
    if (!slot) slot = std::make_unique<const Level_response<Kernel>>(level, min_edge_);
    return *slot;
  }

  // The responses of `level` if they were created, else null.
  const Level_response<Kernel>* find(const Watermark_level<Kernel>& level) const
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = levels_.find(&level);
    return it == levels_.end() ? nullptr : it->second.get();
  }

private:
  double min_edge_;
  mutable std::mutex mutex_;
  mutable std::map<const Watermark_level<Kernel>*, std::unique_ptr<const Level_response<Kernel>>> levels_;
};

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_LEVEL_RESPONSE_H
