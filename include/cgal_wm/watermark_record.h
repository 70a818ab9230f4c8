// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_WATERMARK_RECORD_H
#define CGAL_WM_WATERMARK_RECORD_H

/// \file watermark_record.h
/// The embedding record as a type: everything detection needs, except the key, and the digest
/// that ties it to its original. Reading and writing it are in record.h.

#include <cgal_wm/defaults.h>
#include <cgal_wm/exceptions.h>
#include <cgal_wm/random.h>

#include <CGAL/number_utils.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// A record file is malformed, of an unknown version, or does not belong to the given
/// original mesh.
class Record_error : public Error {
public:
  /// An error with the message `what`.
  explicit Record_error(const std::string& what) : Error(what) {}
};

/// \ingroup cgal_wm_watermark
/// One coarse vertex that carries watermark bits.
struct Marked_vertex {
  /// Index of the vertex in the original mesh (order of `vertices(tm)`).
  std::uint32_t vertex = 0;
  /// Length of its shortest edge on the watermark level (model units); the embedding offset
  /// is proportional to it.
  double min_edge = 0.;
  /// How many bits it carries (3, the last one possibly fewer): x, y, z in that order.
  unsigned bits = 3;
};

/// \ingroup cgal_wm_watermark
/// What an embedding did, as detection needs it. Written with `write_record()`, read with
/// `read_record()`.
struct Watermark_record {
  /// The current version of the format (2: with a MAC; 1 is still read, see
  /// `authenticate_record()`).
  static constexpr int current_version = 2;

  int version = current_version;       ///< the format version the record was read from or written in
  std::size_t vertices = 0;            ///< vertex count of the original
  std::size_t faces = 0;               ///< face count of the original
  std::uint64_t original_digest = 0;   ///< `mesh_digest()` of the original
  double largest_side = 0.;            ///< largest bounding-box side of the original
  double diagonal = 0.;                ///< bounding-box diagonal of the original
  std::size_t pyramid_coarse_vertices = 0; ///< the level the pyramid was built down to
  double min_triangle_angle = defaults::min_triangle_angle; ///< pyramid collapse filter, degrees
  double max_normal_change = defaults::max_normal_change;   ///< pyramid collapse filter, degrees
  std::size_t level = 0;               ///< the watermark level n0 (vertex count)
  bool closed_loop = true;             ///< closed-loop embedding (else the paper's open loop)
  double strength = defaults::strength;  ///< the alpha the offsets were scaled from
  double threshold = defaults::threshold; ///< T, in units of `largest_side`
  std::size_t bits = 0;                ///< watermark bits embedded
  std::size_t requested_bits = 0;      ///< watermark bits asked for
  std::size_t message_bytes = 0;       ///< length of the text payload, 0 for random bits
  std::string message;                 ///< the text payload (the correlation reference), UTF-8
  std::string extractor = "sign";      ///< how detection extracts bits
  double rms = 0.;                     ///< RMS vertex displacement / diagonal (information)
  double max = 0.;                     ///< largest vertex displacement / diagonal (information)
  std::vector<Marked_vertex> marked;   ///< the marked coarse vertices, in bit order
  /// HMAC-SHA-256 of the other fields (64 hex digits), set by `sign_record()`; empty if unsigned
  std::string mac;
};

/// \ingroup cgal_wm_watermark
/// 64-bit FNV-1a digest of a mesh's positions (IEEE-754 bit patterns, little-endian) and face
/// index triples: identifies the original a record was made from, on any platform.
template <typename Point, typename Face>
std::uint64_t mesh_digest(const std::vector<Point>& positions, const std::vector<Face>& faces)
{
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto feed = [&h](std::uint64_t x, int bytes) {
    unsigned char b[8];
    for (int i = 0; i < bytes; ++i) b[i] = static_cast<unsigned char>(x >> (8 * i));
    h = fnv1a64(b, std::size_t(bytes), h);
  };
  for (const auto& p : positions)
    for (int c = 0; c < 3; ++c) {
      const double d = CGAL::to_double(p[c]);
      std::uint64_t bitsv;
      std::memcpy(&bitsv, &d, sizeof bitsv);
      feed(bitsv, 8);
    }
  for (const auto& f : faces)
    for (auto v : f) feed(std::uint64_t(v), 4);
  return h;
}

} // namespace cgal_wm

#endif // CGAL_WM_WATERMARK_RECORD_H
