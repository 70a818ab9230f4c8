// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// The correlation statistic, its exact null distribution and the keyed generator. Every
// bound below follows from the mathematics (exact identities, or k standard errors of a
// binomial estimate around the exact probability); none is fitted to the observed output.
// All random input comes from fixed keys, so each run checks the same numbers.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/random.h>
#include <cgal_wm/statistics.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace {

// Eq. 7 written out literally, on the positions where `extracted` is not 0.
double brute_force_correlation(const std::vector<int>& extracted, const std::vector<int>& reference)
{
  std::vector<double> a, b;
  for (std::size_t i = 0; i < extracted.size(); ++i)
    if (extracted[i] != 0) {
      a.push_back(extracted[i]);
      b.push_back(reference[i]);
    }
  const std::size_t n = a.size();
  if (n < 2) return 0.;
  double ma = 0., mb = 0.;
  for (std::size_t i = 0; i < n; ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= double(n);
  mb /= double(n);
  double sab = 0., saa = 0., sbb = 0.;
  for (std::size_t i = 0; i < n; ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  // A constant +1/-1 vector has a centred sum of squares of exactly 0 (its mean is exactly
  // +-1); any other one has at least 4 (n - 1) / n >= 2.
  if (saa < 1e-9 || sbb < 1e-9) return 0.;
  return sab / std::sqrt(saa * sbb);
}

std::vector<int> random_signs(std::size_t m, cgal_wm::Keyed_generator& g)
{
  std::vector<int> w(m);
  for (auto& b : w) b = g.sign();
  return w;
}

// Random -1 / 0 / +1 entries, each with probability 1/3.
std::vector<int> random_with_erasures(std::size_t m, cgal_wm::Keyed_generator& g)
{
  std::vector<int> w(m);
  for (auto& b : w) b = int(g.below(3)) - 1;
  return w;
}

std::size_t count_positive(const std::vector<int>& w)
{
  std::size_t p = 0;
  for (int b : w) p += b == 1;
  return p;
}

// Standard error of a binomial proportion estimated from `trials` draws when the true
// probability is `p`.
double standard_error(double p, std::size_t trials) { return std::sqrt(p * (1. - p) / double(trials)); }

} // namespace

TEST_CASE("linear correlation of identical and negated bits", "[statistics]")
{
  cgal_wm::Keyed_generator g("statistics", "identity");
  const auto w = random_signs(100, g);
  std::vector<int> neg(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) neg[i] = -w[i];

  const auto same = cgal_wm::linear_correlation(w, w);
  CHECK(same.value == Approx(1.).margin(1e-15));
  CHECK(same.bits == 100);
  CHECK(same.erased == 0);
  CHECK(cgal_wm::linear_correlation(neg, w).value == Approx(-1.).margin(1e-15));
}

TEST_CASE("linear correlation excludes and counts erasures", "[statistics]")
{
  cgal_wm::Keyed_generator g("statistics", "erasures");
  const auto reference = random_signs(60, g);
  auto extracted = random_signs(60, g);
  std::vector<int> kept_extracted, kept_reference;
  std::size_t erased = 0;
  for (std::size_t i = 0; i < extracted.size(); ++i) {
    if (i % 4 == 1) {
      extracted[i] = 0;
      ++erased;
    } else {
      kept_extracted.push_back(extracted[i]);
      kept_reference.push_back(reference[i]);
    }
  }
  const auto c = cgal_wm::linear_correlation(extracted, reference);
  CHECK(c.erased == erased);
  CHECK(c.bits == 60 - erased);
  // Identical to the correlation of the vectors with the erased positions removed.
  CHECK(c.value == cgal_wm::linear_correlation(kept_extracted, kept_reference).value);

  // Erasing exactly the disagreeing positions leaves a perfect correlation.
  std::vector<int> agreeing = random_signs(60, g);
  for (std::size_t i = 0; i < agreeing.size(); ++i)
    if (agreeing[i] != reference[i]) agreeing[i] = 0;
  CHECK(cgal_wm::linear_correlation(agreeing, reference).value == Approx(1.).margin(1e-15));
}

TEST_CASE("linear correlation degenerate cases", "[statistics]")
{
  const std::vector<int> reference{1, -1, 1, 1, -1};
  // Constant extracted vector, constant reference, fewer than two bits: undefined, so 0.
  CHECK(cgal_wm::linear_correlation({1, 1, 1, 1, 1}, reference).value == 0.);
  CHECK(cgal_wm::linear_correlation({1, -1, 1, -1, 1}, {1, 1, 1, 1, 1}).value == 0.);
  const auto one = cgal_wm::linear_correlation({0, 0, 1, 0, 0}, reference);
  CHECK(one.value == 0.);
  CHECK(one.bits == 1);
  CHECK(one.erased == 4);
  const auto none = cgal_wm::linear_correlation({}, {});
  CHECK(none.value == 0.);
  CHECK(none.bits == 0);

  CHECK_THROWS_AS(cgal_wm::linear_correlation({1, -1}, reference), cgal_wm::Mismatch_error);
  CHECK_THROWS_AS(cgal_wm::false_positive_probability({1, -1}, reference), cgal_wm::Mismatch_error);
  CHECK_THROWS_AS(cgal_wm::linear_correlation({1, -1, 2, 1, 1}, reference), cgal_wm::Mismatch_error);
  CHECK_THROWS_AS(cgal_wm::linear_correlation({1, -1, 1, 1, 1}, {1, 0, 1, 1, -1}), cgal_wm::Mismatch_error);
  CHECK_THROWS_AS(cgal_wm::Correlation_null_distribution(10, 11), cgal_wm::Mismatch_error);
}

TEST_CASE("closed form of the correlation agrees with the definition", "[statistics]")
{
  cgal_wm::Keyed_generator g("statistics", "brute force");
  for (std::size_t m : {2u, 3u, 7u, 50u, 251u, 1000u}) {
    for (int trial = 0; trial < 50; ++trial) {
      const auto reference = random_signs(m, g);
      const auto extracted = random_with_erasures(m, g);
      INFO("m = " << m << ", trial " << trial);
      CHECK(cgal_wm::linear_correlation(extracted, reference).value ==
            Approx(brute_force_correlation(extracted, reference)).margin(1e-12));
    }
  }
}

TEST_CASE("exact null distribution is a symmetric probability distribution", "[statistics]")
{
  for (const auto& np : std::vector<std::array<std::size_t, 2>>{{2, 1}, {10, 3}, {50, 25}, {250, 131}, {451, 200}}) {
    const std::size_t n = np[0], p = np[1];
    INFO("n = " << n << ", p = " << p);
    const cgal_wm::Correlation_null_distribution d(n, p);
    const auto& v = d.support();
    const auto& pr = d.probabilities();
    REQUIRE(v.size() == pr.size());
    REQUIRE(!v.empty());
    double total = 0., mean = 0.;
    bool positive = true, increasing = true;
    for (std::size_t i = 0; i < v.size(); ++i) {
      positive = positive && pr[i] > 0.;
      increasing = increasing && (i == 0 || v[i] > v[i - 1]);
      total += pr[i];
      mean += pr[i] * v[i];
    }
    CHECK(positive);
    CHECK(increasing);
    CHECK(total == Approx(1.).margin(1e-10));
    // Negating every extracted bit negates the correlation and preserves the probability.
    CHECK(std::abs(mean) < 1e-12);
    CHECK(v.front() == Approx(-1.).margin(1e-15));
    CHECK(v.back() == Approx(1.).margin(1e-15));
    // corr = 1 only when the extracted bits equal the reference: probability 2^-n.
    CHECK(pr.back() == Approx(std::ldexp(1., -int(n))).epsilon(1e-9));
    CHECK(pr.front() == Approx(pr.back()).epsilon(1e-9));
    CHECK(d.tail(-1.) == Approx(1.).margin(1e-10));
    CHECK(d.tail(1.) == Approx(std::ldexp(1., -int(n))).epsilon(1e-9));
    CHECK(d.tail(1.5) == 0.);
  }
}

TEST_CASE("exact null distribution of a constant reference is a point mass at 0", "[statistics]")
{
  for (std::size_t p : {0u, 40u}) {
    const cgal_wm::Correlation_null_distribution d(40, p);
    REQUIRE(d.support().size() == 1);
    CHECK(d.support()[0] == 0.);
    CHECK(d.tail(0.) == Approx(1.).margin(1e-12));
    CHECK(d.tail(1e-6) == 0.);
    CHECK(d.threshold(0.5) == std::numeric_limits<double>::infinity());
  }
  const std::vector<int> constant(30, 1);
  cgal_wm::Keyed_generator g("statistics", "constant");
  CHECK(cgal_wm::false_positive_probability(random_signs(30, g), constant) == Approx(1.).margin(1e-12));
}

TEST_CASE("exact tail agrees with a Monte-Carlo estimate", "[statistics]")
{
  const std::size_t n = 250, trials = 200000;
  const auto reference = cgal_wm::watermark_bits("statistics reference", n);
  const cgal_wm::Correlation_null_distribution d(n, count_positive(reference));
  const std::vector<double> levels{-0.1, 0., 0.05, 0.1, 0.15, 0.2};
  std::vector<std::size_t> hits(levels.size(), 0);

  cgal_wm::Keyed_generator g("statistics", "tail monte-carlo");
  std::vector<int> w(n);
  for (std::size_t t = 0; t < trials; ++t) {
    for (auto& b : w) b = g.sign();
    const double c = cgal_wm::linear_correlation(w, reference).value;
    for (std::size_t i = 0; i < levels.size(); ++i) hits[i] += c >= levels[i];
  }
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const double exact = d.tail(levels[i]);
    const double estimate = double(hits[i]) / double(trials);
    INFO("c = " << levels[i] << ": exact " << exact << ", Monte-Carlo " << estimate);
    CHECK(std::abs(estimate - exact) <= 4. * standard_error(exact, trials));
  }
}

