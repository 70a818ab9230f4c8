// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_CLOSED_LOOP_H
#define CGAL_WM_INTERNAL_CLOSED_LOOP_H

// The closed-loop solver of the embedding (docs/algorithm.md §4): coarse offsets of the marked
// vertices with their full synthesis and re-analysis (Coarse_edit, the open loop) or their
// additive model (Linear_edit, the closed loop), the rescale to a distortion budget and the
// regularised Gauss-Newton iteration that makes the re-analysed level carry every bit.

#include <cgal_wm/defaults.h>
#include <cgal_wm/internal/geometry.h>
#include <cgal_wm/level_selection.h>
#include <cgal_wm/pyramid.h>
#include <cgal_wm/record.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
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
  using State = std::vector<Point_3>;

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

private:
  const Watermark_level<Kernel>& level_;
  const std::vector<Marked_vertex>& marked_;
  double diagonal_;
};

// The closed loop's model of an edit (docs/algorithm.md §4): the marked copy is the original
// plus the zero-detail synthesis of the coarse offsets, `sum_j delta_j B_j` per coordinate
// (`B_j` the fine response of marked vertex j, Level_response), so its state is the offsets
// themselves; the re-analysed offsets are `J delta` and the RMS displacement comes from the
// inner products `G = B^T B`. Same interface as Coarse_edit, whose state is the fine mesh.
class Linear_edit {
public:
  using State = std::vector<double>;

  // `J`, `G`: M x M; `fine_vertices`: N; `diagonal`: the original's bounding-box diagonal.
  Linear_edit(const Eigen::MatrixXd& J, const Eigen::MatrixXd& G, std::size_t fine_vertices, double diagonal)
      : J_(J), G_(G), n_(double(std::max<std::size_t>(1, fine_vertices))), diagonal_(diagonal)
  {
  }

  State synthesize(const std::vector<double>& delta) const { return delta; }

  std::vector<double> offsets(const State& delta) const
  {
    const Eigen::Index M = J_.rows();
    std::vector<double> e(delta.size());
    for (Eigen::Index c = 0; c < 3; ++c) {
      const Eigen::VectorXd r = J_ * Eigen::Map<const Eigen::VectorXd>(delta.data() + c * M, M);
      for (Eigen::Index i = 0; i < M; ++i) e[std::size_t(c * M + i)] = r[i];
    }
    return e;
  }

  double rms(const State& delta) const
  {
    const Eigen::Index M = G_.rows();
    double s = 0.;
    for (Eigen::Index c = 0; c < 3; ++c) {
      const Eigen::Map<const Eigen::VectorXd> d(delta.data() + c * M, M);
      s += d.dot(G_ * d);
    }
    return std::sqrt(std::max(0., s) / n_) / diagonal_;
  }

private:
  const Eigen::MatrixXd& J_;
  const Eigen::MatrixXd& G_;
  double n_, diagonal_;
};

// The bits that offsets `e` (3 x M, coordinate-major) carry, in bit order, as extraction
// reads them: the sign, 0 for none.
inline std::vector<int> offset_signs(const std::vector<double>& e, const std::vector<Marked_vertex>& marked)
{
  const std::size_t M = marked.size();
  std::vector<int> x;
  for (std::size_t j = 0; j < M; ++j)
    for (unsigned c = 0; c < marked[j].bits; ++c) {
      const double d = e[c * M + j];
      x.push_back(d > 0. ? 1 : (d < 0. ? -1 : 0));
    }
  return x;
}

// Scales `d` so that the fine displacement of `edit` spends exactly `budget`; returns the
// factor applied (the map is close to linear, so two or three passes suffice). `state` is
// `edit.synthesize(d)`, before and after.
template <typename Edit>
double spend_budget(const Edit& edit, std::vector<double>& d, typename Edit::State& state, double budget)
{
  double total = 1.;
  for (int pass = 0; pass < 3; ++pass) {
    const double r = edit.rms(state);
    if (!(r > 0.)) break;
    const double f = budget / r;
    if (std::abs(f - 1.) < 1e-3) break;
    for (auto& x : d) x *= f;
    total *= f;
    state = edit.synthesize(d);
  }
  return total;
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
// response to first order closely in practice; with Linear_edit it is the exact response. On
// return `delta` holds the best offsets found and `fine` the state of their synthesis.
template <typename Edit>
void run_closed_loop(const Edit& edit, const Eigen::MatrixXd& J, const Margin_goals& g, double budget,
                     const Closed_loop_settings& s, std::vector<double>& delta, typename Edit::State& fine)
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
    const double f = spend_budget(edit, delta, fine, budget);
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
