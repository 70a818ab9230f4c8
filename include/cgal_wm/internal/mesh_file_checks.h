// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_MESH_FILE_CHECKS_H
#define CGAL_WM_INTERNAL_MESH_FILE_CHECKS_H

// Checks made before, and while, a mesh file is read by CGAL's readers (CGAL 5.5). Those readers
// trust the sizes a file announces: they allocate what an OFF or PLY header claims, size an OFF
// face from the count at the start of its line and a PLY list from its count before reading a
// single entry, and loop over every announced element. A few bytes can therefore ask for
// terabytes, or for a loop of 2^64 empty steps. Every such size is bounded here by what the file
// can hold:
//  - the element counts of an OFF header (parsed by CGAL's own File_header_OFF, so that the
//    counts are the ones the reader will use) and of a PLY header: at least 3 bytes a vertex,
//    4 a face and 1 an item of any other PLY element;
//  - PLY lists whose count is a 32-bit integer (8- and 16-bit counts cannot ask for more than
//    65535 entries): the body is walked as CGAL's reader will read it and each count is compared
//    with the bytes left (2 an entry in ASCII, the entry's size in binary);
//  - OFF faces: the soup is read into Bounded_polygon, whose resize() refuses a face of more
//    entries than the file has bytes;
//  - GOCAD (.ts) vertex numbers, which CGAL's reader offsets in int arithmetic.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/file_io.h>
#include <cgal_wm/internal/parse_number.h>

#include <CGAL/IO/OFF/File_header_OFF.h>

#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <sstream>
#include <string>
#include <vector>

namespace cgal_wm {
namespace internal {

// Thrown by Bounded_polygon::resize(); read_triangle_mesh() turns it into an Invalid_mesh_error
// naming the file.
struct Oversized_face {
  std::size_t size;
};

// A polygon of a soup being read. CGAL's OFF reader resizes a face to the count it has just
// read, before it reads (or fails to read) any index; this resize() refuses a count above
// `limit()`, set per thread by Polygon_size_limit for the duration of one read.
class Bounded_polygon : public std::vector<std::size_t> {
public:
  static std::size_t& limit()
  {
    static thread_local std::size_t value = SIZE_MAX;
    return value;
  }
  // The only resize(): hides std::vector's two so that CGAL's member detector picks this one.
  void resize(std::size_t n)
  {
    if (n > limit()) throw Oversized_face{n};
    std::vector<std::size_t>::resize(n);
  }
};

// Sets Bounded_polygon::limit() for its lifetime (and restores the previous value).
class Polygon_size_limit {
public:
  explicit Polygon_size_limit(std::size_t n) : old_(Bounded_polygon::limit()) { Bounded_polygon::limit() = n; }
  ~Polygon_size_limit() { Bounded_polygon::limit() = old_; }
  Polygon_size_limit(const Polygon_size_limit&) = delete;
  Polygon_size_limit& operator=(const Polygon_size_limit&) = delete;

private:
  std::size_t old_;
};

// One property of a PLY element as CGAL's reader sees it: `bytes` is the size of a scalar or of
// a list entry, `count_bytes` the size of a list's count (0 for a scalar). A property of a type
// CGAL does not know is not read by CGAL at all, and is not recorded here.
struct Ply_property {
  std::size_t bytes = 0;
  std::size_t count_bytes = 0;
  bool count_signed = false;
};

struct Ply_element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Ply_property> properties;
};

// The size in bytes of a PLY scalar type as CGAL 5.5 names them, 0 for a type it does not read.
inline std::size_t ply_type_bytes(const std::string& t, bool* is_signed = nullptr)
{
  struct Type {
    const char* a;
    const char* b;
    std::size_t bytes;
    bool is_signed;
  };
  static const Type types[] = {{"char", "int8", 1, true},     {"uchar", "uint8", 1, false},
                               {"short", "int16", 2, true},   {"ushort", "uint16", 2, false},
                               {"int", "int32", 4, true},     {"uint", "uint32", 4, false},
                               {"float", "float32", 4, true}, {"double", "float64", 8, true}};
  for (const auto& type : types)
    if (t == type.a || t == type.b) {
      if (is_signed) *is_signed = type.is_signed;
      return type.bytes;
    }
  return 0;
}

// Reads an unsigned or two's-complement integer of `bytes` bytes; false at the end of the file.
inline bool read_binary_integer(std::istream& in, std::size_t bytes, bool is_signed, bool big_endian,
                                long long& out)
{
  unsigned char b[8];
  if (!in.read(reinterpret_cast<char*>(b), std::streamsize(bytes))) return false;
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < bytes; ++i) v |= std::uint64_t(b[big_endian ? bytes - 1 - i : i]) << (8 * i);
  if (is_signed && bytes < 8 && (v >> (8 * bytes - 1)) != 0) v |= ~std::uint64_t(0) << (8 * bytes);
  out = static_cast<long long>(v);
  return true;
}

