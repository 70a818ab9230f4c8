// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_PAYLOAD_H
#define CGAL_WM_PAYLOAD_H

/// \file payload.h
/// Carrying a short text message (e.g. "(c) 2026 ACME") in the watermark bits, and reading it
/// back from damaged bits.
///
/// The decoder takes one soft value in [-1, +1] per watermark bit: its sign is the bit (+1 is
/// a one, -1 a zero), its magnitude the confidence, and 0 means the bit is erased (its vertex
/// was cropped away). Detection reads the message twice when it must: first from the sign
/// test's hard bits (decide_watermark(): ±1 and 0, every bit weighed alike and only erasures
/// without weight), then, if that fails its CRC, from the informed detector's values y_k /
/// max |y_k| (decide_informed()), whose magnitudes are the weights of the matched filter, so
/// unreliable bits count for less. After attacks a sizeable fraction of the signs can be wrong, and
/// cropping erases whole regions at once. The message therefore goes through four layers:
///
/// 1. **Payload**: the L bytes of the text (1 <= L <= 255; the decoder is told L, which the
///    embedding record stores) followed by their CRC-32 (`boost::crc_32_type`, sent big-endian),
///    every byte most significant bit first: 8 L + 32 bits. The CRC is what lets the decoder
///    say "unreadable" instead of returning garbage: a wrong payload passes it with
///    probability 2^-32, about 2.3e-10.
/// 2. **Channel code**: the standard rate-1/2, constraint-length-7 convolutional code
///    (generators 0171 and 0133 octal, free distance 10), zero-terminated by 6 tail bits, so
///    the N = 2 (8 L + 38) coded bits are decoded by a soft-decision Viterbi search that ends
///    in state 0. Erased bits contribute nothing to the path metrics.
/// 3. **Repetition and interleaving**: the coded bits are repeated cyclically to fill all
///    `total_bits` watermark bits (watermark bit slot j carries coded bit j mod N; the decoder
///    adds the soft values of all copies), then the slots are permuted by the key's
///    "interleave" stream, so that the bits lost in one cropped region, or in one badly
///    distorted region, are spread thinly over the whole code instead of forming a burst the
///    Viterbi decoder cannot bridge.
/// 4. **Whitening**: every embedded bit is XOR-ed with the key's "whiten" stream, so the +/-1
///    pattern is balanced whatever the text (a run of zero bytes would otherwise give a long
///    run of equal bits, which biases the embedding and betrays the message structure).
///
/// Capacity: a message of L bytes needs `message_coded_bits(L)` = 16 L + 76 watermark bits.
/// 250 watermark bits carry 10 bytes, 500 bits carry 26 bytes, 1000 bits carry 57 bytes, and the
/// longest message (255 bytes) needs 4156 bits. Lengths are in bytes of UTF-8: an ASCII
/// character takes one byte, "©" takes two, so "(c) 2026 ACME" (13 bytes) needs 284 bits and
/// "© 2026 ACME" (12 bytes) needs 268. Bits beyond the minimum are not wasted: they become
/// repeated copies, which is what makes the code survive high error rates (the code alone,
/// at exactly the minimum length, is meant for a few percent of wrong signs). How many bits a
/// mesh carries is the embedder's business: `Watermark_embedder::embed_message()` lowers the
/// threshold and refines the level until a text's coded bits fit.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/random.h>

#include <CGAL/assertions.h>

#include <boost/crc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_errors
/// A message cannot be encoded or decoded as asked: the text is empty or longer than
/// `max_message_bytes`, or there are too few watermark bits for it. The message says which,
/// and how many bytes would fit.
class Message_error : public Error {
public:
  explicit Message_error(const std::string& what) : Error(what) {}
};

/// \ingroup cgal_wm_watermark
/// The longest message, in bytes; the embedding record stores the length in one byte.
constexpr std::size_t max_message_bytes = 255;

