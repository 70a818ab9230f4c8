// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_CLOSED_LOOP_H
#define CGAL_WM_INTERNAL_CLOSED_LOOP_H

// The closed-loop solver of the embedding (docs/algorithm.md §4): coarse offsets of the marked
// vertices, their synthesis and re-analysis, the coarse response matrix J, the rescale to a
// distortion budget and the regularised Gauss-Newton iteration that makes the re-analysed
// level carry every bit.

#include <cgal_wm/defaults.h>
#include <cgal_wm/internal/geometry.h>
#include <cgal_wm/level_selection.h>
#include <cgal_wm/pyramid.h>
#include <cgal_wm/record.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

namespace cgal_wm {
namespace internal {

// Offsets of the marked vertices' coarse coordinates, stored as 3 x M (coordinate-major:
// x of every vertex, then y, then z); unused coordinates of the last vertex stay 0.
template <typename Kernel>
class Coarse_edit {
public:
  using Point_3 = typename Kernel::Point_3;

  Coarse_edit(const Watermark_level<Kernel>& level, const std::vector<Marked_vertex>& marked, double diagonal)
      : level_(level), marked_(marked), diagonal_(diagonal)
  {
  }

  std::size_t size() const { return marked_.size(); }

  // The fine positions synthesised from the original's analysis with `delta` added.
  std::vector<Point_3> synthesize(const std::vector<double>& delta) const
  {
    const std::size_t M = marked_.size();
    Pyramid_analysis<Kernel> a = level_.analysis();
    for (std::size_t j = 0; j < M; ++j) {
      const auto v = marked_[j].vertex;
      const auto& p = a.positions[v];
      a.positions[v] = Point_3(p.x() + delta[j], p.y() + delta[M + j], p.z() + delta[2 * M + j]);
    }
    return level_.pyramid().synthesize(a);
  }

  // The offsets the re-analysed level of `fine` carries.
  std::vector<double> offsets(const std::vector<Point_3>& fine) const
  {
    const std::size_t M = marked_.size();
    const auto coarse = level_.pyramid().replay(fine, level_.vertex_count());
    const auto& reference = level_.coarse_positions();
    std::vector<double> e(3 * M);
    for (std::size_t j = 0; j < M; ++j)
      for (int c = 0; c < 3; ++c)
        e[c * M + j] = CGAL::to_double(coarse[marked_[j].vertex][c]) - CGAL::to_double(reference[marked_[j].vertex][c]);
    return e;
  }

  // RMS displacement of `fine` from the original, relative to the diagonal.
  double rms(const std::vector<Point_3>& fine, double* max_out = nullptr) const
  {
    return rms_displacement(fine, level_.pyramid().original_positions(), diagonal_, max_out);
  }

