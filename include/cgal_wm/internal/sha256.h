// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_SHA256_H
#define CGAL_WM_INTERNAL_SHA256_H

// SHA-256 (FIPS 180-4) and HMAC-SHA-256 (RFC 2104), self-contained so that the library needs
// no cryptographic dependency. They authenticate watermark records (see record.h); the test
// suite checks them against the RFC 4231 vectors.

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <string>

namespace cgal_wm {
namespace internal {

using Sha256_digest = std::array<unsigned char, 32>;

class Sha256 {
public:
  void update(const std::string& bytes) { update(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()); }

  void update(const unsigned char* p, std::size_t n)
  {
    length_ += std::uint64_t(n);
    if (fill_) { // complete the pending block first
      const std::size_t take = std::min(n, std::size_t(64) - fill_);
      std::memcpy(block_ + fill_, p, take);
      fill_ += take;
      p += take;
      n -= take;
      if (fill_ < 64) return;
      compress(block_);
      fill_ = 0;
    }
    for (; n >= 64; p += 64, n -= 64) compress(p); // whole blocks straight from the input
    std::memcpy(block_, p, n);
    fill_ = n;
  }

  Sha256_digest finish()
  {
    const std::uint64_t bits = length_ * 8u;
    const unsigned char one = 0x80, zero = 0;
    update(&one, 1);
    while (fill_ != 56) update(&zero, 1);
    unsigned char len[8];
    for (int i = 0; i < 8; ++i) len[i] = static_cast<unsigned char>(bits >> (56 - 8 * i));
    update(len, 8);
    Sha256_digest out;
    for (int i = 0; i < 8; ++i)
      for (int b = 0; b < 4; ++b) out[std::size_t(4 * i + b)] = static_cast<unsigned char>(h_[i] >> (24 - 8 * b));
    return out;
  }

private:
  static std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

  void compress(const unsigned char* block)
  {
    static const std::uint32_t k[64] = {
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
        0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
        0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
        0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
        0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
        0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
        0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};
    std::uint32_t w[64];
    for (int i = 0; i < 16; ++i)
      w[i] = std::uint32_t(block[4 * i]) << 24 | std::uint32_t(block[4 * i + 1]) << 16 |
             std::uint32_t(block[4 * i + 2]) << 8 | std::uint32_t(block[4 * i + 3]);
    for (int i = 16; i < 64; ++i) {
      const std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      const std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    std::uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6], h = h_[7];
    for (int i = 0; i < 64; ++i) {
      const std::uint32_t t1 = h + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & f) ^ (~e & g)) + k[i] + w[i];
      const std::uint32_t t2 = (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
      h = g;
      g = f;
      f = e;
      e = d + t1;
      d = c;
      c = b;
      b = a;
      a = t1 + t2;
    }
    h_[0] += a; h_[1] += b; h_[2] += c; h_[3] += d; h_[4] += e; h_[5] += f; h_[6] += g; h_[7] += h;
  }

  std::uint32_t h_[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  unsigned char block_[64] = {};
  std::size_t fill_ = 0;
  std::uint64_t length_ = 0;
};

inline Sha256_digest sha256(const std::string& bytes)
{
  Sha256 s;
  s.update(bytes);
  return s.finish();
}

inline std::string digest_bytes(const Sha256_digest& d) { return std::string(d.begin(), d.end()); }

// HMAC-SHA-256 of `message` under `key` (RFC 2104, block size 64).
inline Sha256_digest hmac_sha256(const std::string& key, const std::string& message)
{
  std::string k = key.size() > 64 ? digest_bytes(sha256(key)) : key;
  k.resize(64, '\0');
  std::string ipad(64, '\0'), opad(64, '\0');
  for (std::size_t i = 0; i < 64; ++i) {
    ipad[i] = char(static_cast<unsigned char>(k[i]) ^ 0x36u);
    opad[i] = char(static_cast<unsigned char>(k[i]) ^ 0x5cu);
  }
  Sha256 inner;
  inner.update(ipad);
  inner.update(message);
  Sha256 outer;
  outer.update(opad);
  outer.update(digest_bytes(inner.finish()));
  return outer.finish();
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_SHA256_H
