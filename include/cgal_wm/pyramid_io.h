// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_PYRAMID_IO_H
#define CGAL_WM_PYRAMID_IO_H

/// \file pyramid_io.h
/// Saving and loading a `Mesh_pyramid`, so that the build (the costly part of detection for
/// one suspect) is paid once per original rather than once per run.
///
/// The file is binary and versioned: a 16-byte signature, the format version, a byte-order
/// mark, the build settings, every recorded array (the vertices a step names as 32-bit
/// indices, which the reader puts back into the step's table), and a SHA-256 digest of all
/// that precedes it. Reading checks the digest first (a damaged or truncated file is
/// refused), then every index and range of the arrays (a file that passes is safe to use: no
/// operation of the pyramid reads out of bounds), and recomputes what is derived (the removal
/// steps). The digest detects damage, not forgery; a caller that loads a pyramid for an
/// original checks it against that original (the `Watermark_detector` constructor that takes a
/// pyramid does). A pyramid round-trips bit for bit: every position is stored as the double it
/// is, every weight as the float the pyramid holds (format version 2; version 1, with double
/// weights, is refused with a request to rebuild).

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/sha256.h>
#include <cgal_wm/io.h>
#include <cgal_wm/pyramid.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/assertions.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace cgal_wm {
namespace internal {

// The format's signature and version; a reader refuses any other version.
inline constexpr char pyramid_file_signature[] = "cgal_wm pyramid\n"; // 16 bytes without the NUL
inline constexpr std::uint32_t pyramid_file_version = 2;
inline constexpr std::uint32_t pyramid_file_byte_order = 0x01020304u;

// Fixed-width values appended in the machine's byte order (the byte-order mark says which).
class Pyramid_file_writer {
public:
  template <typename T>
  void put(const T& v)
  {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t at = bytes_.size();
    bytes_.resize(at + sizeof(T));
    std::memcpy(&bytes_[at], &v, sizeof(T));
  }
  // A length (as 64 bits) and then the elements, each converted to `Stored`.
  template <typename Stored, typename T>
  void put_array(const std::vector<T>& v)
  {
    put_sequence<Stored>(v.size(), [&](const auto& emit) {
      for (const auto& x : v) emit(x);
    });
  }
  // The vertices of one part of the rows, decoded step by step, as a length and 32-bit values.
  void put_vertices(const Pyramid_rows& r, Pyramid_rows::Part part, std::size_t count)
  {
    put_sequence<std::uint32_t>(count, [&](const auto& emit) { r.for_each_vertex(part, emit); });
  }
  std::string& bytes() { return bytes_; }

private:
  // A length (as 64 bits) and the `count` values that `each(emit)` passes to `emit`, each
  // converted to `Stored`.
  template <typename Stored, typename Each>
  void put_sequence(std::size_t count, const Each& each)
  {
    static_assert(std::is_trivially_copyable_v<Stored>);
    put(std::uint64_t(count));
    std::size_t at = bytes_.size();
    bytes_.resize(at + count * sizeof(Stored));
    each([&](const auto& x) {
      CGAL_assertion(at + sizeof(Stored) <= bytes_.size());
      const Stored y(x);
      std::memcpy(&bytes_[at], &y, sizeof(Stored));
      at += sizeof(Stored);
    });
    CGAL_assertion(at == bytes_.size());
  }

