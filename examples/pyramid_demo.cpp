// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// pyramid_demo [MESH] [--coarse N] [--out DIR]
//
// Builds the Burt-Adelson pyramid of MESH (default: the bundled head model), checks that
// synthesis gives the mesh back, then writes the coarsest level, a multiresolution-filtered
// copy (all details removed) and an enhanced copy (all details doubled) into DIR
// (default: ./pyramid_demo_output), and prints what it did.

#include <cgal_wm/io.h>
#include <cgal_wm/pyramid.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Surface_mesh.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;

namespace {

int usage(std::ostream& os, int code)
{
  os << "usage: pyramid_demo [MESH] [--coarse N] [--out DIR]\n"
        "  MESH        triangle mesh (.off .obj .ply .stl); default: the bundled head model\n"
        "  --coarse N  vertices of the coarsest level (default: a tenth of the mesh)\n"
        "  --out DIR   output directory (default: ./pyramid_demo_output)\n";
  return code;
}

double rms_distance(const std::vector<Kernel::Point_3>& a, const std::vector<Kernel::Point_3>& b)
{
  double s = 0.;
  for (std::size_t i = 0; i < a.size(); ++i) s += CGAL::squared_distance(a[i], b[i]);
  return std::sqrt(s / double(a.size()));
}

} // namespace

int main(int argc, char** argv)
{
  std::string input = std::string(CGAL_WM_DATA_DIR) + "/head.off";
  std::string out_dir = "pyramid_demo_output";
  std::size_t coarse = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") return usage(std::cout, 0);
    if (a == "--coarse" && i + 1 < argc) {
      try {
        coarse = std::stoul(argv[++i]);
      } catch (const std::exception&) {
        std::cerr << "pyramid_demo: --coarse needs a positive integer\n";
        return 2;
      }
    } else if (a == "--out" && i + 1 < argc) out_dir = argv[++i];
    else if (!a.empty() && a[0] == '-') return usage(std::cerr, 2);
    else input = a;
  }

  try {
    Mesh mesh;
    cgal_wm::read_triangle_mesh(input, mesh);
    const std::size_t n = mesh.number_of_vertices();
    if (coarse == 0) coarse = std::max<std::size_t>(4, n / 10);
    const auto bb = CGAL::Polygon_mesh_processing::bbox(mesh);
    const double diag = std::sqrt(CGAL::square(bb.xmax() - bb.xmin()) + CGAL::square(bb.ymax() - bb.ymin()) +
                                  CGAL::square(bb.zmax() - bb.zmin()));

    const auto t0 = std::chrono::steady_clock::now();
    const auto pyramid = cgal_wm::build_pyramid(mesh, coarse);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const auto& original = pyramid.original_positions();
    const auto analysis = pyramid.original_analysis(); // computed on each call: keep it
    const auto back = pyramid.synthesize(analysis);
    double roundtrip = 0.;
    for (std::size_t i = 0; i < n; ++i) roundtrip = std::max(roundtrip, std::sqrt(CGAL::squared_distance(back[i], original[i])));

    const std::size_t fine = pyramid.fine_vertex_count(), n0 = pyramid.coarse_vertex_count();
    const auto filtered = cgal_wm::scale_details(pyramid, original, 0., n0, fine);
    const auto enhanced = cgal_wm::scale_details(pyramid, original, 2., n0, fine);

    std::filesystem::create_directories(out_dir);
    const std::filesystem::path dir(out_dir);
    const auto in_path = std::filesystem::weakly_canonical(input);
    auto write = [&](const std::string& name, const Mesh& m) {
      const auto p = dir / name;
      if (std::filesystem::weakly_canonical(p) == in_path)
        throw cgal_wm::Io_error("cgal_wm: refusing to overwrite the input '" + input + "'");
      cgal_wm::write_mesh_atomically(p.string(), m);
      return p.string();
    };
    Mesh coarse_mesh;
    cgal_wm::extract_level_mesh(pyramid, analysis, coarse_mesh);
    Mesh filtered_mesh = mesh, enhanced_mesh = mesh;
    cgal_wm::set_positions(filtered_mesh, filtered);
    cgal_wm::set_positions(enhanced_mesh, enhanced);
    const auto p_coarse = write("coarse.off", coarse_mesh);
    const auto p_filtered = write("filtered.off", filtered_mesh);
    const auto p_enhanced = write("enhanced.off", enhanced_mesh);

    std::cout << "input              " << input << " (" << n << " vertices, " << mesh.number_of_faces()
              << " faces)\n"
              << "pyramid            " << fine << " -> " << n0 << " vertices in " << pyramid.number_of_steps()
              << " half-edge collapses, built in " << seconds << " s\n"
              << "reconstruction     max error " << roundtrip / diag << " of the bounding-box diagonal\n"
              << "coarsest level     " << p_coarse << "\n"
              << "filtered (k = 0)   " << p_filtered << ", RMS change " << rms_distance(filtered, original) / diag
              << " of the diagonal\n"
              << "enhanced (k = 2)   " << p_enhanced << ", RMS change " << rms_distance(enhanced, original) / diag
              << " of the diagonal\n";
  } catch (const cgal_wm::Error& e) {
    std::cerr << "pyramid_demo: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pyramid_demo: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
