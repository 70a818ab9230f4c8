// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_STATISTICS_H
#define CGAL_WM_STATISTICS_H

/// \file statistics.h
/// The decision statistic of watermark detection and its distribution when no watermark is
/// present.
///
/// Detection extracts one value per embedded bit: +1 or -1, or 0 when the bit could not be
/// read (an erasure). The statistic is the centred linear correlation between the extracted
/// bits w* and the embedded bits w over the non-erased positions:
///
///     corr = sum (w*_k - mean w*)(w_k - mean w)
///            / sqrt( sum (w*_k - mean w*)^2 * sum (w_k - mean w)^2 ).
///
/// For +1/-1 vectors it only depends on four counts. Over the n non-erased positions let p be
/// the number of +1 in w, q = n - p, k the number of +1 of w* where w = +1, l the number of
/// +1 of w* where w = -1, and s = k + l. Writing both vectors as 2a - 1 with a in {0, 1}
/// (centring and scaling do not change a correlation) gives a centred cross sum of
/// 4 (k - s p / n) = 4 (k q - l p) / n and centred sums of squares 4 p q / n and
/// 4 s (n - s) / n, hence
///
///     corr(k, l) = (k q - l p) / sqrt(p q s (n - s)),
///
/// and 0 when the denominator is 0 (one of the vectors is constant). The numerator and each
/// factor of the denominator are integers, so every value is computed from exact integers and
/// rounded only by the final division and square root; the observed statistic and the values
/// of the null distribution therefore come out bit-identical.
///
/// Under the null hypothesis (the mesh does not carry this watermark) the non-erased
/// extracted bits are independent fair coin flips, so k ~ Binomial(p, 1/2) and
/// l ~ Binomial(q, 1/2) independently, and the exact distribution of corr is obtained by
/// enumerating the (p + 1)(q + 1) pairs (k, l).
///
/// The informed detector's statistic is a weighted sum `T = sum_k w_k y_k` of the embedded
/// signs; its null tail is bounded in rademacher_tails.h (Hoeffding, Chernoff, exact
/// enumeration for few weights), which this header includes.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/rademacher_tails.h>
#include <cgal_wm/random.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_statistics Statistics
/// The correlation statistic of detection, its exact null distribution (false-positive
/// probabilities and thresholds) and a Monte-Carlo check of it.

/// \ingroup cgal_wm_statistics
/// The correlation between extracted and embedded bits, with the number of positions it was
/// computed on.
struct Correlation {
  /// The centred linear correlation, in [-1, 1]; 0 when it is undefined (see
  /// `linear_correlation()`).
  double value = 0.;
  /// Number of non-erased positions the correlation was computed on.
  std::size_t bits = 0;
  /// Number of erased positions (extracted value 0), excluded from the correlation.
  std::size_t erased = 0;
};

