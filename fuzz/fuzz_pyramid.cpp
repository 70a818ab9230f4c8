// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer target: the pyramid file reader. The digest would stop every blind mutation at
// the door, so the target re-signs what it builds. An input starting with 'R' is a file body
// of its own (after the 24-byte header); any other input is a list of 5-byte edits (offset,
// 32 bits little-endian, modulo the body size; new byte value) applied to the body of a real
// pyramid (a subdivided icosahedron, with a border cut into it). Whatever reads must then run
// the pyramid's operators (a level mesh may refuse with Mismatch_error a collapse sequence
// that does not apply to the faces); whatever does not read must be refused with Io_error.

#include <cgal_wm/internal/sha256.h>
#include <cgal_wm/level_selection.h>
#include <cgal_wm/pyramid_io.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Subdivision_method_3/subdivision_methods_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/generators.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

const std::string& reference_file()
{
  static const std::string bytes = [] {
    Mesh m;
    CGAL::make_icosahedron(m, K::Point_3(0, 0, 0), 1.);
    CGAL::Subdivision_method_3::Loop_subdivision(m, CGAL::parameters::number_of_iterations(1));
    CGAL::Euler::remove_face(halfedge(*faces(m).begin(), m), m); // a border
    m.collect_garbage();
    std::ostringstream os;
    cgal_wm::write_pyramid(os, cgal_wm::build_pyramid(m, 12));
    return os.str();
  }();
  return bytes;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string& ref = reference_file();
  const std::size_t head = 24;
  std::string body;
  if (size > 0 && data[0] == 'R') {
    body.assign(reinterpret_cast<const char*>(data) + 1, size - 1);
  } else {
    body = ref.substr(head, ref.size() - head - 32);
    for (std::size_t i = 0; i + 5 <= size; i += 5) {
      std::uint32_t at;
      std::memcpy(&at, data + i, 4);
      body[at % body.size()] = char(data[i + 4]);
    }
  }
  std::string file = ref.substr(0, head) + body;
  const auto digest = cgal_wm::internal::sha256(file);
  file.append(reinterpret_cast<const char*>(digest.data()), digest.size());
  std::istringstream in(file);
  try {
    const auto p = cgal_wm::read_pyramid<K>(in, "fuzz input");
    const auto coarse = p.replay(p.original_positions());
    const auto back = p.synthesize(p.analyze(p.original_positions()));
    const cgal_wm::Watermark_level<K> level(p, p.coarse_vertex_count());
    if (coarse.size() != p.fine_vertex_count() || back.size() != p.fine_vertex_count() ||
        level.present().size() != p.coarse_vertex_count())
      std::abort();
    try {
      // a level between: its mesh is rebuilt by replaying the collapses, which refuses a
      // sequence that does not apply to the faces
      const cgal_wm::Watermark_level<K> middle(p, (p.coarse_vertex_count() + p.fine_vertex_count()) / 2);
      if (middle.coarse_positions().size() != p.fine_vertex_count()) std::abort();
    } catch (const cgal_wm::Mismatch_error&) {
    }
    std::ostringstream again;
    cgal_wm::write_pyramid(again, p);
    if (again.str() != file) std::abort(); // what reads writes back the same bytes
  } catch (const cgal_wm::Io_error&) {
  }
  return 0;
}
