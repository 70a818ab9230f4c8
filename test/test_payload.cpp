// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Tests of the message payload: capacity, error handling, round trips, robustness against
// flipped and erased bits, rejection of noise, and the balance of the embedded pattern.

#include <cgal_wm/payload.h>
#include <cgal_wm/random.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

namespace {

using cgal_wm::decode_message;
using cgal_wm::encode_message;
using cgal_wm::Keyed_generator;
using cgal_wm::message_capacity;
using cgal_wm::message_coded_bits;

const std::string acme = "(c) 2026 ACME";
const std::string key = "payload test key";

std::vector<double> to_soft(const std::vector<int>& bits)
{
  return std::vector<double>(bits.begin(), bits.end());
}

// `n` random bytes, any value 0..255 included.
std::string random_bytes(std::size_t n, std::uint64_t seed)
{
  Keyed_generator g(seed);
  std::string s(n, '\0');
  for (auto& c : s) c = static_cast<char>(g.below(256));
  return s;
}

// `k` distinct positions in [0, n), drawn with the keyed generator.
std::vector<std::size_t> random_positions(std::size_t n, std::size_t k, std::uint64_t seed)
{
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), std::size_t(0));
  Keyed_generator(seed).shuffle(idx);
  idx.resize(k);
  return idx;
}

void flip(std::vector<double>& soft, const std::vector<std::size_t>& positions)
{
  for (std::size_t p : positions) soft[p] = -soft[p];
}

} // namespace

TEST_CASE("the channel code and the CRC are the standard ones", "[payload]")
{
  // A single one followed by the tail gives the impulse response of generators 0171 and
  // 0133, read most significant tap first and interleaved: its weight is the free distance 10.
  const auto coded = cgal_wm::internal::conv_encode({1});
  const std::vector<unsigned char> impulse{1, 1, 1, 0, 1, 1, 1, 1, 0, 0, 0, 1, 1, 1};
  CHECK(coded == impulse);
  // The CRC-32 check value of "123456789".
  CHECK(cgal_wm::internal::crc32("123456789") == 0xCBF43926u);
}

TEST_CASE("message capacity functions are consistent", "[payload]")
{
  CHECK(message_coded_bits(1) == 92);
  CHECK(message_coded_bits(acme.size()) == 284);
  CHECK(message_coded_bits(255) == 4156);
  // The figures quoted in the documentation of payload.h.
  CHECK(message_capacity(250) == 10);
  CHECK(message_capacity(500) == 26);
  CHECK(message_capacity(1000) == 57);

  for (std::size_t b = 0; b < 5000; ++b) {
    INFO("available bits " << b);
    const std::size_t L = message_capacity(b);
    if (b < message_coded_bits(1)) {
      CHECK(L == 0);
      continue;
    }
    REQUIRE(L >= 1);
    REQUIRE(L <= cgal_wm::max_message_bytes);
    CHECK(message_coded_bits(L) <= b);
    if (L < cgal_wm::max_message_bytes) CHECK(b < message_coded_bits(L + 1));
  }
  CHECK(message_capacity(std::size_t(1) << 20) == cgal_wm::max_message_bytes);
}

TEST_CASE("bad message requests are rejected with Message_error", "[payload]")
{
  using cgal_wm::Message_error;
  CHECK_THROWS_AS(encode_message("", key, 1000), Message_error);
  CHECK_THROWS_AS(encode_message(std::string(256, 'a'), key, 100000), Message_error);
  CHECK_THROWS_AS(encode_message(acme, key, message_coded_bits(acme.size()) - 1), Message_error);
  CHECK_THROWS_AS(encode_message(acme, key, 0), Message_error);
  CHECK_NOTHROW(encode_message(acme, key, message_coded_bits(acme.size())));
  CHECK_NOTHROW(encode_message(std::string(255, 'a'), key, message_coded_bits(255)));
  // Every library exception is a cgal_wm::Error, and the message explains the problem.
  CHECK_THROWS_AS(encode_message("", key, 1000), cgal_wm::Error);
  CHECK_THROWS_WITH(encode_message(acme, key, 250), Catch::Contains("284") &&
                                                         Catch::Contains("250") &&
                                                         Catch::Contains("10 bytes"));

  const std::vector<double> short_soft(message_coded_bits(acme.size()) - 1, 1.);
  CHECK_THROWS_AS(decode_message(short_soft, acme.size(), key), Message_error);
  const std::vector<double> soft(10000, 1.);
  CHECK_THROWS_AS(decode_message(soft, 0, key), Message_error);
  CHECK_THROWS_AS(decode_message(soft, 256, key), Message_error);
}

