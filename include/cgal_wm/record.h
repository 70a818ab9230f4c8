// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_RECORD_H
#define CGAL_WM_RECORD_H

/// \file record.h
/// The embedding record: everything detection needs, except the key. It is a small, versioned
/// text file; docs/record-format.md describes every line.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/random.h>

#include <CGAL/number_utils.h>

#include <cstdint>
#include <cstring>
#include <iomanip>
#include <istream>
#include <map>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// A record file is malformed, of an unknown version, or does not belong to the given
/// original mesh.
class Record_error : public Error {
public:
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
  /// The current version of the format.
  static constexpr int current_version = 1;

  int version = current_version;
  std::size_t vertices = 0;            ///< vertex count of the original
  std::size_t faces = 0;               ///< face count of the original
  std::uint64_t original_digest = 0;   ///< `mesh_digest()` of the original
  double largest_side = 0.;            ///< largest bounding-box side of the original
  double diagonal = 0.;                ///< bounding-box diagonal of the original
  std::size_t pyramid_coarse_vertices = 0; ///< the level the pyramid was built down to
  double min_triangle_angle = 10.;     ///< pyramid collapse filter, degrees
  double max_normal_change = 60.;      ///< pyramid collapse filter, degrees
  std::size_t level = 0;               ///< the watermark level n0 (vertex count)
  bool closed_loop = true;             ///< closed-loop embedding (else the paper's open loop)
  double strength = 0.08;              ///< the alpha the offsets were scaled from
  double threshold = 0.03;             ///< T, in units of `largest_side`
  std::size_t bits = 0;                ///< watermark bits embedded
  std::size_t requested_bits = 0;      ///< watermark bits asked for
  std::size_t message_bytes = 0;       ///< length of the text payload, 0 for random bits
  std::string message;                 ///< the text payload (the correlation reference), UTF-8
  std::string extractor = "sign";      ///< how detection extracts bits
  double rms = 0.;                     ///< RMS vertex displacement / diagonal (information)
  double max = 0.;                     ///< largest vertex displacement / diagonal (information)
  std::vector<Marked_vertex> marked;   ///< the marked coarse vertices, in bit order
};