TEST_CASE("p-values of the exact distribution are calibrated", "[statistics]")
{
  const std::size_t n = 250, trials = 20000;
  const auto reference = cgal_wm::watermark_bits("statistics calibration", n);
  // Every fifth position is erased in all the extracted vectors, so the distribution is the
  // one of the remaining 200 positions.
  std::vector<int> kept_reference;
  for (std::size_t i = 0; i < n; ++i)
    if (i % 5 != 0) kept_reference.push_back(reference[i]);
  const cgal_wm::Correlation_null_distribution d(kept_reference.size(), count_positive(kept_reference));

  const std::vector<double> alphas{0.01, 0.05};
  std::vector<std::size_t> rejections(alphas.size(), 0);
  cgal_wm::Keyed_generator g("statistics", "calibration");
  for (std::size_t t = 0; t < trials; ++t) {
    auto w = random_signs(n, g);
    for (std::size_t i = 0; i < n; i += 5) w[i] = 0;
    const double p_value = d.tail(cgal_wm::linear_correlation(w, reference).value);
    if (t < 20) CHECK(cgal_wm::false_positive_probability(w, reference) == p_value);
    for (std::size_t i = 0; i < alphas.size(); ++i) rejections[i] += p_value <= alphas[i];
  }
  for (std::size_t i = 0; i < alphas.size(); ++i) {
    const double alpha = alphas[i];
    const double fraction = double(rejections[i]) / double(trials);
    // The exact probability that the p-value is at most alpha: the tail at the threshold.
    const double exact = d.tail(d.threshold(alpha));
    INFO("alpha = " << alpha << ": empirical " << fraction << ", exact " << exact);
    CHECK(exact <= alpha);
    CHECK(fraction <= alpha + 4. * standard_error(alpha, trials));
    CHECK(std::abs(fraction - exact) <= 4. * standard_error(exact, trials));
    if (alpha == 0.01) {
      CHECK(fraction >= 0.005);
      CHECK(fraction <= 0.02);
    }
  }
}

