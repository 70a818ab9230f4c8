// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_FILE_IO_H
#define CGAL_WM_INTERNAL_FILE_IO_H

// File-system details behind io.h: temporary files that are renamed into place together,
// a guard that keeps CGAL's messages off std::cerr, and checks made before a mesh file is
// handed to CGAL's readers. POSIX (mkstemp, fsync).

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/parse_number.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace cgal_wm {
namespace internal {

inline std::string lower_case(std::string s)
{
  for (auto& c : s)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return s;
}

inline std::string file_extension(const std::string& path)
{
  return lower_case(std::filesystem::path(path).extension().string());
}

// Redirects std::cerr into a buffer for its lifetime (CGAL's readers and writers report there).
class Silence_cerr {
public:
  Silence_cerr() : old_(std::cerr.rdbuf(buffer_.rdbuf())) {}
  ~Silence_cerr() { std::cerr.rdbuf(old_); }
  Silence_cerr(const Silence_cerr&) = delete;
  Silence_cerr& operator=(const Silence_cerr&) = delete;
  std::string first_line() const
  {
    const std::string s = buffer_.str();
    const std::string line = s.substr(0, s.find('\n'));
    return line.empty() ? std::string("no reason given") : line;
  }

private:
  std::ostringstream buffer_;
  std::streambuf* old_;
};

inline std::string errno_text(int e) { return std::strerror(e); }

// Temporary files created next to their targets, renamed into place by commit(); whatever
// this object created and did not commit is removed on destruction.
class Temporary_files {
public:
  Temporary_files() = default;
  Temporary_files(const Temporary_files&) = delete;
  Temporary_files& operator=(const Temporary_files&) = delete;
  ~Temporary_files()
  {
    for (const auto& e : entries_) ::unlink((e.renamed ? e.target : e.temp).c_str());
  }

  // Writes `content` to a new temporary file in the directory of `target`, synced to disk.
  void create(const std::string& target, const std::string& content)
  {
    namespace fs = std::filesystem;
    const fs::path t(target);
    if (t.filename().empty()) throw Io_error("cgal_wm: cannot write '" + target + "': not a file name");
    const fs::path dir = t.has_parent_path() ? t.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      throw Io_error("cgal_wm: cannot write '" + target + "': the directory '" + dir.string() + "' does not exist");
    if (fs::is_directory(t, ec)) throw Io_error("cgal_wm: cannot write '" + target + "': it is a directory");
    std::string name = (dir / ".cgal_wm-XXXXXX").string();
    const int fd = ::mkstemp(&name[0]);
    if (fd < 0) throw Io_error("cgal_wm: cannot write '" + target + "': " + errno_text(errno));
    entries_.push_back({name, target, false});
    const mode_t mask = ::umask(0);
    ::umask(mask);
    int err = ::fchmod(fd, 0666 & ~mask) == 0 ? 0 : errno;
    for (std::size_t done = 0; err == 0 && done < content.size();) {
      const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) err = n < 0 ? errno : EIO;
      else done += std::size_t(n);
    }
    if (err == 0 && ::fsync(fd) != 0) err = errno;
    if (::close(fd) != 0 && err == 0) err = errno;
    if (err) throw Io_error("cgal_wm: cannot write '" + target + "': " + errno_text(err));
  }

  // Renames every temporary file onto its target, in creation order, then syncs the
  // directories. On failure the destructor removes the temporaries and the targets renamed.
  void commit()
  {
    for (auto& e : entries_) {
      if (::rename(e.temp.c_str(), e.target.c_str()) != 0)
        throw Io_error("cgal_wm: cannot move the output into place at '" + e.target + "': " + errno_text(errno));
      e.renamed = true;
    }
    for (const auto& e : entries_) {
      const auto dir = std::filesystem::path(e.temp).parent_path();
      const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
      if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
      }
    }
    entries_.clear();
  }

private:
  struct Entry {
    std::string temp, target;
    bool renamed;
  };
  std::vector<Entry> entries_;
};

// The element counts an OFF or PLY header announces (0, 0 when there is no such header or it
// cannot be parsed here; CGAL's reader then judges the file). Throws Invalid_mesh_error for a
// PLY header that CGAL's reader would mishandle.
inline void header_counts(const std::string& path, const std::string& ext, std::uint64_t& nv, std::uint64_t& nf)
{
  nv = nf = 0;
  std::ifstream in(path, std::ios::binary);
  std::string tok, line;
  if (ext == ".off") {
    auto next = [&](std::string& t) {
      while (in >> t) {
        if (t[0] != '#') return true;
        std::getline(in, line);
      }
      return false;
    };
    if (!next(tok) || tok.size() < 3 || tok.compare(tok.size() - 3, 3, "OFF") != 0) return;
    if (!next(tok) || !parse_unsigned(tok, nv)) return nv = 0, void();
    if (!next(tok) || !parse_unsigned(tok, nf)) return nv = nf = 0, void();
  } else if (ext == ".ply") {
    bool element = false;
    for (int i = 0; i < 1000 && std::getline(in, line) && line.rfind("end_header", 0) != 0; ++i) {
      std::istringstream ls(line);
      std::string kw, what, count;
      std::uint64_t n = 0;
      ls >> kw;
      // CGAL's PLY reader appends a property to the last element without checking there is one
      if (kw == "property" && !element)
        throw Invalid_mesh_error("cgal_wm: '" + path + "' has a PLY property before any element");
      if (kw == "element") element = true;
      if (kw == "element" && (ls >> what >> count) && parse_unsigned(count, n)) {
        if (what == "vertex") nv = n;
        if (what == "face") nf = n;
      }
    }
  }
}

// Throws Io_error unless `path` is a readable regular file with a mesh extension, and
// Invalid_mesh_error if its header announces more than the file can hold (at least 3 bytes
// a vertex and 4 a face, the smallest binary encodings) or more than 2^32-2 elements.
inline void check_readable_mesh_file(const std::string& path)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (!fs::exists(st)) throw Io_error("cgal_wm: cannot read '" + path + "': no such file");
  if (fs::is_directory(st)) throw Io_error("cgal_wm: cannot read '" + path + "': it is a directory");
  if (!fs::is_regular_file(st)) throw Io_error("cgal_wm: cannot read '" + path + "': not a regular file");
  if (!std::ifstream(path, std::ios::binary))
    throw Io_error("cgal_wm: cannot read '" + path + "': " + errno_text(errno));
  const std::string ext = file_extension(path);
  if (ext != ".off" && ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".ts")
    throw Io_error("cgal_wm: cannot read '" + path + "': unknown extension (use .off, .obj, .ply, .stl or .ts)");
  std::uint64_t nv = 0, nf = 0;
  header_counts(path, ext, nv, nf);
  const std::uint64_t size = fs::file_size(path, ec);
  if (nv > UINT32_MAX - 2 || nf > UINT32_MAX - 2 || (!ec && 3 * nv + 4 * nf > size))
    throw Invalid_mesh_error("cgal_wm: '" + path + "' announces " + std::to_string(nv) + " vertices and " +
                             std::to_string(nf) + " faces, more than its " + std::to_string(size) +
                             " bytes can hold");
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_FILE_IO_H
