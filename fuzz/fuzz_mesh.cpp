// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: mesh reading, the input checks and the pyramid build. The first byte picks
// the format, the rest is the file. Any exception but cgal_wm::Error, any signal, sanitizer
// report or timeout is a finding.
//
// Kept fast enough to matter (thousands of inputs a minute rather than hundreds): inputs are
// capped at max_input bytes (scripts/sanitize.sh passes the same -max_len), the pyramid is
// built only for meshes of at most max_pyramid_vertices vertices, and the file every input is
// written to is opened once, in memory-backed /dev/shm when there is one.

#include <cgal_wm/io.h>
#include <cgal_wm/pyramid.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include <fcntl.h>
#include <unistd.h>

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

namespace {

constexpr std::size_t max_input = 16384;
constexpr std::size_t max_pyramid_vertices = 400;

// The five files an input may be written to (one a format), named once per process.
struct Input_files {
  std::string path[5];
  Input_files()
  {
    const std::string dir = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
    static const char* const ext[] = {".off", ".ply", ".obj", ".stl", ".ts"};
    for (int i = 0; i < 5; ++i) path[i] = dir + "/cgal_wm_fuzz_mesh." + std::to_string(::getpid()) + ext[i];
  }
  ~Input_files()
  {
    for (const auto& p : path) std::remove(p.c_str());
  }
};

bool write_whole(const std::string& path, const std::uint8_t* data, std::size_t size)
{
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0) return false;
  bool ok = true;
  while (ok && size > 0) {
    const ssize_t n = ::write(fd, data, size);
    ok = n > 0;
    if (ok) data += n, size -= std::size_t(n);
  }
  return ::close(fd) == 0 && ok;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size < 1 || size > max_input) return 0;
  static const Input_files files;
  const std::string& path = files.path[data[0] % 5];
  if (!write_whole(path, data + 1, size - 1)) return 0;
  Mesh m;
  try {
    cgal_wm::read_triangle_mesh(path, m);
    cgal_wm::internal::check_input_mesh(m);
    if (m.number_of_vertices() <= max_pyramid_vertices) {
      const std::size_t coarse = std::max<std::size_t>(4, m.number_of_vertices() / 2);
      if (coarse < m.number_of_vertices()) {
        const auto pyr = cgal_wm::build_pyramid(m, coarse);
        (void)pyr.coarse_vertex_count();
      }
    }
  } catch (const cgal_wm::Error&) {
  }
  return 0;
}