TEST_CASE("messages survive a clean round trip", "[payload]")
{
  const std::vector<std::string> texts{
      acme,
      "\xC2\xA9 2026 ACME", // "© 2026 ACME" in UTF-8
      "x",
      std::string("\0\0a\0", 4), // zero bytes are ordinary bytes
      random_bytes(255, 7),
  };
  REQUIRE(texts[1].size() == 12);
  for (const std::string& text : texts) {
    const std::size_t n = message_coded_bits(text.size());
    for (std::size_t total : {n, n + 7, n * 5 / 2}) {
      INFO("message of " << text.size() << " bytes in " << total << " bits");
      const std::vector<int> embedded = encode_message(text, key, total);
      REQUIRE(embedded.size() == total);
      for (int v : embedded) REQUIRE((v == 1 || v == -1));

      const auto decoded = decode_message(to_soft(embedded), text.size(), key);
      CHECK(decoded.valid);
      CHECK(decoded.text == text);
      CHECK(decoded.corrected_bits == 0);

      // Only the signs matter for a clean channel; low confidence everywhere is no damage.
      std::vector<double> weak = to_soft(embedded);
      for (double& v : weak) v *= 0.05;
      const auto weak_decoded = decode_message(weak, text.size(), key);
      CHECK(weak_decoded.valid);
      CHECK(weak_decoded.text == text);
    }
  }
}

TEST_CASE("the code corrects what its free distance guarantees", "[payload]")
{
  // Without repetition each watermark bit is one coded bit, and every terminated codeword
  // differs from another in at least 10 bits, so any e flips and f erasures with
  // 2 e + f < 10 are corrected, whatever their positions; the flipped bits are exactly the
  // ones reported as corrected.
  const std::size_t n = message_coded_bits(acme.size());
  const std::vector<int> embedded = encode_message(acme, key, n);
  for (std::size_t errors = 0; errors <= 4; ++errors) {
    const std::size_t erasures = 9 - 2 * errors;
    for (std::uint64_t trial = 0; trial < 100; ++trial) {
      INFO(errors << " flips, " << erasures << " erasures, trial " << trial);
      const auto positions = random_positions(n, errors + erasures, 100 * errors + trial);
      std::vector<double> soft = to_soft(embedded);
      for (std::size_t i = 0; i < positions.size(); ++i) {
        if (i < errors) soft[positions[i]] = -soft[positions[i]];
        else soft[positions[i]] = (i % 2) ? 0. : std::numeric_limits<double>::quiet_NaN();
      }
      const auto decoded = decode_message(soft, acme.size(), key);
      REQUIRE(decoded.valid);
      REQUIRE(decoded.text == acme);
      REQUIRE(decoded.corrected_bits == errors);
    }
  }
}

TEST_CASE("messages survive 5% flipped bits with repetition", "[payload]")
{
  const std::size_t total = message_coded_bits(acme.size()) * 5 / 2;
  const std::vector<int> embedded = encode_message(acme, key, total);
  const std::size_t flips = total / 20;
  for (std::uint64_t trial = 0; trial < 100; ++trial) {
    INFO("trial " << trial);
    std::vector<double> soft = to_soft(embedded);
    flip(soft, random_positions(total, flips, 1000 + trial));
    const auto decoded = decode_message(soft, acme.size(), key);
    REQUIRE(decoded.valid);
    REQUIRE(decoded.text == acme);
  }
}