TEST_CASE("thresholds are the least support values meeting the rate", "[statistics]")
{
  const auto reference = cgal_wm::watermark_bits("statistics threshold", 250);
  for (std::size_t p : {std::size_t(125), count_positive(reference)}) {
    INFO("p = " << p);
    const cgal_wm::Correlation_null_distribution d(250, p);
    const double t6 = d.threshold(1e-6);
    CHECK(t6 >= 0.28);
    CHECK(t6 <= 0.32);
    for (double rate : {0.5, 0.05, 1e-4, 1e-6, 1e-12}) {
      INFO("rate = " << rate);
      const double t = d.threshold(rate);
      const auto& v = d.support();
      const auto it = std::lower_bound(v.begin(), v.end(), t);
      REQUIRE(it != v.end());
      CHECK(*it == t);
      CHECK(d.tail(t) <= rate);
      if (it != v.begin()) CHECK(d.tail(*(it - 1)) > rate);
    }
    // Below the probability of the largest value, nothing qualifies.
    CHECK(d.threshold(std::ldexp(1., -260)) == std::numeric_limits<double>::infinity());
    CHECK(d.threshold(1.) == d.support().front());
  }
}

TEST_CASE("Monte-Carlo null summary", "[statistics]")
{
  const std::size_t n = 200, trials = 5000;
  const auto reference = cgal_wm::watermark_bits("statistics fig5", n);
  cgal_wm::Keyed_generator g1("statistics", "fig5"), g2("statistics", "fig5");
  const auto s = cgal_wm::monte_carlo_null(reference, trials, g1);
  // The same key gives the same summary, and the generator moved by exactly trials * n draws.
  const auto again = cgal_wm::monte_carlo_null(reference, trials, g2);
  CHECK(s.mean == again.mean);
  CHECK(s.max == again.max);
  cgal_wm::Keyed_generator g3("statistics", "fig5");
  for (std::size_t i = 0; i < trials * n; ++i) g3.next();
  CHECK(g1.next() == g3.next());

  CHECK(s.max <= s.max_abs);
  CHECK(s.max_abs <= 1.);
  CHECK(s.max > 0.);
  // Each correlation has mean 0 and variance of order 1/n (exactly, the variance of the
  // exact distribution), so the mean of `trials` of them is within 4 standard errors of 0.
  const cgal_wm::Correlation_null_distribution d(n, count_positive(reference));
  double variance = 0.;
  for (std::size_t i = 0; i < d.support().size(); ++i)
    variance += d.probabilities()[i] * d.support()[i] * d.support()[i];
  CHECK(std::abs(s.mean) <= 4. * std::sqrt(variance / double(trials)));
  // The largest of `trials` draws exceeds a level of tail probability 1/trials with
  // probability 1 - (1 - 1/trials)^trials ~ 0.63; the bound that holds with near certainty
  // is the one at a far smaller rate.
  CHECK(s.max < d.threshold(1e-3 / double(trials)));

  cgal_wm::Keyed_generator g4("statistics", "fig5");
  const auto empty = cgal_wm::monte_carlo_null(reference, 0, g4);
  CHECK(empty.mean == 0.);
  CHECK(empty.max == 0.);
  CHECK(empty.max_abs == 0.);
}

