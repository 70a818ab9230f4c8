// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_RECORD_TEXT_H
#define CGAL_WM_INTERNAL_RECORD_TEXT_H

// The text form of a Watermark_record (docs/record-format.md): the body the MAC covers, and
// the line reader and field checks behind read_record().

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/parse_number.h>
#include <cgal_wm/internal/sha256.h>
#include <cgal_wm/watermark_record.h>

#include <algorithm>
#include <cstdint>
#include <iomanip>
#include <istream>
#include <iterator>
#include <locale>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace cgal_wm {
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

// Every line of the record before `mac` and `end`: the text the MAC is computed over. Doubles
// carry 17 significant digits, so a record read back serialises to the same text.
inline std::string record_body(const Watermark_record& r)
{
  std::ostringstream os;
  os.imbue(std::locale::classic());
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
  return os.str();
}

// The record's fields once the `key value` lines are collected; throws Record_error naming
// the first field that is missing, malformed or out of range.
class Record_fields {
public:
  explicit Record_fields(const std::map<std::string, std::string>& kv) : kv_(kv) {}

  bool has(const char* k) const { return kv_.count(k) > 0; }
  const std::string& text(const char* k) const
  {
    const auto it = kv_.find(k);
    if (it == kv_.end()) throw Record_error(std::string("cgal_wm: watermark record lacks the field '") + k + "'");
    return it->second;
  }
  std::size_t count(const char* k, std::uint64_t max = UINT32_MAX) const
  {
    std::uint64_t v = 0;
    if (!parse_unsigned(text(k), v, max)) throw bad(k, "a whole number");
    return static_cast<std::size_t>(v);
  }
  double real(const char* k, double lo, double hi) const
  {
    double v = 0.;
    if (!parse_real(text(k), v) || v < lo || v > hi) throw bad(k, "a finite number in range");
    return v;
  }
  std::uint64_t hex64(const char* k) const
  {
    std::uint64_t v = 0;
    if (text(k).size() != 16 || !parse_unsigned(text(k), v, UINT64_MAX, 16)) throw bad(k, "16 hex digits");
    return v;
  }

private:
  static Record_error bad(const char* k, const char* what)
  {
    return Record_error(std::string("cgal_wm: watermark record: the field '") + k + "' must be " + what);
  }
  const std::map<std::string, std::string>& kv_;
};

inline void read_record_fields(const Record_fields& f, Watermark_record& r)
{
  r.vertices = f.count("vertices");
  r.faces = f.count("faces");
  r.original_digest = f.hex64("original_digest");
  r.largest_side = f.real("largest_side", 1e-300, 1e300);
  r.diagonal = f.real("diagonal", 1e-300, 1e300);
  r.pyramid_coarse_vertices = f.count("pyramid_coarse_vertices");
  r.min_triangle_angle = f.real("min_triangle_angle", 0., 60.);
  r.max_normal_change = f.real("max_normal_change", 0., 180.);
  r.level = f.count("level");
  const std::string& loop = f.text("loop");
  if (loop != "closed" && loop != "open") throw Record_error("cgal_wm: watermark record: loop must be open or closed");
  r.closed_loop = loop == "closed";
  r.strength = f.real("strength", 1e-300, 1e300);
  r.threshold = f.real("threshold", 0., 1.);
  r.bits = f.count("bits");
  r.requested_bits = f.count("requested_bits");
  r.message_bytes = f.count("message_bytes", 255);
  const std::string& hex = f.text("message_hex");
  if (hex != "-") r.message = from_hex(hex);
  if (r.message.size() != r.message_bytes) throw Record_error("cgal_wm: watermark record: message length mismatch");
  r.extractor = f.text("extractor");
  r.rms = f.real("rms", 0., 1e300);
  r.max = f.real("max", 0., 1e300);
  if (f.has("mac")) {
    r.mac = f.text("mac");
    if (r.mac.size() != 64 || r.mac.find_first_not_of("0123456789abcdef") != std::string::npos)
      throw Record_error("cgal_wm: watermark record: the field 'mac' must be 64 lower-case hex digits");
  }
}

