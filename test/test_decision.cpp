// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// decision.h: the decision on extracted bits, erasures, the message, the union bound.

#include <cgal_wm/decision.h>

#include <catch2/catch.hpp>

#include <algorithm>

#include <string>
#include <vector>

namespace {

cgal_wm::Watermark_record record_of(std::size_t bits)
{
  cgal_wm::Watermark_record r;
  r.bits = bits;
  r.requested_bits = bits;
  return r;
}

} // namespace

TEST_CASE("the decision follows the exact null as bits are flipped or erased", "[decision]")
{
  const std::size_t n = 120;
  const std::string key = "owner";
  const auto record = record_of(n);
  const auto w = cgal_wm::watermark_bits(key, n);

  // The key's own bits: perfect correlation, far below any usual false-positive rate.
  const auto exact = cgal_wm::decide_watermark(w, record, key);
  CHECK(exact.correlation == Approx(1.));
  CHECK(exact.bits == n);
  CHECK(exact.erased == 0);
  CHECK(exact.detected);
  CHECK(exact.p_value < 1e-20);
  CHECK(exact.correlation >= exact.threshold);

  // Flip bits one by one: the p-value never decreases, the verdict is always p <= rate and it
  // agrees with the correlation threshold, and the exact null gives the same p-value.
  std::vector<int> x = w;
  double previous = 0.;
  bool lost = false;
  for (std::size_t k = 0; k < n; ++k) {
    x[k] = -x[k];
    const auto d = cgal_wm::decide_watermark(x, record, key, 1e-6);
    CHECK(d.p_value >= previous);
    previous = d.p_value;
    CHECK(d.detected == (d.p_value <= 1e-6));
    CHECK(d.detected == (d.correlation >= d.threshold));
    const auto plus = std::size_t(std::count(w.begin(), w.end(), 1));
    CHECK(d.p_value == cgal_wm::Correlation_null_distribution(n, plus).tail(d.correlation));
    lost = lost || !d.detected;
  }
  CHECK(lost);
  CHECK(previous == Approx(1.)); // every bit flipped: correlation -1

  // Erasures leave the comparison: half the bits erased, the rest right, is a perfect
  // correlation over half as many bits, hence a larger p-value than with none erased.
  std::vector<int> half = w;
  for (std::size_t k = 0; k < n; k += 2) half[k] = 0;
  const auto h = cgal_wm::decide_watermark(half, record, key);
  CHECK(h.erased == n / 2);
  CHECK(h.bits == n - n / 2);
  CHECK(h.correlation == Approx(1.));
  CHECK(h.p_value > exact.p_value);

  // Everything erased: nothing to decide on.
  const auto none = cgal_wm::decide_watermark(std::vector<int>(n, 0), record, key);
  CHECK(none.bits == 0);
  CHECK(none.erased == n);
  CHECK_FALSE(none.detected);
  CHECK(none.p_value == Approx(1.));
}

TEST_CASE("the decision reads a message from the extracted bits, never from the record", "[decision]")
{
  const std::string key = "owner", text = "(c) ACME";
  const std::size_t n = 240;
  auto record = record_of(n);
  record.message_bytes = text.size();
  record.message = text;
  const auto bits = cgal_wm::encode_message(text, key, n);

  const auto d = cgal_wm::decide_watermark(bits, record, key);
  CHECK(d.has_message);
  CHECK(d.message_valid);
  CHECK(d.message == text);
  CHECK(d.detected);

  // The same extracted bits under another key: the message does not decode (the code is
  // keyed) and the correlation with the other key's reference is not significant.
  const auto other = cgal_wm::decide_watermark(bits, record, "thief");
  CHECK_FALSE(other.message_valid);
  CHECK(other.message.empty());
  CHECK_FALSE(other.detected);
}

TEST_CASE("the combined p-value is the union bound of the two", "[decision]")
{
  CHECK(cgal_wm::combined_p_value(0.3, 0.6) == Approx(0.6));
  CHECK(cgal_wm::combined_p_value(0.5, 1e-8) == Approx(2e-8));
  CHECK(cgal_wm::combined_p_value(0.9, 0.8) == 1.);
  for (const double a : {0., 1e-12, 0.01, 0.4, 1.})
    for (const double b : {0., 1e-9, 0.2, 0.7, 1.}) {
      const double c = cgal_wm::combined_p_value(a, b);
      CHECK(c <= 1.);
      CHECK(c >= std::min(a, b));
      CHECK(c == cgal_wm::combined_p_value(b, a));
    }
  for (const auto s : {cgal_wm::Detection_statistic::sign, cgal_wm::Detection_statistic::informed,
                       cgal_wm::Detection_statistic::combined})
    CHECK(cgal_wm::statistic_from_name(cgal_wm::statistic_name(s)) == s);
  CHECK_THROWS_AS(cgal_wm::statistic_from_name("median"), cgal_wm::Error);
}