TEST_CASE("keyed generator reproduces its specification", "[statistics]")
{
  // Values computed from the specification in random.h by a separate implementation.
  cgal_wm::Keyed_generator g("test key", "bits");
  CHECK(g.next() == 0x0ac98350cafd5c45ULL);
  CHECK(g.next() == 0x5ef9c19dbb7005beULL);
  CHECK(g.next() == 0xc94fa6c4468f157eULL);

  // watermark_bits is the sign() stream of purpose "bits".
  cgal_wm::Keyed_generator h("test key", "bits");
  const auto w = cgal_wm::watermark_bits("test key", 64);
  bool same = true;
  for (int b : w) same = same && b == h.sign();
  CHECK(same);
}

TEST_CASE("keyed generator streams differ between keys and purposes", "[statistics]")
{
  auto first = [](const std::string& key, const std::string& purpose) {
    cgal_wm::Keyed_generator g(key, purpose);
    std::array<std::uint64_t, 4> out{};
    for (auto& x : out) x = g.next();
    return out;
  };
  const auto base = first("test key", "bits");
  CHECK(base != first("test key", "order"));
  CHECK(base != first("test key2", "bits"));
  CHECK(base != first("Test key", "bits"));
  // The zero byte between key and purpose keeps "ab" + "c" apart from "a" + "bc".
  CHECK(first("ab", "c") != first("a", "bc"));
  CHECK(base == first("test key", "bits"));
}

TEST_CASE("keyed generator below() and uniform01() ranges", "[statistics]")
{
  cgal_wm::Keyed_generator g("statistics", "below");
  const std::uint64_t big = (std::uint64_t(1) << 63) + 1; // rejects almost half the draws
  for (std::uint64_t n : {std::uint64_t(1), std::uint64_t(2), std::uint64_t(3), std::uint64_t(7),
                          std::uint64_t(1000), big, ~std::uint64_t(0)}) {
    bool in_range = true;
    for (int i = 0; i < 2000; ++i) in_range = in_range && g.below(n) < n;
    INFO("n = " << n);
    CHECK(in_range);
  }
  bool unit = true;
  for (int i = 0; i < 10000; ++i) {
    const double u = g.uniform01();
    unit = unit && u >= 0. && u < 1.;
  }
  CHECK(unit);

  // Chi-square with 6 degrees of freedom: P(X > 50) is about 5e-9 for a uniform generator.
  const std::size_t draws = 70000;
  std::array<std::size_t, 7> counts{};
  for (std::size_t i = 0; i < draws; ++i) ++counts[g.below(7)];
  double chi2 = 0.;
  const double expected = double(draws) / 7.;
  for (std::size_t c : counts) chi2 += (double(c) - expected) * (double(c) - expected) / expected;
  INFO("chi-square = " << chi2);
  CHECK(chi2 < 50.);
}
