// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: mesh reading, the input checks and the pyramid build. The first byte picks
// the format, the rest is the file. Any exception but cgal_wm::Error, any signal, sanitizer
// report or timeout is a finding.

#include <cgal_wm/io.h>
#include <cgal_wm/pyramid.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include <unistd.h>

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size < 1) return 0;
  static const char* const ext[] = {".off", ".ply", ".obj", ".stl"};
  const std::string path = "/tmp/cgal_wm_fuzz_mesh." + std::to_string(::getpid()) + ext[data[0] % 4];
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
  }
  Mesh m;
  try {
    cgal_wm::read_triangle_mesh(path, m);
    cgal_wm::internal::check_input_mesh(m);
    if (m.number_of_vertices() <= 5000) {
      const std::size_t coarse = std::max<std::size_t>(4, m.number_of_vertices() / 4);
      if (coarse < m.number_of_vertices()) {
        const auto pyr = cgal_wm::build_pyramid(m, coarse);
        (void)pyr.coarse_vertex_count();
      }
    }
  } catch (const cgal_wm::Error&) {
  }
  std::remove(path.c_str());
  return 0;
}