TEST_CASE("messages survive a cropped quarter of the bits", "[payload]")
{
  // The erased bits are a contiguous block of embedded positions, as a cropped region of the
  // mesh would give; the interleaver spreads them over the code.
  const std::size_t n = message_coded_bits(acme.size());
  for (std::size_t total : {n, n * 5 / 2}) {
    const std::vector<int> embedded = encode_message(acme, key, total);
    const std::size_t cropped = total / 4;
    for (std::uint64_t trial = 0; trial < 100; ++trial) {
      INFO(total << " bits, trial " << trial);
      std::vector<double> soft = to_soft(embedded);
      const std::size_t start = Keyed_generator(2000 + trial).below(total - cropped + 1);
      for (std::size_t i = start; i < start + cropped; ++i) soft[i] = 0.;
      const auto decoded = decode_message(soft, acme.size(), key);
      REQUIRE(decoded.valid);
      REQUIRE(decoded.text == acme);
      CHECK(decoded.corrected_bits == 0);
    }
  }
}

TEST_CASE("noise is reported unreadable, never as a wrong message", "[payload]")
{
  // Flipping each bit with probability 1/2 leaves pure noise. A wrong payload passes the
  // CRC-32 with probability 2^-32, so over these 2000 trials even one acceptance has a
  // probability of about 5e-7; a correct decode of noise is less likely still.
  const std::size_t n = message_coded_bits(acme.size());
  for (std::size_t total : {n, n * 5 / 2}) {
    const std::vector<int> embedded = encode_message(acme, key, total);
    std::size_t garbled = 0, accepted = 0;
    for (std::uint64_t trial = 0; trial < 1000; ++trial) {
      Keyed_generator noise(3000 + trial);
      std::vector<double> soft = to_soft(embedded);
      for (double& v : soft) v *= noise.sign();
      const auto decoded = decode_message(soft, acme.size(), key);
      if (decoded.valid) ++accepted;
      if (decoded.valid && decoded.text != acme) ++garbled;
      if (!decoded.valid) CHECK(decoded.text.empty());
    }
    INFO(total << " bits");
    CHECK(garbled == 0);
    CHECK(accepted == 0);
  }

  // Decoding with another key is noise too.
  const auto other = decode_message(to_soft(encode_message(acme, key, 2 * n)), acme.size(),
                                    "another key");
  CHECK_FALSE(other.valid);
  CHECK(other.text.empty());
}

TEST_CASE("an entirely erased watermark is unreadable", "[payload]")
{
  const std::size_t n = message_coded_bits(acme.size());
  for (std::size_t total : {n, 3 * n}) {
    const auto decoded = decode_message(std::vector<double>(total, 0.), acme.size(), key);
    CHECK_FALSE(decoded.valid);
    CHECK(decoded.text.empty());
    CHECK(decoded.corrected_bits == 0);
  }
}

TEST_CASE("whitening balances the embedded pattern", "[payload]")
{
  // Zero bytes code to long runs of equal bits; after whitening the +/-1 values are
  // independent fair signs, so their sum is within 4 standard deviations (sqrt(total)) of 0
  // except with probability 6e-5 per case.
  for (std::size_t bytes : {std::size_t(13), std::size_t(255)}) {
    const std::string zeros(bytes, '\0');
    const std::size_t n = message_coded_bits(bytes);
    for (std::size_t total : {n, 3 * n}) {
      for (const std::string k : {"key A", "key B", "key C"}) {
        const std::vector<int> embedded = encode_message(zeros, k, total);
        const long sum = std::accumulate(embedded.begin(), embedded.end(), 0L);
        INFO(bytes << " zero bytes in " << total << " bits, key " << k << ": sum " << sum);
        CHECK(std::abs(double(sum)) <= 4. * std::sqrt(double(total)));
      }
    }
  }
}