// Walks the body of a PLY file the way CGAL's reader reads it and throws Invalid_mesh_error at
// the first list whose count is negative or larger than the rest of the file can hold. Stops
// silently where the file ends or stops making sense: CGAL's reader then fails on its own.
inline void check_ply_lists(const std::string& path, std::istream& in, std::uint64_t size, bool ascii,
                            bool big_endian, const std::vector<Ply_element>& elements)
{
  const auto refuse = [&](long long n) {
    throw Invalid_mesh_error("cgal_wm: '" + path + "' has a PLY list of " + std::to_string(n) +
                             " entries, more than its " + std::to_string(size) + " bytes can hold");
  };
  std::string token;
  for (const auto& e : elements) {
    bool fixed = true;
    std::uint64_t record = 0;
    for (const auto& p : e.properties) fixed = fixed && p.count_bytes == 0, record += p.bytes;
    if (!ascii && fixed) { // scalars only: skip the element in one step
      in.seekg(std::streamoff(e.count * record), std::ios::cur);
      if (!in) return;
      continue;
    }
    for (std::uint64_t i = 0; i < e.count; ++i)
      for (const auto& p : e.properties) {
        if (ascii) {
          if (!(in >> token)) return;
          if (p.count_bytes == 0) continue;
          errno = 0;
          char* end = nullptr;
          const long long n = std::strtoll(token.c_str(), &end, 10);
          if (end == token.c_str()) return; // not a number: CGAL's reader fails here too
          const std::uint64_t left = size - std::min<std::uint64_t>(size, std::uint64_t(in.tellg()));
          if (n < 0 || errno == ERANGE || std::uint64_t(n) > left / 2 + 1) refuse(n);
          for (long long j = 0; j < n; ++j)
            if (!(in >> token)) return;
        } else if (p.count_bytes == 0) {
          if (!in.seekg(std::streamoff(p.bytes), std::ios::cur)) return;
        } else {
          long long n = 0;
          if (!read_binary_integer(in, p.count_bytes, p.count_signed, big_endian, n)) return;
          const std::uint64_t left = size - std::min<std::uint64_t>(size, std::uint64_t(in.tellg()));
          if (n < 0 || std::uint64_t(n) > left / p.bytes) refuse(n);
          if (!in.seekg(std::streamoff(std::uint64_t(n) * p.bytes), std::ios::cur)) return;
        }
      }
  }
}

// CGAL's GOCAD reader shifts every index by the first vertex's number in int arithmetic (some
// files count from 0, others from 1): a number near the int range overflows there. No valid
// file numbers its vertices beyond 2^30, so larger magnitudes are refused first.
inline void check_gocad_indices(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::string line, keyword;
  constexpr long long bound = 1LL << 30;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    const bool vertex = line.find("VRTX") != std::string::npos, triangle = !line.empty() && line[0] == 'T';
    if (!vertex && !triangle) continue;
    std::istringstream ls(line);
    ls >> keyword;
    if (triangle && !vertex && keyword != "TRGL") continue;
    for (int k = 0; k < (vertex ? 1 : 3); ++k) {
      long long i = 0;
      if (!(ls >> i)) break;
      if (i <= -bound || i >= bound)
        throw Invalid_mesh_error("cgal_wm: '" + path + "' line " + std::to_string(n) + " has the index " +
                                 std::to_string(i) + ", beyond 2^30");
    }
  }
}

