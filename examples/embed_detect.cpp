// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// embed_detect [MESH]
//
// The basic round trip with the free functions: embed a short text message into MESH
// (default: the bundled head model) with a secret key, then test the marked copy (the message
// must be detected and decoded) and the unmarked original (nothing may be detected). Exits 0
// when both hold.

#include <cgal_wm/io.h>
#include <cgal_wm/watermark.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <iostream>
#include <string>

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;

int main(int argc, char** argv)
{
  const std::string path = argc > 1 ? argv[1] : CGAL_WM_DATA_DIR "/head.off";
  const std::string key = "a secret only the owner knows";
  // A message of L bytes needs 16 L + 76 watermark bits; the code is repeated to fill the
  // 250 bits requested by default, so a short message is also a robust one.
  const std::string message = "ACME";

  try {
    Mesh original;
    cgal_wm::read_triangle_mesh(path, original);

    // embed_watermark() builds the mesh pyramid and marks `marked` in place through its point
    // map (defaults: 250 bits, closed loop). The faces stay the original's; a real program
    // would save the copy with cgal_wm::write_mesh_atomically() and the record with
    // cgal_wm::write_record(). The record stays with the owner, like the key.
    Mesh marked = original;
    const auto result = cgal_wm::embed_watermark(marked, key, cgal_wm::parameters::message(message));

    // Detection needs the original, the record and the key; detect_watermark() registers and
    // resamples a suspect that was moved or remeshed.
    const cgal_wm::Detection_result on_marked = cgal_wm::detect_watermark(original, marked, result.record, key);
    // The unmarked original must not be accused: no message decodes from it.
    const cgal_wm::Detection_result on_original = cgal_wm::detect_watermark(original, original, result.record, key);

    std::cout << "mesh            " << path << " (" << original.number_of_vertices() << " vertices)\n"
              << "embedded        " << result.record.bits << " bits on level " << result.record.level
              << ", RMS displacement " << result.record.rms << " of the diagonal\n"
              << "marked copy     correlation " << on_marked.correlation << ", p-value " << on_marked.p_value
              << ", detected " << std::boolalpha << on_marked.detected << ", message \"" << on_marked.message
              << "\"\n"
              << "original        correlation " << on_original.correlation << ", p-value " << on_original.p_value
              << ", detected " << on_original.detected << ", message decoded " << on_original.message_valid << "\n";

    const bool ok = on_marked.detected && on_marked.message == message && !on_original.detected;
    std::cout << (ok ? "OK" : "FAILED") << "\n";
    return ok ? 0 : 1;
  } catch (const cgal_wm::Error& e) {
    std::cerr << "embed_detect: " << e.what() << "\n";
    return 2;
  }
}