  std::string bytes_;
};

// Reading the same values with every length checked against what is left, so that a length
// read from the file never makes a large allocation the file cannot fill.
class Pyramid_file_reader {
public:
  Pyramid_file_reader(const std::string& bytes, std::size_t begin, std::size_t end, const std::string& name)
      : bytes_(bytes), at_(begin), end_(end), name_(name)
  {
  }
  [[noreturn]] void fail(const std::string& why) const
  {
    throw Io_error("cgal_wm: '" + name_ + "' is not a valid pyramid file: " + why);
  }
  template <typename T>
  T get()
  {
    static_assert(std::is_trivially_copyable_v<T>);
    if (end_ - at_ < sizeof(T)) fail("it ends early");
    T v;
    std::memcpy(&v, &bytes_[at_], sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  template <typename Stored>
  std::vector<Stored> get_array(const char* what)
  {
    const std::uint64_t n = get<std::uint64_t>();
    if (n > (end_ - at_) / sizeof(Stored)) fail(std::string("the array of ") + what + " is longer than the file");
    std::vector<Stored> v(static_cast<std::size_t>(n));
    if (n) std::memcpy(v.data(), &bytes_[at_], std::size_t(n) * sizeof(Stored));
    at_ += std::size_t(n) * sizeof(Stored);
    return v;
  }
  bool at_end() const { return at_ == end_; }

private:
  const std::string& bytes_;
  std::size_t at_, end_;
  const std::string& name_;
};

// Friend of Mesh_pyramid: the (de)serialisation of its members.
template <typename Kernel>
struct Pyramid_file {
  using Pyramid = Mesh_pyramid<Kernel>;

  static std::string write(const Pyramid& p)
  {
    Pyramid_file_writer w;
    w.bytes().append(pyramid_file_signature, 16);
    w.put(pyramid_file_version);
    w.put(pyramid_file_byte_order);
    const Pyramid_settings& st = p.settings_;
    w.put(std::uint64_t(st.coarse_vertices));
    w.put(st.min_triangle_angle);
    w.put(st.max_normal_change);
    w.put(std::uint8_t(st.uniform_weights));
    w.put(std::uint8_t(st.relax_boundary));
    std::vector<double> xyz;
    xyz.reserve(3 * p.original_.size());
    for (const auto& q : p.original_)
      for (int c = 0; c < 3; ++c) xyz.push_back(CGAL::to_double(q[c]));
    w.put_array<double>(xyz);
    w.put_array<std::uint32_t>(flatten(p.fine_faces_));
    w.put_array<std::uint32_t>(flatten(p.coarse_faces_));
    const Pyramid_rows& r = p.rows_;
    std::vector<Index> steps;
    steps.reserve(2 * r.steps.size());
    for (const auto& s : r.steps) {
      steps.push_back(s.removed);
      steps.push_back(s.survivor);
    }
    w.put_array<std::uint32_t>(steps);
    using Part = Pyramid_rows::Part;
    w.put_array<std::uint64_t>(r.step_row_begin);
    w.put_vertices(r, Part::rows, r.number_of_rows());
    w.put_array<std::uint64_t>(r.row_begin);
    w.put_vertices(r, Part::entries, r.number_of_entries());
    w.put_array<float>(r.entry_weight);
    w.put_array<std::uint64_t>(r.frame_begin);
    w.put_vertices(r, Part::frames, r.number_of_frame_vertices());
    const Sha256_digest d = sha256(w.bytes());
    w.bytes().append(reinterpret_cast<const char*>(d.data()), d.size());
    return std::move(w.bytes());
  }

  static Pyramid read(const std::string& bytes, const std::string& name)
  {
    const std::size_t head = 16 + 2 * sizeof(std::uint32_t), tail = 32;
    auto refuse = [&](const std::string& why) -> Io_error {
      return Io_error("cgal_wm: '" + name + "' is not a valid pyramid file: " + why);
    };
    if (bytes.size() < 16 || bytes.compare(0, 16, pyramid_file_signature, 16) != 0)
      throw refuse("it does not start with the pyramid file signature");
    if (bytes.size() < head + tail) throw refuse("it ends early");
    std::uint32_t version, order;
    std::memcpy(&version, &bytes[16], sizeof version);
    std::memcpy(&order, &bytes[20], sizeof order);
    if (order != pyramid_file_byte_order) throw refuse("it was written on a machine of the other byte order");
    if (version != pyramid_file_version)
      throw refuse("it has format version " + std::to_string(version) + ", this library reads version " +
                   std::to_string(pyramid_file_version) + " (rebuild it)");
    const std::size_t body = bytes.size() - tail;
    Sha256 h;
    h.update(reinterpret_cast<const unsigned char*>(bytes.data()), body);
    const Sha256_digest d = h.finish();
    if (std::memcmp(d.data(), &bytes[body], tail) != 0)
      throw refuse("its digest does not match its content (the file is damaged or truncated)");

    Pyramid_file_reader in(bytes, head, body, name);
    Pyramid p;
    Pyramid_settings& st = p.settings_;
    st.coarse_vertices = checked_size(in.get<std::uint64_t>(), in);
    st.min_triangle_angle = in.get<double>();
    st.max_normal_change = in.get<double>();
    const auto uniform = in.get<std::uint8_t>(), relax = in.get<std::uint8_t>();
    if (uniform > 1 || relax > 1) in.fail("a flag of the settings is neither 0 nor 1");
    st.uniform_weights = uniform == 1;
    st.relax_boundary = relax == 1;
    if (!std::isfinite(st.min_triangle_angle) || !std::isfinite(st.max_normal_change))
      in.fail("an angle of the settings is not finite");

    const auto xyz = in.get_array<double>("positions");
    if (xyz.size() % 3 || xyz.empty()) in.fail("the positions are not a non-empty list of triples");
    const std::size_t N = xyz.size() / 3;
    if (N > std::size_t(std::numeric_limits<Index>::max())) in.fail("too many vertices");
    p.original_.reserve(N);
    for (std::size_t i = 0; i < N; ++i) {
      if (!std::isfinite(xyz[3 * i]) || !std::isfinite(xyz[3 * i + 1]) || !std::isfinite(xyz[3 * i + 2]))
        in.fail("vertex " + std::to_string(i) + " has a coordinate that is not finite");
      p.original_.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    }
    p.fine_faces_ = faces(in.get_array<std::uint32_t>("faces"), N, "faces", in);
    p.coarse_faces_ = faces(in.get_array<std::uint32_t>("coarse faces"), N, "coarse faces", in);
    if (p.fine_faces_.empty() || p.coarse_faces_.empty()) in.fail("it has no faces");

    Pyramid_rows& r = p.rows_;
    const auto steps = in.get_array<std::uint32_t>("steps");
    r.step_row_begin = offsets(in.get_array<std::uint64_t>("step rows"), in);
    const auto row_vertex = indices(in.get_array<std::uint32_t>("row vertices"), N, "row vertices", in);
    r.row_begin = offsets(in.get_array<std::uint64_t>("row entries"), in);
    const auto entry_vertex = indices(in.get_array<std::uint32_t>("entry vertices"), N, "entry vertices", in);
    r.entry_weight = in.get_array<float>("weights");
    r.frame_begin = offsets(in.get_array<std::uint64_t>("frame pairs"), in);
    const auto frame_vertex = indices(in.get_array<std::uint32_t>("frame vertices"), N, "frame vertices", in);
    if (!in.at_end()) in.fail("it has bytes after its last array");

    // the collapse sequence: S < N steps, each removing a present vertex into a present one
    if (steps.size() % 2) in.fail("the steps are not pairs");
    const std::size_t S = steps.size() / 2;
    if (S >= N) in.fail("it has as many steps as vertices");
    if (st.coarse_vertices < 1 || st.coarse_vertices > N - S)
      in.fail("the coarse level asked for is not in [1, " + std::to_string(N - S) + "]");
    p.removal_step_.assign(N, Index(S));
    r.steps.reserve(S);
    for (std::size_t s = 0; s < S; ++s) {
      const Index removed = steps[2 * s], survivor = steps[2 * s + 1];
      if (removed >= N || survivor >= N) in.fail("step " + std::to_string(s) + " names a vertex out of range");
      if (removed == survivor || p.removal_step_[removed] != S || p.removal_step_[survivor] != S)
        in.fail("step " + std::to_string(s) + " removes a vertex already removed, or into one");
      p.removal_step_[removed] = Index(s);
      r.steps.push_back({removed, survivor});
    }
    // the faces: the fine ones a mesh the pyramid could have been built from, the coarse ones
    // a manifold on the vertices the steps leave
    for (const auto& f : p.coarse_faces_)
      for (Index v : f)
        if (p.removal_step_[v] != S) in.fail("a coarse face names a vertex the steps remove");
    try {
      check_input_mesh(make_surface_mesh(p.original_, p.fine_faces_));
      (void)make_surface_mesh(p.original_, p.coarse_faces_);
    } catch (const Invalid_mesh_error& e) {
      in.fail(std::string("its faces are not a valid mesh (") + e.what() + ")");
    }

    // step s owns rows [step_row_begin[s], step_row_begin[s + 1]), at least the removed vertex's
    if (r.step_row_begin.size() != S + 1 || r.step_row_begin.back() != row_vertex.size())
      in.fail("the step rows do not cover the rows");
    for (std::size_t s = 0; s < S; ++s) {
      if (r.step_row_begin[s + 1] <= r.step_row_begin[s]) in.fail("step " + std::to_string(s) + " has no rows");
      if (row_vertex[r.step_row_begin[s]] != r.steps[s].removed)
        in.fail("the first row of step " + std::to_string(s) + " is not its removed vertex");
    }
    if (r.row_begin.size() != row_vertex.size() + 1 || r.row_begin.back() != entry_vertex.size())
      in.fail("the row entries do not cover the entries");
    if (r.entry_weight.size() != entry_vertex.size()) in.fail("there are not as many weights as entries");
    for (std::size_t e = 0; e < r.entry_weight.size(); ++e)
      if (!std::isfinite(r.entry_weight[e])) in.fail("weight " + std::to_string(e) + " is not finite");
    if (r.frame_begin.size() != S + 1 || r.frame_begin.back() != frame_vertex.size())
      in.fail("the frame pairs do not cover the frame vertices");
    for (std::size_t s = 0; s < S; ++s)
      if ((r.frame_begin[s + 1] - r.frame_begin[s]) % 2)
        in.fail("the frame of step " + std::to_string(s) + " is not pairs");
    r.set_vertices(row_vertex, entry_vertex, frame_vertex, N);
    return p;
  }

private:
  static std::size_t checked_size(std::uint64_t v, const Pyramid_file_reader& in)
  {
    if (v > std::uint64_t(std::numeric_limits<std::size_t>::max())) in.fail("a count does not fit in memory");
    return static_cast<std::size_t>(v);
  }
  static std::vector<Index> flatten(const std::vector<Face_indices>& fs)
  {
    std::vector<Index> out;
    out.reserve(3 * fs.size());
    for (const auto& f : fs) out.insert(out.end(), f.begin(), f.end());
    return out;
  }
  static std::vector<Index> indices(std::vector<std::uint32_t> v, std::size_t N, const char* what,
                                    const Pyramid_file_reader& in)
  {
    for (auto i : v)
      if (i >= N) in.fail(std::string("one of the ") + what + " is out of range");
    return v;
  }
  static std::vector<Face_indices> faces(const std::vector<std::uint32_t>& v, std::size_t N, const char* what,
                                         const Pyramid_file_reader& in)
  {
    if (v.size() % 3) in.fail(std::string("the ") + what + " are not triples");
    indices(v, N, what, in);
    std::vector<Face_indices> out(v.size() / 3);
    for (std::size_t f = 0; f < out.size(); ++f) {
      out[f] = {{v[3 * f], v[3 * f + 1], v[3 * f + 2]}};
      if (out[f][0] == out[f][1] || out[f][1] == out[f][2] || out[f][2] == out[f][0])
        in.fail(std::string("one of the ") + what + " repeats a vertex");
    }
    return out;
  }
  // A list of offsets that starts at 0, never decreases and fits the pyramid's offsets.
  static std::vector<Pyramid_rows::Offset> offsets(const std::vector<std::uint64_t>& v, const Pyramid_file_reader& in)
  {
    if (v.empty() || v.front() != 0) in.fail("a list of offsets does not start at 0");
    std::vector<Pyramid_rows::Offset> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i && v[i] < v[i - 1]) in.fail("a list of offsets decreases");
      if (v[i] > std::numeric_limits<Pyramid_rows::Offset>::max()) in.fail("an offset is larger than a pyramid holds");
      out[i] = Pyramid_rows::Offset(v[i]);
    }
    return out;
  }
};

} // namespace internal