/// \ingroup cgal_wm_watermark
/// 64-bit FNV-1a digest of a mesh's positions (IEEE-754 bit patterns, little-endian) and face
/// index triples: identifies the original a record was made from, on any platform.
template <typename Point, typename Face>
std::uint64_t mesh_digest(const std::vector<Point>& positions, const std::vector<Face>& faces)
{
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto feed = [&h](std::uint64_t x, int bytes) {
    for (int i = 0; i < bytes; ++i) {
      h ^= (x >> (8 * i)) & 0xffu;
      h *= 0x100000001b3ULL;
    }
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

namespace internal {

inline std::string to_hex(const std::string& bytes)
{
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : bytes) {
    out += digits[c >> 4];
    out += digits[c & 15];
  }
  return out;
}

inline std::string from_hex(const std::string& hex)
{
  auto val = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  if (hex.size() % 2) throw Record_error("cgal_wm: watermark record: malformed message_hex");
  std::string out;
  for (std::size_t i = 0; i < hex.size(); i += 2) {
    const int a = val(hex[i]), b = val(hex[i + 1]);
    if (a < 0 || b < 0) throw Record_error("cgal_wm: watermark record: malformed message_hex");
    out += char((a << 4) | b);
  }
  return out;
}

} // namespace internal

/// \ingroup cgal_wm_watermark
/// Writes `r` in the text format of docs/record-format.md (doubles with 17 significant digits).
inline void write_record(std::ostream& os, const Watermark_record& r)
{
  os << "cgal_wm-record " << r.version << "\n" << std::setprecision(17);
  os << "vertices " << r.vertices << "\n"
     << "faces " << r.faces << "\n"
     << "original_digest " << std::hex << std::setw(16) << std::setfill('0') << r.original_digest << std::dec
     << std::setfill(' ') << "\n"
     << "largest_side " << r.largest_side << "\n"
     << "diagonal " << r.diagonal << "\n"
     << "pyramid_coarse_vertices " << r.pyramid_coarse_vertices << "\n"
     << "min_triangle_angle " << r.min_triangle_angle << "\n"
     << "max_normal_change " << r.max_normal_change << "\n"
     << "level " << r.level << "\n"
     << "loop " << (r.closed_loop ? "closed" : "open") << "\n"
     << "strength " << r.strength << "\n"
     << "threshold " << r.threshold << "\n"
     << "bits " << r.bits << "\n"
     << "requested_bits " << r.requested_bits << "\n"
     << "message_bytes " << r.message_bytes << "\n"
     << "message_hex " << (r.message.empty() ? std::string("-") : internal::to_hex(r.message)) << "\n"
     << "extractor " << r.extractor << "\n"
     << "rms " << r.rms << "\n"
     << "max " << r.max << "\n"
     << "marked " << r.marked.size() << "\n";
  for (const auto& m : r.marked) os << "v " << m.vertex << " " << m.min_edge << " " << m.bits << "\n";
  os << "end\n";
}

/// \ingroup cgal_wm_watermark
/// Reads a record written by `write_record()`.
/// \throws Record_error naming the line for anything malformed or an unsupported version.
inline Watermark_record read_record(std::istream& is)
{
  Watermark_record r;
  std::string line;
  std::size_t lineno = 0;
  auto fail = [&](const std::string& why) -> Record_error {
    return Record_error("cgal_wm: watermark record, line " + std::to_string(lineno) + ": " + why);
  };
  if (!std::getline(is, line)) throw Record_error("cgal_wm: the watermark record is empty");
  ++lineno;
  {
    std::istringstream ls(line);
    std::string magic;
    int version = 0;
    if (!(ls >> magic >> version) || magic != "cgal_wm-record") throw fail("not a cgal_wm watermark record");
    if (version != Watermark_record::current_version)
      throw fail("record version " + std::to_string(version) + " is not supported (this library reads version " +
                 std::to_string(Watermark_record::current_version) + ")");
    r.version = version;
  }
  std::map<std::string, std::string> kv;
  std::size_t marked_count = 0;
  bool have_marked = false, ended = false;
  while (std::getline(is, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "end") {
      ended = true;
      break;
    }
    if (key == "v") {
      Marked_vertex m;
      if (!(ls >> m.vertex >> m.min_edge >> m.bits) || m.bits < 1 || m.bits > 3 || !(m.min_edge > 0.))
        throw fail("malformed marked vertex line");
      r.marked.push_back(m);
      continue;
    }
    std::string value;
    if (!(ls >> value)) throw fail("missing value for '" + key + "'");
    if (key == "marked") {
      have_marked = true;
      marked_count = std::stoul(value);
      continue;
    }
    kv[key] = value;
  }
  if (!ended) throw Record_error("cgal_wm: watermark record is truncated (no 'end' line)");
  auto need = [&](const char* k) -> const std::string& {
    const auto it = kv.find(k);
    if (it == kv.end()) throw Record_error(std::string("cgal_wm: watermark record lacks the field '") + k + "'");
    return it->second;
  };
  try {
    r.vertices = std::stoul(need("vertices"));
    r.faces = std::stoul(need("faces"));
    r.original_digest = std::stoull(need("original_digest"), nullptr, 16);
    r.largest_side = std::stod(need("largest_side"));
    r.diagonal = std::stod(need("diagonal"));
    r.pyramid_coarse_vertices = std::stoul(need("pyramid_coarse_vertices"));
    r.min_triangle_angle = std::stod(need("min_triangle_angle"));
    r.max_normal_change = std::stod(need("max_normal_change"));
    r.level = std::stoul(need("level"));
    const std::string& loop = need("loop");
    if (loop != "closed" && loop != "open") throw Record_error("cgal_wm: watermark record: loop must be open or closed");
    r.closed_loop = loop == "closed";
    r.strength = std::stod(need("strength"));
    r.threshold = std::stod(need("threshold"));
    r.bits = std::stoul(need("bits"));
    r.requested_bits = std::stoul(need("requested_bits"));
    r.message_bytes = std::stoul(need("message_bytes"));
    const std::string& hex = need("message_hex");
    if (hex != "-") r.message = internal::from_hex(hex);
    if (r.message.size() != r.message_bytes) throw Record_error("cgal_wm: watermark record: message length mismatch");
    r.extractor = need("extractor");
    r.rms = std::stod(need("rms"));
    r.max = std::stod(need("max"));
  } catch (const std::logic_error&) {
    throw Record_error("cgal_wm: watermark record has a field that is not a number");
  }
  if (!have_marked || marked_count != r.marked.size())
    throw Record_error("cgal_wm: watermark record: the marked vertex list does not match its count");
  std::size_t total = 0;
  for (const auto& m : r.marked) {
    if (m.vertex >= r.vertices) throw Record_error("cgal_wm: watermark record names a vertex beyond the mesh");
    total += m.bits;
  }
  if (total != r.bits) throw Record_error("cgal_wm: watermark record: marked vertices carry a different bit count");
  if (r.extractor != "sign" && r.extractor != "differential") throw Record_error("cgal_wm: watermark record: unknown extractor '" + r.extractor + "'");
  if (r.level < r.pyramid_coarse_vertices || r.level >= r.vertices)
    throw Record_error("cgal_wm: watermark record: inconsistent levels");
  return r;
}

} // namespace cgal_wm

#endif // CGAL_WM_RECORD_H