namespace internal {

/// Tolerance under which two correlation values are considered equal. Equal exact values
/// reached from different counts (k, l) differ by rounding only, a few 1e-16; distinct exact
/// values are much further apart (more than 1e-10 for balanced references of up to 1000 bits).
constexpr double correlation_tolerance = 1e-12;

/// `corr(k, l)` of the file documentation for `n` bits of which `p` are +1 in the reference.
/// Every product is an integer below 2^53 for n up to about 10^4, so it is exact in a double.
inline double correlation_from_counts(std::size_t n, std::size_t p, std::size_t k, std::size_t l)
{
  const std::size_t q = n - p, s = k + l;
  if (p == 0 || q == 0 || s == 0 || s == n) return 0.;
  const double numerator = double(k) * double(q) - double(l) * double(p);
  // |numerator| <= sqrt(...) exactly (Cauchy-Schwarz), and both the square root and the
  // division round monotonically, so the result stays within [-1, 1] without clamping.
  return numerator / std::sqrt(double(p) * double(q) * double(s) * double(n - s));
}

/// The counts (n, p, k, l) of the file documentation; throws on malformed input.
struct Correlation_counts {
  std::size_t n = 0, p = 0, k = 0, l = 0, erased = 0;
};

inline Correlation_counts correlation_counts(const std::vector<int>& extracted, const std::vector<int>& reference)
{
  if (extracted.size() != reference.size())
    throw Mismatch_error("cgal_wm: " + std::to_string(extracted.size()) + " extracted bits for a reference of " +
                         std::to_string(reference.size()) + " bits");
  Correlation_counts c;
  for (std::size_t i = 0; i < extracted.size(); ++i) {
    const int e = extracted[i], r = reference[i];
    if (r != 1 && r != -1)
      throw Mismatch_error("cgal_wm: reference bit " + std::to_string(i) + " is " + std::to_string(r) +
                           ", expected +1 or -1");
    if (e != 1 && e != -1 && e != 0)
      throw Mismatch_error("cgal_wm: extracted bit " + std::to_string(i) + " is " + std::to_string(e) +
                           ", expected +1, -1 or 0 (erased)");
    if (e == 0) {
      ++c.erased;
      continue;
    }
    ++c.n;
    if (r == 1) {
      ++c.p;
      if (e == 1) ++c.k;
    } else if (e == 1) {
      ++c.l;
    }
  }
  return c;
}

/// log of the Binomial(m, 1/2) probabilities of 0..m.
inline std::vector<double> log_fair_binomial(std::size_t m)
{
  std::vector<double> lp(m + 1);
  const double lgm = std::lgamma(double(m) + 1.), lhalf = double(m) * std::log(0.5);
  for (std::size_t i = 0; i <= m; ++i)
    lp[i] = lgm - std::lgamma(double(i) + 1.) - std::lgamma(double(m - i) + 1.) + lhalf;
  return lp;
}

/// The median of `values` (the upper one of an even count: element size/2 in sorted order);
/// 0 for no values. Takes them by value, as it reorders them.
inline double median_of(std::vector<double> values)
{
  if (values.empty()) return 0.;
  const auto middle = values.begin() + std::ptrdiff_t(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

} // namespace internal

/// \ingroup cgal_wm_statistics
/// The centred linear correlation (eq. 7 of Yin et al.) between `extracted` and `reference`.
///
/// Positions where `extracted` is 0 are erasures: they are left out of both vectors and
/// counted in `Correlation::erased`. The value is computed from the counts of the file
/// documentation, which equals the textbook formula for +1/-1 vectors. It is 0 when fewer
/// than two bits remain or when either restricted vector is constant, since the correlation
/// is then undefined and such an observation carries no evidence for the watermark.
///
/// @param extracted the extracted bits: +1, -1, or 0 for an erased bit
/// @param reference the embedded bits: +1 or -1
/// @pre `extracted.size() == reference.size()`; throws `Mismatch_error` otherwise, and also
///      when a value is outside the sets above
inline Correlation linear_correlation(const std::vector<int>& extracted, const std::vector<int>& reference)
{
  const auto c = internal::correlation_counts(extracted, reference);
  Correlation out;
  out.bits = c.n;
  out.erased = c.erased;
  out.value = internal::correlation_from_counts(c.n, c.p, c.k, c.l);
  return out;
}

/// \ingroup cgal_wm_statistics
/// The exact distribution of the correlation with a reference of `n` bits, `p` of them +1,
/// when the extracted bits are independent fair +1/-1 (no watermark present).
///
/// The distribution is symmetric about 0 (flipping every extracted bit negates the
/// correlation). Building it enumerates the (p + 1)(n - p + 1) count pairs and sorts them,
/// which is O(n^2 log n) time and O(n^2) memory; it is meant for watermark lengths up to a
/// few thousand bits. Pairs whose probability underflows a double (below about 1e-308) are
/// left out of the support.
///
/// A constant reference (p = 0 or p = n) has zero variance, so the correlation is 0 whatever
/// is extracted: the distribution is a point mass at 0 and such a reference cannot detect
/// anything. The same holds for n < 2.
class Correlation_null_distribution {
public:
  /// The distribution for `n` non-erased bits of which `p` are +1 in the reference.
  /// @pre `p <= n`; throws `Mismatch_error` otherwise
  Correlation_null_distribution(std::size_t n, std::size_t p) : n_(n), p_(p)
  {
    if (p > n)
      throw Mismatch_error("cgal_wm: " + std::to_string(p) + " positive reference bits out of " + std::to_string(n));
    const std::size_t q = n - p;
    const auto lk = internal::log_fair_binomial(p), ll = internal::log_fair_binomial(q);
    // exp() of anything below this is 0 or denormal; such pairs cannot affect any tail that
    // is representable, and leaving them out keeps large n affordable.
    const double log_floor = std::log(std::numeric_limits<double>::min());
    std::vector<std::pair<double, double>> atoms;
    atoms.reserve((p + 1) * (q + 1));
    for (std::size_t k = 0; k <= p; ++k)
      for (std::size_t l = 0; l <= q; ++l) {
        const double lprob = lk[k] + ll[l];
        if (lprob < log_floor) continue;
        atoms.emplace_back(internal::correlation_from_counts(n, p, k, l), std::exp(lprob));
      }
    std::sort(atoms.begin(), atoms.end());

    // Merge values equal up to rounding into one support point, represented by the smallest
    // member, so that `tail(v)` at a support value `v` is exactly the suffix sum from `v`.
    double cluster_start = 0.;
    for (const auto& a : atoms) {
      if (values_.empty() || a.first - cluster_start > internal::correlation_tolerance) {
        values_.push_back(a.first);
        probabilities_.push_back(0.);
        cluster_start = a.first;
      }
      probabilities_.back() += a.second;
    }
    // The probabilities are not renormalised: lgamma is accurate to a few ulps of values
    // below 3e4, so they sum to 1 within ~1e-11 as they stand, and leaving them alone keeps
    // that sum a check of the computation rather than a property forced on it.
    tails_.assign(values_.size() + 1, 0.);
    for (std::size_t i = values_.size(); i-- > 0;)
      tails_[i] = std::min(1., tails_[i + 1] + probabilities_[i]); // sums may round above 1
  }

  /// Number of non-erased bits.
  std::size_t bits() const { return n_; }
  /// Number of +1 in the reference over those bits.
  std::size_t positives() const { return p_; }

  /// The distinct values the correlation can take, increasing (values closer than 1e-12 are
  /// merged).
  const std::vector<double>& support() const { return values_; }
  /// The probability of each value of `support()`; they sum to 1 up to rounding.
  const std::vector<double>& probabilities() const { return probabilities_; }

  /// P(corr >= c) under the null hypothesis: the false-positive probability of a detector
  /// that accepts when the correlation is at least `c`, and the p-value of an observed
  /// correlation `c`. Support values within 1e-12 below `c` count as >= c, so that the
  /// p-value of an observed correlation never loses the atom it sits on to rounding.
  double tail(double c) const
  {
    const auto it = std::lower_bound(values_.begin(), values_.end(), c - internal::correlation_tolerance);
    return tails_[std::size_t(it - values_.begin())];
  }

  /// The smallest support value `t` with P(corr >= t) <= `false_positive_rate`: the least
  /// correlation threshold whose false-positive probability does not exceed the rate.
  /// Because the distribution is discrete, the achieved rate `tail(t)` is usually somewhat
  /// below the requested one. Returns `+infinity` (greater than every possible correlation,
  /// so nothing is ever accepted) when no support value qualifies, for instance for a
  /// constant reference or a rate below the probability of the largest value.
  double threshold(double false_positive_rate) const
  {
    // tails_ is non-increasing, so the qualifying indices form a suffix.
    const auto first = std::partition_point(tails_.begin(), tails_.end() - 1,
                                            [&](double t) { return t > false_positive_rate; });
    const std::size_t i = std::size_t(first - tails_.begin());
    return i < values_.size() ? values_[i] : std::numeric_limits<double>::infinity();
  }

private:
  std::size_t n_, p_;
  std::vector<double> values_, probabilities_;
  std::vector<double> tails_; // tails_[i] = P(corr >= values_[i]); tails_.back() = 0
};

/// \ingroup cgal_wm_statistics
/// The probability that `extracted` bits drawn at random (no watermark) correlate with
/// `reference` at least as well as the given ones do: the p-value of the observation.
///
/// The null distribution is built for the non-erased positions only, so erasures neither
/// help nor hurt. Builds a `Correlation_null_distribution`, so the cost is O(n^2 log n); when
/// many vectors are tested against the same reference and erasure pattern, build the
/// distribution once and call `tail()` instead. When the correlation is undefined and set to
/// 0 (constant vectors, fewer than two bits) the result is P(corr >= 0), which is 1 for a
/// constant reference and above 1/2 otherwise: such an observation is no evidence.
///
/// @param extracted the extracted bits: +1, -1, or 0 for an erased bit
/// @param reference the embedded bits: +1 or -1
/// @pre same as `linear_correlation()`
inline double false_positive_probability(const std::vector<int>& extracted, const std::vector<int>& reference)
{
  const auto c = internal::correlation_counts(extracted, reference);
  const double value = internal::correlation_from_counts(c.n, c.p, c.k, c.l);
  return Correlation_null_distribution(c.n, c.p).tail(value);
}

/// \ingroup cgal_wm_statistics
/// Summary of the correlations between random watermarks and a designated one.
struct Null_monte_carlo {
  /// Mean correlation.
  double mean = 0.;
  /// Largest absolute correlation.
  double max_abs = 0.;
  /// Largest correlation.
  double max = 0.;
};

/// \ingroup cgal_wm_statistics
/// Correlates `trials` random +1/-1 watermarks of the length of `reference` with it and
/// summarises the results (Fig. 5 of Yin et al.: mean and maximum correlation of 10,000
/// random watermarks against a designated one). The bits are drawn with `gen.sign()`, in
/// order, one watermark after the other, so the result is reproducible from the generator's
/// key and purpose. All fields are 0 when `trials` is 0.
///
/// @param reference the designated watermark: +1 or -1 entries
/// @param trials number of random watermarks
/// @param gen the source of the random bits; it is advanced by `trials * reference.size()` draws
inline Null_monte_carlo monte_carlo_null(const std::vector<int>& reference, std::size_t trials, Keyed_generator& gen)
{
  Null_monte_carlo out;
  if (trials == 0) return out;
  std::vector<int> w(reference.size());
  double sum = 0.;
  out.max = -std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < trials; ++t) {
    for (auto& b : w) b = gen.sign();
    const double c = linear_correlation(w, reference).value;
    sum += c;
    out.max = std::max(out.max, c);
    out.max_abs = std::max(out.max_abs, std::abs(c));
  }
  out.mean = sum / double(trials);
  return out;
}

} // namespace cgal_wm

#endif // CGAL_WM_STATISTICS_H