/// \ingroup cgal_wm_watermark
/// The result of `decode_message()`.
struct Decoded_message {
  /// `true` when the decoded payload passed its CRC-32 check, i.e. the text can be trusted.
  bool valid = false;
  /// The message when `valid`, empty otherwise.
  std::string text;
  /// The number of coded bits whose hard decision (the sign of the sum of the soft values of
  /// their copies) disagrees with the re-encoded decoded payload; erased coded bits (sum 0)
  /// are not counted. It measures how much damage the channel code had to repair, and is
  /// filled in also when the message is not valid.
  std::size_t corrected_bits = 0;
};

/// \ingroup cgal_wm_watermark
/// The number of watermark bits needed by a message of `message_bytes` bytes:
/// 2 (8 `message_bytes` + 32 + 6), the payload with its CRC-32 and the 6 tail bits, at code
/// rate 1/2. `total_bits` in `encode_message()` must be at least this.
inline std::size_t message_coded_bits(std::size_t message_bytes)
{
  return 2 * (8 * message_bytes + 32 + 6);
}

/// \ingroup cgal_wm_watermark
/// The largest message length, in bytes, that fits in `available_bits` watermark bits: the
/// largest L <= `max_message_bytes` with `message_coded_bits(L) <= available_bits`, or 0 when
/// not even a one-byte message fits (fewer than 92 bits).
inline std::size_t message_capacity(std::size_t available_bits)
{
  if (available_bits < message_coded_bits(1)) return 0;
  return std::min(max_message_bytes, (available_bits - message_coded_bits(0)) / 16);
}

