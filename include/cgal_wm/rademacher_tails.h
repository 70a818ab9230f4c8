// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_RADEMACHER_TAILS_H
#define CGAL_WM_RADEMACHER_TAILS_H

/// \file rademacher_tails.h
/// Upper tails of a weighted Rademacher sum `T = sum_k w_k y_k` (fair independent signs
/// `w_k`, fixed weights `y_k`): the null distribution of the informed detector's statistic.
/// Bounds of increasing cost and sharpness (Hoeffding, Chernoff, a lattice bound, exact
/// enumeration) and the conservative p-value detection uses (`Rademacher_tail`). Part of the
/// statistics group (statistics.h).

#include <cgal_wm/exceptions.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_statistics
/// Hoeffding's bound on the upper tail of a weighted Rademacher sum: for independent fair
/// signs `w_k` and fixed weights `y_k`, `P(sum_k w_k y_k >= t) <= exp(-t^2 / (2 sum_k y_k^2))`
/// for `t > 0`. This is the p-value of the informed detector's statistic (see
/// informed_detection.h): conditional on the suspect, the key's signs are fair coins when the
/// suspect does not carry them.
///
/// Zero weights are erasures: they change neither the sum nor the bound. Returns 1 for
/// `t <= 0` and when every weight is 0 (no evidence either way); non-finite weights are
/// treated as 0.
inline double rademacher_tail_hoeffding(const std::vector<double>& y, double t)
{
  double energy = 0.;
  for (double v : y)
    if (std::isfinite(v)) energy += v * v;
  if (!(t > 0.) || !(energy > 0.)) return 1.;
  return std::min(1., std::exp(-t * t / (2. * energy)));
}

/// \ingroup cgal_wm_statistics
/// The Chernoff bound of a weighted Rademacher sum with its exact moment generating function:
/// `P(T >= t) <= inf_{l >= 0} exp(-l t) prod_k cosh(l y_k)`, `T = sum_k w_k y_k`, fair
/// independent signs `w_k`.
///
/// It holds for every `l >= 0` (Markov's inequality applied to `exp(l T)`), so it stays a
/// valid bound however roughly the infimum is located; `cosh(x) <= exp(x^2 / 2)` makes it never
/// larger than `rademacher_tail_hoeffding()`. `l` is found by bisection on the derivative of
/// the convex exponent. At `t = sum_k |y_k|` (every sign agrees) it equals the exact
/// probability `2^-K` (K the non-zero weights); above, the event is impossible and it is 0.
/// Returns 1 for `t <= 0` and when every weight is 0; non-finite weights count as 0.
inline double rademacher_tail_chernoff(const std::vector<double>& y, double t)
{
  std::vector<double> a;
  double scale = 0., total = 0.;
  for (double v : y)
    if (std::isfinite(v) && v != 0.) {
      a.push_back(std::abs(v));
      scale = std::max(scale, std::abs(v));
    }
  if (!(t > 0.) || a.empty()) return 1.;
  for (double& v : a) total += (v /= scale);
  const double u = t / scale;
  // all signs agree: exp(-l u) prod cosh(l a_k) decreases to 2^-K as l grows (u = total), to
  // 0 when u > total; rounding of the observed sum is allowed for
  if (u >= total * (1. - 1e-12)) return u > total * (1. + 1e-12) ? 0. : std::exp2(-double(a.size()));
  auto log_bound = [&](double l) {
    double s = -l * u;
    for (double v : a) s += l * v + std::log1p(std::exp(-2. * l * v)) - std::log(2.); // log cosh
    return s;
  };
  auto slope = [&](double l) {
    double s = -u;
    for (double v : a) s += v * std::tanh(l * v);
    return s;
  };
  double lo = 0., hi = 1.;
  while (slope(hi) < 0. && hi < 1e300) hi *= 2.;
  for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (slope(mid) < 0. ? lo : hi) = mid;
  }
  return std::min(1., std::exp(std::min(log_bound(lo), log_bound(hi))));
}

namespace internal {

// The 2^K sums sum_k +-a_k over every sign pattern of the K weights `a`.
inline std::vector<double> signed_sums(const std::vector<double>& a)
{
  std::vector<double> sums{0.};
  for (double v : a) {
    const std::size_t n = sums.size();
    sums.resize(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      sums[n + i] = sums[i] - v;
      sums[i] += v;
    }
  }
  return sums;
}

} // namespace internal