  // Scales `d` so that the fine displacement spends exactly `budget`; returns the factor
  // applied (the map is close to linear, so two or three passes suffice). `fine` is the
  // synthesis of `d`, before and after.
  double spend_budget(std::vector<double>& d, std::vector<Point_3>& fine, double budget) const
  {
    double total = 1.;
    for (int pass = 0; pass < 3; ++pass) {
      const double r = rms(fine);
      if (!(r > 0.)) break;
      const double f = budget / r;
      if (std::abs(f - 1.) < 1e-3) break;
      for (auto& x : d) x *= f;
      total *= f;
      fine = synthesize(d);
    }
    return total;
  }

private:
  const Watermark_level<Kernel>& level_;
  const std::vector<Marked_vertex>& marked_;
  double diagonal_;
};

// Columns of the coarse response, one per edited vertex, each holding the response at every
// vertex present on the level (in the order of `Watermark_level::present()`). The columns do
// not depend on which other vertices are marked, so replacement rounds only compute new ones.
using Response_columns = std::map<Index, std::vector<double>>;

// J (M x M): response of the re-analysed coarse coordinate of marked vertex i to a unit edit
// of marked vertex j's coarse coordinate, through zero-detail synthesis and replay. It is the
// same for x, y and z (both operators act per coordinate).
template <typename Kernel>
Eigen::MatrixXd coarse_response(const Watermark_level<Kernel>& L, const std::vector<Marked_vertex>& marked,
                                Response_columns& columns)
{
  const auto& pyramid = L.pyramid();
  const std::size_t M = marked.size(), N = pyramid.fine_vertex_count();
  std::vector<Index> missing;
  for (const auto& m : marked)
    if (!columns.count(m.vertex)) missing.push_back(m.vertex);
  const std::size_t block =
      std::max<std::size_t>(1, std::min<std::size_t>(missing.size(), (std::size_t(1) << 25) / std::max<std::size_t>(1, N)));
  std::vector<double> values;
  for (std::size_t j0 = 0; j0 < missing.size(); j0 += block) {
    const std::size_t B = std::min(block, missing.size() - j0);
    values.assign(N * B, 0.);
    for (std::size_t b = 0; b < B; ++b) values[std::size_t(missing[j0 + b]) * B + b] = 1.;
    pyramid.subdivide_channels(values, B, L.vertex_count());
    pyramid.replay_channels(values, B, L.vertex_count());
    for (std::size_t b = 0; b < B; ++b) {
      std::vector<double>& col = columns[missing[j0 + b]];
      col.resize(L.present().size());
      for (std::size_t i = 0; i < L.present().size(); ++i) col[i] = values[std::size_t(L.present()[i]) * B + b];
    }
  }
  Eigen::MatrixXd J(M, M);
  for (std::size_t j = 0; j < M; ++j) {
    const std::vector<double>& col = columns.at(marked[j].vertex);
    for (std::size_t i = 0; i < M; ++i) J(Eigen::Index(i), Eigen::Index(j)) = col[std::size_t(L.row(marked[i].vertex))];
  }
  return J;
}

// The goal of every carried coordinate (`target`, the paper's signed offset) and its scale
// (`alpha * min_edge`, 0 for unused coordinates), both 3 x M; and per marked vertex the
// shortest level edge, which bounds the offsets.
struct Margin_goals {
  std::vector<double> target, scale;
  double alpha = 0.;
  std::vector<double> min_edge;
};

// How well offsets `e` carry the goals: (wrong signs, minus the smallest relative margin);
// smaller is better.
inline std::pair<std::size_t, double> margin_quality(const std::vector<double>& e, const Margin_goals& g)
{
  std::size_t wrong = 0;
  double worst = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < e.size(); ++k) {
    if (!(g.scale[k] > 0.)) continue;
    const double m = e[k] * g.target[k] / (g.scale[k] * g.scale[k]);
    wrong += m <= 0.;
    worst = std::min(worst, m);
  }
  return std::make_pair(wrong, -worst);
}

struct Closed_loop_settings {
  unsigned iterations = defaults::iterations;
  double regularization = defaults::regularization;
  double max_offset = defaults::max_offset;
};

// One hinge Gauss-Newton step towards `level_scale * target` for the coordinates short of
// their goal; returns false, leaving `delta` alone, when every coordinate carries its goal.
template <typename Solver>
bool gauss_newton_step(const Eigen::MatrixXd& J, const Solver& solver, const std::vector<double>& e,
                       const Margin_goals& g, double level_scale, double max_offset, std::vector<double>& delta)
{
  const std::size_t M = std::size_t(J.rows());
  bool short_of_goal = false;
  for (std::size_t k = 0; k < e.size() && !short_of_goal; ++k)
    short_of_goal = g.scale[k] > 0. && e[k] * g.target[k] < 0.999 * level_scale * g.target[k] * g.target[k];
  if (!short_of_goal) return false;
  for (std::size_t c = 0; c < 3; ++c) {
    Eigen::VectorXd r(M);
    for (std::size_t j = 0; j < M; ++j) {
      const std::size_t k = c * M + j;
      const double goal = level_scale * g.target[k];
      r[Eigen::Index(j)] = (e[k] * goal < goal * goal) ? goal - e[k] : 0.;
    }
    const Eigen::VectorXd step = solver.solve(J.transpose() * r);
    for (std::size_t j = 0; j < M; ++j) {
      const double lim = max_offset * level_scale * g.alpha * g.min_edge[j];
      delta[c * M + j] = std::clamp(delta[c * M + j] + step[Eigen::Index(j)], -lim, lim);
    }
  }
  return true;
}

// Regularised Gauss-Newton towards offsets of `level * alpha * min_edge` with the sign of each
// bit, alternating with a rescale to the budget which resets `level`: the fixed point carries
// every bit with the largest common margin the budget allows. Only coordinates short of their
// margin are pulled (a hinge), so that well-carried bits do not spend the budget. J is the
// response of zero-detail synthesis plus replay, which matches the full (frame-rotating)
// response to first order closely in practice. On return `delta` holds the best offsets
// found and `fine` their synthesis.
template <typename Kernel>
void run_closed_loop(const Coarse_edit<Kernel>& edit, const Eigen::MatrixXd& J, const Margin_goals& g, double budget,
                     const Closed_loop_settings& s, std::vector<double>& delta,
                     std::vector<typename Kernel::Point_3>& fine)
{
  Eigen::MatrixXd Nm = J.transpose() * J;
  Nm.diagonal().array() += s.regularization * Nm.diagonal().mean();
  const Eigen::LDLT<Eigen::MatrixXd> solver(Nm);
  double level_scale = 1.;
  std::vector<double> best = delta;
  auto best_q = margin_quality(edit.offsets(fine), g);
  for (unsigned round = 0; round < defaults::closed_loop_rounds; ++round) {
    for (unsigned it = 0; it < s.iterations; ++it) {
      if (!gauss_newton_step(J, solver, edit.offsets(fine), g, level_scale, s.max_offset, delta)) break;
      fine = edit.synthesize(delta);
    }
    const double f = edit.spend_budget(delta, fine, budget);
    level_scale *= f;
    const auto q = margin_quality(edit.offsets(fine), g);
    if (q < best_q) {
      best_q = q;
      best = delta;
    }
    if (q.first == 0 && std::abs(f - 1.) < 0.02) break; // converged at the budget
  }
  delta = best;
  fine = edit.synthesize(delta);
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_CLOSED_LOOP_H
