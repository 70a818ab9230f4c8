// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_RANDOM_H
#define CGAL_WM_RANDOM_H

/// \file random.h
/// The keyed pseudo-random generator behind every random choice of cgal_wm (watermark bits,
/// the order in which coarse vertices are picked, message whitening). It is specified bit for
/// bit so that the same key gives the same watermark on every platform and standard library;
/// `std::` distributions are never used for that reason.
///
/// Specification:
/// - the seed of a stream is the 64-bit FNV-1a hash (offset basis 0xcbf29ce484222325, prime
///   0x100000001b3) of the bytes of the key, followed by one zero byte, followed by the bytes
///   of the stream's purpose (e.g. "bits", "order");
/// - the stream is SplitMix64: `state += 0x9e3779b97f4a7c15; z = state;
///   z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9; z = (z ^ (z >> 27)) * 0x94d049bb133111eb;
///   return z ^ (z >> 31);`
/// - `below(n)` draws an integer uniformly in [0, n) by rejection: with
///   `limit = 2^64 - (2^64 mod n)`, draw until `x < limit` and return `x mod n`;
/// - `sign()` is +1 when the top bit of the next draw is set, -1 otherwise;
/// - `uniform01()` is `(next() >> 11) * 2^-53`.
///
/// This is a reproducible generator, not a cryptographic one: the secrecy of a watermark rests
/// on the key being unknown, not on the generator being unpredictable.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// 64-bit FNV-1a hash of the `n` bytes at `p`, continuing from `h`.
inline std::uint64_t fnv1a64(const unsigned char* p, std::size_t n, std::uint64_t h = 0xcbf29ce484222325ULL)
{
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// \ingroup cgal_wm_watermark
/// 64-bit FNV-1a hash of `bytes`, continuing from `h`.
inline std::uint64_t fnv1a64(const std::string& bytes, std::uint64_t h = 0xcbf29ce484222325ULL)
{
  return fnv1a64(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), h);
}

/// \ingroup cgal_wm_watermark
/// SplitMix64 stream seeded from a key and a purpose; see the file documentation.
class Keyed_generator {
public:
  /// Seeds the stream of `purpose` for `key`.
  Keyed_generator(const std::string& key, const std::string& purpose)
  {
    std::uint64_t h = fnv1a64(key);
    h ^= 0u; // the separating zero byte
    h *= 0x100000001b3ULL;
    state_ = fnv1a64(purpose, h);
  }
  /// Seeds the stream directly (for statistics and tests).
  explicit Keyed_generator(std::uint64_t seed) : state_(seed) {}

  /// The next 64-bit output.
  std::uint64_t next()
  {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  /// Uniform integer in [0, n), without modulo bias. \pre n > 0
  std::uint64_t below(std::uint64_t n)
  {
    const std::uint64_t limit = n ? std::uint64_t(0) - (std::uint64_t(0) - n) % n : 0; // 2^64 - (2^64 mod n)
    for (;;) {
      const std::uint64_t x = next();
      if (limit == 0 || x < limit) return x % n;
    }
  }

  /// +1 or -1 with equal probability.
  int sign() { return (next() >> 63) ? 1 : -1; }

  /// Uniform double in [0, 1) with 53 random bits.
  double uniform01() { return double(next() >> 11) * 0x1.0p-53; }

  /// Fisher–Yates shuffle of `v` (from the last element down, swapping with `below(i + 1)`).
  template <typename T>
  void shuffle(std::vector<T>& v)
  {
    for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[below(i)]);
  }

private:
  std::uint64_t state_;
};

/// \ingroup cgal_wm_watermark
/// `m` watermark bits (+1 / -1) drawn from the "bits" stream of `key`.
inline std::vector<int> watermark_bits(const std::string& key, std::size_t m)
{
  Keyed_generator g(key, "bits");
  std::vector<int> w(m);
  for (auto& b : w) b = g.sign();
  return w;
}

} // namespace cgal_wm

#endif // CGAL_WM_RANDOM_H
