// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_RADEMACHER_TAILS_H
#define CGAL_WM_RADEMACHER_TAILS_H

/// \file rademacher_tails.h
/// Upper tails of a weighted Rademacher sum `T = sum_k w_k y_k` (fair independent signs
/// `w_k`, fixed weights `y_k`): the null distribution of the informed detector's statistic.
/// Three bounds of increasing cost and sharpness (Hoeffding, Chernoff, exact enumeration) and
/// the conservative p-value detection uses. Part of the statistics group (statistics.h).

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
  std::vector<double> sums{0.};
  for (double v : a) {
    const std::size_t n = sums.size();
    sums.resize(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      sums[n + i] = sums[i] - v;
      sums[i] += v;
    }
  }
  const double limit = t - 1e-12 * total;
  const auto hits = std::count_if(sums.begin(), sums.end(), [&](double s) { return s >= limit; });
  return double(hits) / double(sums.size());
}

/// \ingroup cgal_wm_statistics
/// A provably conservative p-value of `t` for the weighted Rademacher sum with weights `y`:
/// the exact tail when at most 16 weights are non-zero, the Chernoff bound
/// (`rademacher_tail_chernoff()`) otherwise. Never a Gaussian approximation.
inline double rademacher_p_value(const std::vector<double>& y, double t)
{
  const auto k = std::count_if(y.begin(), y.end(), [](double v) { return std::isfinite(v) && v != 0.; });
  return k <= 16 ? rademacher_tail_exact(y, t) : rademacher_tail_chernoff(y, t);
}

} // namespace cgal_wm

#endif // CGAL_WM_RADEMACHER_TAILS_H