// Reads one `v i lm c` line; false if malformed.
inline bool read_marked_vertex(std::istringstream& ls, Marked_vertex& m)
{
  std::string i, lm, c, extra;
  std::uint64_t vi = 0, ci = 0;
  if (!(ls >> i >> lm >> c) || (ls >> extra)) return false;
  return parse_unsigned(i, vi, UINT32_MAX - 1) && parse_real(lm, m.min_edge) && m.min_edge > 0. &&
         parse_unsigned(c, ci, 3) && ci >= 1 && (m.vertex = std::uint32_t(vi), m.bits = unsigned(ci), true);
}

// Lines the reader skips: empty or white space only, or starting with '#'.
inline bool is_blank_or_comment(const std::string& line)
{
  const auto p = line.find_first_not_of(" \t\r");
  return p == std::string::npos || line[0] == '#';
}

// Collects the lines after the format line into `kv` and `r.marked`, up to `end`.
inline void read_record_lines(std::istream& is, std::size_t& lineno, Watermark_record& r,
                              std::map<std::string, std::string>& kv)
{
  auto fail = [&](const std::string& why) {
    return Record_error("cgal_wm: watermark record, line " + std::to_string(lineno) + ": " + why);
  };
  static const char* const known[] = {"vertices", "faces", "original_digest", "largest_side", "diagonal",
                                      "pyramid_coarse_vertices", "min_triangle_angle", "max_normal_change",
                                      "level", "loop", "strength", "threshold", "bits", "requested_bits",
                                      "message_bytes", "message_hex", "extractor", "rms", "max", "marked", "mac"};
  std::string line;
  bool ended = false;
  while (!ended && std::getline(is, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (is_blank_or_comment(line)) continue;
    std::istringstream ls(line);
    std::string key, value, extra;
    ls >> key;
    if (key == "end") {
      ended = true;
    } else if (key == "v") {
      Marked_vertex m;
      if (!kv.count("marked") || kv.count("mac") || !read_marked_vertex(ls, m)) throw fail("malformed marked vertex line");
      r.marked.push_back(m);
    } else {
      if (!(ls >> value)) throw fail("missing value for '" + key + "'");
      if (ls >> extra) throw fail("junk after the value of '" + key + "'");
      if (std::find(std::begin(known), std::end(known), key) == std::end(known)) throw fail("unknown field '" + key + "'");
      if (!kv.emplace(key, value).second) throw fail("the field '" + key + "' appears twice");
    }
  }
  if (!ended) throw Record_error("cgal_wm: watermark record is truncated (no 'end' line)");
  while (std::getline(is, line)) {
    ++lineno;
    if (!is_blank_or_comment(line)) throw fail("text after 'end'");
  }
}

// Consistency of the fields with each other.
inline void check_record(const Record_fields& f, const Watermark_record& r)
{
  if (f.count("marked") != r.marked.size())
    throw Record_error("cgal_wm: watermark record: the marked vertex list does not match its count");
  std::size_t total = 0;
  for (const auto& m : r.marked) {
    if (m.vertex >= r.vertices) throw Record_error("cgal_wm: watermark record names a vertex beyond the mesh");
    total += m.bits;
  }
  if (total != r.bits) throw Record_error("cgal_wm: watermark record: marked vertices carry a different bit count");
  if (r.extractor != "sign" && r.extractor != "differential")
    throw Record_error("cgal_wm: watermark record: unknown extractor '" + r.extractor + "'");
  if (r.level < r.pyramid_coarse_vertices || r.level >= r.vertices || r.pyramid_coarse_vertices < 4)
    throw Record_error("cgal_wm: watermark record: inconsistent levels");
}

// The MAC key of an owner's key: HMAC-SHA-256(key, "cgal_wm record MAC"), so that the key that
// drives the watermark is never used directly for another purpose.
inline std::string record_mac_hex(const Watermark_record& r, const std::string& key)
{
  const std::string mac_key = digest_bytes(hmac_sha256(key, "cgal_wm record MAC"));
  return to_hex(digest_bytes(hmac_sha256(mac_key, record_body(r))));
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_RECORD_TEXT_H
