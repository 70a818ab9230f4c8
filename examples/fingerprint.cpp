// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// fingerprint [MESH]
//
// Fingerprinting: a shop sells MESH (default: the bundled head model) to three buyers, each
// copy marked with that buyer's key by one embedder. A copy then leaks, here buyer 2's with
// uniform noise of 0.2% of the largest bounding-box side, and the shop finds its source by
// testing the leak with every buyer's record and key. Exits 0 when only buyer 2 is accused.

#include <cgal_wm/attacks.h>
#include <cgal_wm/io.h>
#include <cgal_wm/watermark.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <iostream>
#include <string>
#include <vector>

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;

int main(int argc, char** argv)
{
  const std::string path = argc > 1 ? argv[1] : CGAL_WM_DATA_DIR "/head.off";
  const std::vector<std::string> keys = {"key of buyer 1", "key of buyer 2", "key of buyer 3"};

  try {
    Mesh original;
    cgal_wm::read_triangle_mesh(path, original);

    // One embedder: the pyramid is built once, each copy then costs one embedding.
    const cgal_wm::Watermark_embedder<Kernel> embedder(original);
    std::vector<cgal_wm::Embedding_result<Kernel>> copies;
    for (const auto& key : keys) copies.push_back(embedder.embed(key));

    // The leak: buyer 2's copy, slightly perturbed (noise drawn from seed 7).
    Mesh leaked = original;
    cgal_wm::set_positions(leaked, copies[1].positions);
    cgal_wm::add_uniform_noise(leaked, 0.002, 7);

    // Each buyer's record marks different vertices, hence one detector per buyer; built from
    // the embedder, they share its pyramid instead of rebuilding it.
    std::vector<std::size_t> accused;
    for (std::size_t b = 0; b < keys.size(); ++b) {
      const cgal_wm::Watermark_detector<Kernel> detector(embedder, copies[b].record);
      const auto d = detector.detect(leaked, keys[b]);
      std::cout << "buyer " << b + 1 << ": correlation " << d.correlation << ", p-value " << d.p_value
                << (d.detected ? "  <- watermark found" : "") << "\n";
      if (d.detected) accused.push_back(b + 1);
    }

    const bool ok = accused.size() == 1 && accused.front() == 2;
    std::cout << (ok ? "OK: the leak came from buyer 2" : "FAILED: the leak was not traced to buyer 2 alone") << "\n";
    return ok ? 0 : 1;
  } catch (const cgal_wm::Error& e) {
    std::cerr << "fingerprint: " << e.what() << "\n";
    return 2;
  }
}