/// \ingroup cgal_wm_statistics
/// The exact upper tail `P(sum_k w_k y_k >= t)` of a weighted Rademacher sum, by enumerating
/// the `2^K` sign patterns of the K non-zero weights; sums within `1e-12 sum_k |y_k|` below `t`
/// count as reaching it, so an observed sum never loses its own atom to rounding.
/// \pre at most 24 non-zero weights; throws `Error` otherwise.
inline double rademacher_tail_exact(const std::vector<double>& y, double t)
{
  std::vector<double> a;
  double total = 0.;
  for (double v : y)
    if (std::isfinite(v) && v != 0.) {
      a.push_back(v);
      total += std::abs(v);
    }
  if (a.size() > 24) throw Error("cgal_wm: exact Rademacher tails are enumerated for at most 24 weights");
  const std::vector<double> sums = internal::signed_sums(a);
  const double limit = t - 1e-12 * total;
  const auto hits = std::count_if(sums.begin(), sums.end(), [&](double s) { return s >= limit; });
  return double(hits) / double(sums.size());
}

/// \ingroup cgal_wm_statistics
/// The upper tail of a weighted Rademacher sum `T = sum_k w_k y_k` (fair independent signs
/// `w_k`) for weights `y` fixed once and any number of thresholds: one construction serves the
/// decisions for every key read from one observation.
///
/// `p_value(t)` is a provably conservative p-value, never a Gaussian approximation:
/// - for at most 16 non-zero weights, the exact tail (the 2^K sums are enumerated once);
/// - for 17 to 1000, the smaller of the Chernoff bound (`rademacher_tail_chernoff()`) and the
///   lattice bound (`lattice_bound()`). Where decisions are made (z from 4 to 6) the lattice
///   bound is at most 1.25 to 1.56 times the exact tail (`lattice_lower_bound()` brackets
///   it), while the Chernoff bound is 9 to 13 times the lattice bound (100 to 1000 Gaussian
///   weights);
/// - above 1000, the Chernoff bound.
///
/// *The lattice bound.* Each `|y_k|` is rounded to the nearest multiple `m_k d` of a step `d`,
/// with remainder `r_k`. With `e_k = w_k sign(y_k)`, again fair independent signs,
/// `T = d sum_k e_k m_k + sum_k e_k r_k <= d S + R` for every sign pattern, where
/// `S = sum_k e_k m_k` and `R = sum_k |r_k|`. So `P(T >= t) <= P(S >= (t - R) / d)`, and the
/// distribution of the integer sum S is computed exactly, by dynamic programming over the
/// subset sums of the `m_k`. The step is `0.1 sqrt(sum_k y_k^2) / K`, coarser if the sums
/// would take more than `max_cells` cells. The rounding then costs about 0.025 in z.
/// Every cell's probability is a multiple of `2^-K`, which a double holds exactly above
/// `2^-1022`: hence the limit of 1000 weights. The summation error, at most
/// `(K + M + 1)` units in the last place (M the largest S), is added back, as is a margin of
/// 10^-9 of the lattice's span on the threshold, so that rounding never makes the bound smaller.
///
/// The lattice is built on the weights divided by the largest `|y_k|`, so that no magnitude of
/// the weights can overflow or underflow the step. Zero and non-finite weights are erasures, as
/// in the other bounds. Costs: construction O(K M) time and O(M) memory (M at most
/// `max_cells`; 250 weights take about 2 ms, 1000 about 40 ms), `p_value()` O(K) for the
/// Chernoff bound and O(1) for the lattice.
class Rademacher_tail
{
public:
  /// Default largest lattice: 2^18 cells (2 MiB).
  static constexpr std::size_t default_max_cells = std::size_t(1) << 18;
  /// The most weights the lattice bound is computed for (see the class documentation).
  static constexpr std::size_t max_lattice_weights = 1000;

  /// Prepares the tail of the weights `y`.
  /// \pre `max_cells` is at least twice the number of non-zero weights; else the lattice
  ///   bound is not built and `p_value()` is the Chernoff bound.
  explicit Rademacher_tail(const std::vector<double>& y, std::size_t max_cells = default_max_cells)
  {
    for (double v : y)
      if (std::isfinite(v) && v != 0.) weights_.push_back(v);
    const std::size_t K = weights_.size();
    if (K == 0) return;
    if (K <= 16) {
      build_sums();
      return;
    }
    if (K <= max_lattice_weights && max_cells >= 2 * K) build_lattice(max_cells);
  }

  /// Number of non-zero weights K.
  std::size_t weights() const { return weights_.size(); }
  /// Whether the lattice bound was built (17 to 1000 weights).
  bool has_lattice() const { return !tail_.empty(); }
  /// The lattice step d (0 without a lattice).
  double lattice_step() const { return step_ * scale_; }
  /// The rounding slack R = sum_k |r_k| (0 without a lattice).
  double lattice_slack() const { return slack_ * scale_; }