/// \ingroup cgal_wm_io
/// Writes `pyramid` to `os` in the pyramid file format (see pyramid_io.h).
/// \throws Io_error if the stream fails.
template <typename Kernel>
void write_pyramid(std::ostream& os, const Mesh_pyramid<Kernel>& pyramid)
{
  const std::string bytes = internal::Pyramid_file<Kernel>::write(pyramid);
  os.write(bytes.data(), std::streamsize(bytes.size()));
  if (!os) throw Io_error("cgal_wm: cannot write the pyramid");
}

/// \ingroup cgal_wm_io
/// Reads a pyramid written by `write_pyramid()` from `is` (to its end). `name` names the
/// source in error messages.
/// \throws Io_error if the content is not a complete pyramid file of this version and byte
///   order, its digest does not match, or an array is inconsistent.
template <typename Kernel = CGAL::Exact_predicates_inexact_constructions_kernel>
Mesh_pyramid<Kernel> read_pyramid(std::istream& is, const std::string& name = "the stream")
{
  std::string bytes;
  const auto start = is.tellg();
  if (start != std::streampos(-1) && is.seekg(0, std::ios::end)) { // a seekable stream: one read
    const auto end = is.tellg();
    if (end == std::streampos(-1) || end < start) throw Io_error("cgal_wm: cannot read '" + name + "'");
    is.seekg(start);
    bytes.resize(std::size_t(end - start));
    is.read(&bytes[0], std::streamsize(bytes.size()));
    if (std::size_t(is.gcount()) != bytes.size()) throw Io_error("cgal_wm: cannot read '" + name + "'");
  } else {
    is.clear();
    std::ostringstream content;
    if (is.peek() != std::char_traits<char>::eof()) content << is.rdbuf();
    if (is.bad() || !content) throw Io_error("cgal_wm: cannot read '" + name + "'");
    bytes = content.str();
  }
  return internal::Pyramid_file<Kernel>::read(bytes, name);
}

/// \ingroup cgal_wm_io
/// Writes `pyramid` to the file `path`, atomically (`write_files_atomically()`).
/// \throws Io_error naming the file and the reason.
template <typename Kernel>
void write_pyramid_file(const std::string& path, const Mesh_pyramid<Kernel>& pyramid)
{
  write_files_atomically({{path, [&](std::ostream& os) { write_pyramid(os, pyramid); }}});
}

/// \ingroup cgal_wm_io
/// Reads the pyramid file `path` (see `read_pyramid()`).
/// \throws Io_error if it cannot be opened or read, or is not a valid pyramid file.
template <typename Kernel = CGAL::Exact_predicates_inexact_constructions_kernel>
Mesh_pyramid<Kernel> read_pyramid_file(const std::string& path)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Io_error("cgal_wm: cannot read the pyramid '" + path + "': " +
                   (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  std::ifstream is(path, std::ios::binary);
  if (!is) throw Io_error("cgal_wm: cannot open '" + path + "' for reading");
  return read_pyramid<Kernel>(is, path);
}

} // namespace cgal_wm

#endif // CGAL_WM_PYRAMID_IO_H