namespace internal {

// Constraint length 7: 64 states, 6 tail bits.
constexpr int conv_memory = 6;
constexpr unsigned conv_states = 1u << conv_memory;
constexpr unsigned conv_g0 = 0171, conv_g1 = 0133;

inline unsigned parity(unsigned x)
{
  x ^= x >> 4;
  x ^= x >> 2;
  x ^= x >> 1;
  return x & 1u;
}

// The two output bits for input bit `u` entering the encoder in `state` (the previous six
// inputs, the most recent one in bit 5). The register is u followed by the state, so the
// next state is register >> 1.
inline void conv_outputs(unsigned state, unsigned u, unsigned& c0, unsigned& c1)
{
  const unsigned reg = (u << conv_memory) | state;
  c0 = parity(reg & conv_g0);
  c1 = parity(reg & conv_g1);
}

inline std::uint32_t crc32(const std::string& bytes)
{
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

// Payload bits (0/1) of `text`: its bytes, then the CRC-32 big-endian, MSB first.
inline std::vector<unsigned char> payload_bits(const std::string& text)
{
  std::vector<unsigned char> bits;
  bits.reserve(8 * text.size() + 32);
  auto put = [&](std::uint32_t value, int nbits) {
    for (int i = nbits - 1; i >= 0; --i) bits.push_back((value >> i) & 1u);
  };
  for (unsigned char c : text) put(c, 8);
  put(crc32(text), 32);
  return bits;
}

// Convolutional encoding of `bits` followed by the 6 zero tail bits; 2 (n + 6) coded bits.
inline std::vector<unsigned char> conv_encode(const std::vector<unsigned char>& bits)
{
  std::vector<unsigned char> coded;
  coded.reserve(2 * (bits.size() + conv_memory));
  unsigned state = 0;
  auto step = [&](unsigned u) {
    unsigned c0, c1;
    conv_outputs(state, u, c0, c1);
    coded.push_back(static_cast<unsigned char>(c0));
    coded.push_back(static_cast<unsigned char>(c1));
    state = ((u << conv_memory) | state) >> 1;
  };
  for (unsigned char b : bits) step(b);
  for (int i = 0; i < conv_memory; ++i) step(0);
  return coded;
}

// Soft-decision Viterbi decoding of a zero-terminated block. `soft` holds the combined soft
// value of each coded bit (positive: a one); a branch scores the correlation of its outputs
// (+1 for a one, -1 for a zero) with them, so an erased bit (0) favours no branch. Returns
// the `info_bits` decoded information bits (the tail excluded).
inline std::vector<unsigned char> viterbi_decode(const std::vector<double>& soft,
                                                 std::size_t info_bits)
{
  const std::size_t steps = info_bits + conv_memory;
  CGAL_assertion(soft.size() == 2 * steps);
  constexpr double impossible = -std::numeric_limits<double>::infinity();

  // The branches into state `ns` come from (ns & 31) << 1 | x for x in {0, 1}, with input
  // bit ns >> 5; their output bits are tabulated once.
  unsigned out[conv_states][2][2];
  for (unsigned ns = 0; ns < conv_states; ++ns)
    for (unsigned x = 0; x < 2; ++x)
      conv_outputs(((ns & 31u) << 1) | x, ns >> 5, out[ns][x][0], out[ns][x][1]);

  std::vector<double> metric(conv_states, impossible), next_metric(conv_states);
  metric[0] = 0.;
  // decisions[t] bit ns: which predecessor (x) survived into state ns at step t.
  std::vector<std::uint64_t> decisions(steps, 0);
  for (std::size_t t = 0; t < steps; ++t) {
    const double a0 = soft[2 * t], a1 = soft[2 * t + 1];
    const bool tail = t >= info_bits; // only zeros enter during the tail
    for (unsigned ns = 0; ns < conv_states; ++ns) {
      if (tail && (ns >> 5)) {
        next_metric[ns] = impossible;
        continue;
      }
      double best = impossible;
      unsigned best_x = 0;
      for (unsigned x = 0; x < 2; ++x) {
        const double m = metric[((ns & 31u) << 1) | x] + (out[ns][x][0] ? a0 : -a0) +
                         (out[ns][x][1] ? a1 : -a1);
        if (m > best) {
          best = m;
          best_x = x;
        }
      }
      next_metric[ns] = best;
      if (best_x) decisions[t] |= std::uint64_t(1) << ns;
    }
    metric.swap(next_metric);
  }

  // Trace back from state 0, where the tail has brought the encoder.
  std::vector<unsigned char> bits(steps);
  unsigned state = 0;
  for (std::size_t t = steps; t-- > 0;) {
    bits[t] = static_cast<unsigned char>(state >> 5);
    const unsigned x = (decisions[t] >> state) & 1u;
    state = ((state & 31u) << 1) | x;
  }
  bits.resize(info_bits);
  return bits;
}

// Where each watermark bit slot is embedded, and the whitening sign of each embedded position.
struct Message_layout {
  std::vector<std::size_t> position; // slot j (coded bit j mod N) goes to position[j]
  std::vector<int> whitening;        // +1 / -1 per embedded position
};

inline Message_layout message_layout(const std::string& key, std::size_t total_bits)
{
  Message_layout layout;
  layout.position.resize(total_bits);
  std::iota(layout.position.begin(), layout.position.end(), std::size_t(0));
  Keyed_generator(key, "interleave").shuffle(layout.position);
  Keyed_generator whiten(key, "whiten");
  layout.whitening.resize(total_bits);
  for (auto& w : layout.whitening) w = whiten.sign();
  return layout;
}

inline void check_message_length(const char* function, std::size_t bytes)
{
  if (bytes == 0)
    throw Message_error(std::string(function) +
                        ": the message is empty; it needs at least one byte");
  if (bytes > max_message_bytes)
    throw Message_error(std::string(function) + ": the message is " + std::to_string(bytes) +
                        " bytes long, but at most " + std::to_string(max_message_bytes) +
                        " bytes can be carried");
}

inline void check_message_fits(const char* function, std::size_t bytes, std::size_t bits)
{
  if (bits < message_coded_bits(bytes))
    throw Message_error(std::string(function) + ": a message of " + std::to_string(bytes) +
                        " bytes needs " + std::to_string(message_coded_bits(bytes)) +
                        " watermark bits, but only " + std::to_string(bits) +
                        " are available (room for " + std::to_string(message_capacity(bits)) +
                        " bytes)");
}

} // namespace internal

/// \ingroup cgal_wm_watermark
/// Encodes `text` into `total_bits` watermark bits (see the file documentation for the layers).
///
/// The bytes of `text` are carried as they are; UTF-8 is expected but not checked, and any
/// byte, zero included, survives the round trip.
///
/// \param text the message; its length L in bytes must be stored alongside the watermark, as
///   `decode_message()` needs it
/// \param key the watermark key; it drives the interleaver and the whitening
/// \param total_bits the number of watermark bits available; the bits beyond
///   `message_coded_bits(L)` hold repeated copies of the coded bits
/// \return `total_bits` values, each +1 or -1, roughly half of each whatever the text
/// \throw Message_error when `text` is empty, longer than `max_message_bytes`, or when
///   `total_bits < message_coded_bits(text.size())`
inline std::vector<int> encode_message(const std::string& text, const std::string& key,
                                       std::size_t total_bits)
{
  internal::check_message_length("cgal_wm::encode_message", text.size());
  internal::check_message_fits("cgal_wm::encode_message", text.size(), total_bits);

  const std::vector<unsigned char> coded = internal::conv_encode(internal::payload_bits(text));
  const internal::Message_layout layout = internal::message_layout(key, total_bits);
  std::vector<int> embedded(total_bits);
  for (std::size_t j = 0; j < total_bits; ++j) {
    const std::size_t p = layout.position[j];
    embedded[p] = (coded[j % coded.size()] ? 1 : -1) * layout.whitening[p];
  }
  return embedded;
}

/// \ingroup cgal_wm_watermark
/// Decodes a message of `message_bytes` bytes from the soft values of the watermark bits.
///
/// The soft values of all copies of a coded bit are un-whitened and added, then the whole block
/// is decoded by a soft-decision Viterbi search; the result is valid only if its CRC-32
/// matches. Nothing is guessed: when the damage is beyond repair, or when the bits do not
/// carry a message under `key` at all, the result is invalid with overwhelming probability
/// (a wrong payload passes the check with probability 2^-32) rather than a garbled text.
///
/// \param soft one value per watermark bit, in the embedded order, as extracted: its sign is
///   the bit, its magnitude the confidence, 0 an erased bit; a non-finite value is treated as
///   erased. `soft.size()` must be the `total_bits` used by `encode_message()`.
/// \param message_bytes the length in bytes of the embedded message
/// \param key the watermark key
/// \return the message, whether it is valid, and how many coded bits had to be corrected
/// \throw Message_error when `message_bytes` is 0 or above `max_message_bytes`, or when
///   `soft.size() < message_coded_bits(message_bytes)`
inline Decoded_message decode_message(const std::vector<double>& soft, std::size_t message_bytes,
                                      const std::string& key)
{
  internal::check_message_length("cgal_wm::decode_message", message_bytes);
  internal::check_message_fits("cgal_wm::decode_message", message_bytes, soft.size());

  const std::size_t total_bits = soft.size();
  const std::size_t info_bits = 8 * message_bytes + 32;
  const std::size_t n = message_coded_bits(message_bytes);
  const internal::Message_layout layout = internal::message_layout(key, total_bits);
  std::vector<double> combined(n, 0.);
  for (std::size_t j = 0; j < total_bits; ++j) {
    const std::size_t p = layout.position[j];
    if (std::isfinite(soft[p])) combined[j % n] += soft[p] * layout.whitening[p];
  }

  Decoded_message result;
  // With every bit erased the trellis has no preference at all; say so instead of letting
  // the tie-breaking pick a path and relying on the CRC to reject it.
  if (std::all_of(combined.begin(), combined.end(), [](double v) { return v == 0.; }))
    return result;

  const std::vector<unsigned char> bits = internal::viterbi_decode(combined, info_bits);
  const std::vector<unsigned char> recoded = internal::conv_encode(bits);
  for (std::size_t i = 0; i < n; ++i)
    if (recoded[i] ? combined[i] < 0. : combined[i] > 0.) ++result.corrected_bits;

  std::string text(message_bytes, '\0');
  for (std::size_t b = 0; b < message_bytes; ++b) {
    unsigned value = 0;
    for (std::size_t i = 0; i < 8; ++i) value = (value << 1) | bits[8 * b + i];
    text[b] = static_cast<char>(value);
  }
  std::uint32_t crc = 0;
  for (std::size_t i = 8 * message_bytes; i < info_bits; ++i) crc = (crc << 1) | bits[i];
  if (crc == internal::crc32(text)) {
    result.valid = true;
    result.text = std::move(text);
  }
  return result;
}

} // namespace cgal_wm

#endif // CGAL_WM_PAYLOAD_H
