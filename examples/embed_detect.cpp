// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// embed_detect [MESH]
//
// The basic round trip: embed a short text message into MESH (default: the bundled head
// model) with a secret key, then test the marked copy (the message must be detected and
// decoded) and the unmarked original (nothing may be detected). Exits 0 when both hold.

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

    // The embedder builds the mesh pyramid once; default options: 250 bits, closed loop.
    const cgal_wm::Watermark_embedder<Kernel> embedder(original);
    const auto result = embedder.embed_message(key, message);

    // The marked copy has the original's faces; only the positions change. A real program
    // would save it with cgal_wm::write_mesh_atomically() and the record with
    // cgal_wm::write_record(). The record stays with the owner, like the key.
    Mesh marked = original;
    cgal_wm::set_positions(marked, result.positions);

    // Detection needs the original, the record and the key.
    const cgal_wm::Watermark_detector<Kernel> detector(original, result.record);
    const cgal_wm::Detection_result on_marked = detector.detect(marked, key);
    // The unmarked original must not be accused: no message decodes from it.
    const cgal_wm::Detection_result on_original = detector.detect(original, key);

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