// The numbers of vertices and faces an OFF or PLY header announces (0, 0 when there is no such
// header or it cannot be parsed; CGAL's reader then refuses the file). Throws Invalid_mesh_error
// for what CGAL's readers would mishandle: a SKEL file, a PLY property before any element, a PLY
// vertex coordinate that is neither float nor double, a PLY element of more items than the file
// has bytes, and (through check_ply_lists) an oversized PLY list.
inline void header_counts(const std::string& path, const std::string& ext, std::uint64_t size, std::uint64_t& nv,
                          std::uint64_t& nf)
{
  nv = nf = 0;
  std::ifstream in(path, std::ios::binary);
  if (ext == ".off") {
    CGAL::File_header_OFF header(false);
    in >> header;
    if (!in) return;
    if (header.skel()) throw Invalid_mesh_error("cgal_wm: '" + path + "' is a SKEL file (polylines), not a surface mesh");
    nv = header.size_of_vertices();
    nf = header.size_of_facets();
    return;
  }
  if (ext == ".ts") return check_gocad_indices(path);
  if (ext != ".ply") return;
  std::string line;
  std::vector<Ply_element> elements;
  bool ascii = true, big_endian = false, wide_counts = false, ended = false;
  for (int i = 0; i < 100000 && std::getline(in, line); ++i) {
    std::istringstream ls(line);
    std::string kw;
    ls >> kw;
    if (kw == "end_header") {
      ended = true;
      break;
    }
    if (kw == "format") {
      std::string format;
      ls >> format;
      ascii = format == "ascii";
      big_endian = format == "binary_big_endian";
    } else if (kw == "element") {
      std::string name, count;
      ls >> name >> count;
      Ply_element e;
      e.name = name;
      // CGAL reads the count as std::size_t: "-1" would become 2^64 - 1
      if (!parse_unsigned(count, e.count)) e.count = UINT64_MAX;
      if (e.count > size)
        throw Invalid_mesh_error("cgal_wm: '" + path + "' announces " + count + " items of PLY element '" + name +
                                 "', more than its " + std::to_string(size) + " bytes can hold");
      if (name == "vertex") nv = e.count;
      if (name == "face") nf = e.count;
      elements.push_back(e);
    } else if (kw == "property") {
      // CGAL's PLY reader appends a property to the last element without checking there is one
      if (elements.empty()) throw Invalid_mesh_error("cgal_wm: '" + path + "' has a PLY property before any element");
      std::string type, name;
      ls >> type >> name;
      Ply_property p;
      if (type == "list") {
        std::string entry;
        ls >> entry;
        p.count_bytes = ply_type_bytes(name, &p.count_signed);
        p.bytes = ply_type_bytes(entry);
        // CGAL knows integer counts only
        if (name == "float" || name == "float32" || name == "double" || name == "float64") p.count_bytes = 0;
        if (p.count_bytes != 0 && p.bytes != 0) elements.back().properties.push_back(p);
        wide_counts = wide_counts || p.count_bytes == 4;
      } else {
        // ... and reads a vertex coordinate of another type than float or double through a null
        // pointer (found by fuzz_mesh)
        if (elements.back().name == "vertex" && (name == "x" || name == "y" || name == "z") && type != "float" &&
            type != "float32" && type != "double" && type != "float64")
          throw Invalid_mesh_error("cgal_wm: '" + path + "' has a PLY vertex coordinate '" + name + "' of type " +
                                   type + " (only float and double are read)");
        p.bytes = ply_type_bytes(type);
        if (p.bytes != 0) elements.back().properties.push_back(p);
      }
    }
  }
  if (ended && wide_counts) check_ply_lists(path, in, size, ascii, big_endian, elements);
}

// Throws Io_error unless `path` is a readable regular file.
inline void check_readable_file(const std::string& path)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (!fs::exists(st)) throw Io_error("cgal_wm: cannot read '" + path + "': no such file");
  if (fs::is_directory(st)) throw Io_error("cgal_wm: cannot read '" + path + "': it is a directory");
  if (!fs::is_regular_file(st)) throw Io_error("cgal_wm: cannot read '" + path + "': not a regular file");
  if (!std::ifstream(path, std::ios::binary))
    throw Io_error("cgal_wm: cannot read '" + path + "': " + errno_text(errno));
}

// Throws Io_error unless `path` is a readable regular file with a mesh extension, and
// Invalid_mesh_error if its header announces more than the file can hold (see header_counts;
// at least 3 bytes a vertex and 4 a face, the smallest binary encodings) or more than 2^32-2
// vertices or faces.
inline void check_readable_mesh_file(const std::string& path)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  check_readable_file(path);
  const std::string ext = file_extension(path);
  if (!is_mesh_extension(ext))
    throw Io_error("cgal_wm: cannot read '" + path + "': unknown extension (" + mesh_extension_hint + ")");
  const std::uint64_t size = fs::file_size(path, ec);
  if (ec) throw Io_error("cgal_wm: cannot read '" + path + "': " + ec.message());
  std::uint64_t nv = 0, nf = 0;
  header_counts(path, ext, size, nv, nf);
  if (nv > UINT32_MAX - 2 || nf > UINT32_MAX - 2 || 3 * nv + 4 * nf > size)
    throw Invalid_mesh_error("cgal_wm: '" + path + "' announces " + std::to_string(nv) + " vertices and " +
                             std::to_string(nf) + " faces, more than its " + std::to_string(size) +
                             " bytes can hold");
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_MESH_FILE_CHECKS_H