  /// The conservative p-value `P(T >= t)` of the class documentation; 1 when every weight is
  /// 0.
  double p_value(double t) const
  {
    if (weights_.empty()) return 1.;
    if (!sums_.empty()) {
      const double limit = t - 1e-12 * total_;
      const auto hits = std::size_t(sums_.end() - std::lower_bound(sums_.begin(), sums_.end(), limit));
      return double(hits) / double(sums_.size());
    }
    const double c = rademacher_tail_chernoff(weights_, t);
    return has_lattice() ? std::min(c, lattice_bound(t)) : c;
  }

  /// The lattice bound `P(S >= (t - R) / d)` alone (1 without a lattice).
  double lattice_bound(double t) const
  {
    return has_lattice() ? std::min(1., lattice_tail(t / scale_ - slack_, -1.) * inflation_) : 1.;
  }

  /// A lower bound on the same tail, `P(S >= (t + R) / d)`, for information: how close
  /// `p_value()` is to the exact tail (0 without a lattice).
  double lattice_lower_bound(double t) const
  {
    return has_lattice() ? lattice_tail(t / scale_ + slack_, 1.) / inflation_ : 0.;
  }

private:
  // P(d S >= x) on the lattice, x in units of the largest weight, with the cut moved by the
  // margin in the direction `side` (-1 lowers it, for the upper bound; +1 raises it). With U
  // the sum of the m_k whose sign is +1, S = 2U - M.
  double lattice_tail(double x, double side) const
  {
    const std::size_t M = tail_.size() - 2;
    const double s = x / step_;
    const double cut = 0.5 * (s + double(M)) + side * 1e-9 * (double(M) + std::abs(s) + 1.);
    if (!(cut > 0.)) return 1.;
    if (cut > double(M)) return 0.;
    return tail_[std::size_t(std::ceil(cut))];
  }

  void build_sums()
  {
    for (double v : weights_) total_ += std::abs(v);
    sums_ = internal::signed_sums(weights_);
    std::sort(sums_.begin(), sums_.end());
  }

  void build_lattice(std::size_t max_cells)
  {
    const std::size_t K = weights_.size();
    // on the weights divided by the largest, so that no magnitude of y overflows or
    // underflows the step: then 1 <= energy <= K and total <= K
    double scale = 0.;
    for (double v : weights_) scale = std::max(scale, std::abs(v));
    std::vector<double> a(K);
    double energy = 0., total = 0.;
    for (std::size_t k = 0; k < K; ++k) {
      a[k] = std::abs(weights_[k]) / scale;
      energy += a[k] * a[k];
      total += a[k];
    }
    double step = 0.1 * std::sqrt(energy) / double(K);
    // M <= total / d + K / 2 < max_cells
    if (total / step + double(K) > double(max_cells)) step = total / double(max_cells - K);
    std::vector<std::size_t> m(K);
    std::size_t M = 0;
    double slack = 0.;
    for (std::size_t k = 0; k < K; ++k) {
      m[k] = std::size_t(std::llround(a[k] / step));
      slack += std::abs(a[k] - step * double(m[k]));
      M += m[k];
    }
    step_ = step;
    slack_ = slack;
    scale_ = scale;
    // p[u] = P(U = u) over the weights added so far, U the sum of the m_k included (sign +1)
    std::vector<double> p(M + 2, 0.);
    p[0] = 1.;
    std::size_t top = 0;
    for (std::size_t w : m) {
      top += w;
      for (std::size_t u = top; u >= w; --u) {
        p[u] = 0.5 * (p[u] + p[u - w]);
        if (u == w) break;
      }
      for (std::size_t u = 0; u < w; ++u) p[u] *= 0.5;
    }
    // P(U >= u), summed from the top so that the small tail terms are added first
    for (std::size_t u = M + 1; u-- > 0;) p[u] += p[u + 1];
    tail_ = std::move(p);
    inflation_ = 1. + 2. * double(K + M + 1) * std::numeric_limits<double>::epsilon();
  }

  std::vector<double> weights_; // the non-zero finite weights
  double total_ = 0.;           // sum |y_k|
  std::vector<double> sums_;    // at most 16 weights: the 2^K sums, sorted
  std::vector<double> tail_;    // the lattice: P(U >= u) for u = 0..M+1
  // the lattice is built on y / scale_ (scale_ the largest |y_k|): its step and slack in
  // those units
  double step_ = 0., slack_ = 0., scale_ = 1., inflation_ = 1.;
};

/// \ingroup cgal_wm_statistics
/// A provably conservative p-value of `t` for the weighted Rademacher sum with weights `y`:
/// `Rademacher_tail(y).p_value(t)` (the exact tail for at most 16 non-zero weights, else the
/// smaller of the Chernoff and lattice bounds). Never a Gaussian approximation. For many
/// thresholds on the same weights, build one `Rademacher_tail`.
inline double rademacher_p_value(const std::vector<double>& y, double t)
{
  return Rademacher_tail(y).p_value(t);
}

} // namespace cgal_wm

#endif // CGAL_WM_RADEMACHER_TAILS_H
