// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// bench_pyramid MESH [COARSE_VERTICES] [--loop K] [--sqrt3 K] [--repeat R] [--collapse-only]
//
// Builds the pyramid of MESH (optionally Loop-subdivided, then sqrt(3)-subdivided, K times
// each first; a subdivision step multiplies the vertices by about 4 and 3) down to
// COARSE_VERTICES (default: a tenth of the vertices) and, in the same run and on a copy of the
// same mesh, plain CGAL edge_collapse to the same vertex count with the same Garland-Heckbert
// cost and half-edge placement: once alone, and once also with the pyramid's collapse filter
// (its default minimum angle and normal change), which makes the collapses the pyramid makes,
// so that the second ratio is the cost of recording the pyramid on top of the collapses
// themselves. Prints one JSON object; times are medians over R runs. The peak memory is the
// process's after the first build (the input mesh and the build, nothing after it), and
// pyramid_memory_mb what the pyramid holds once built (resident memory after the build less
// before it). With --collapse-only the program runs the filtered edge_collapse alone, to
// COARSE_VERTICES, so that its peak memory is that of the collapses without a pyramid.

#include <cgal_wm/pyramid.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Subdivision_method_3/subdivision_methods_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <nlohmann/json.hpp>

#include "bench_util.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
namespace SMS = CGAL::Surface_mesh_simplification;

namespace {

using bench::median;
using bench::peak_memory_mb;
using bench::seconds_since;

// Counts removed vertices so that the baseline stops at the same vertex count as the pyramid.
struct Counting_visitor : SMS::Edge_collapse_visitor_base<Mesh> {
  std::size_t* current;
  void OnCollapsed(const SMS::Edge_profile<Mesh>&, Mesh::Vertex_index) { --*current; }
};

// Seconds of CGAL's edge_collapse on a copy of `input` down to `target` vertices, with the
// pyramid's cost and placement and, when `filtered`, its collapse filter.
double plain_edge_collapse_seconds(const Mesh& input, std::size_t target, bool filtered)
{
  Mesh sm = input;
  std::size_t current = sm.number_of_vertices();
  const auto t0 = std::chrono::steady_clock::now();
  using GH = SMS::GarlandHeckbert_plane_policies<Mesh, K>;
  const cgal_wm::internal::Quadric_half_edge_policies<Mesh, GH> policies(sm, !CGAL::is_closed(sm));
  cgal_wm::internal::Vertex_count_stop stop{&current, target};
  Counting_visitor visitor;
  visitor.current = &current;
  const auto np = CGAL::parameters::get_cost(policies.cost()).get_placement(policies.placement()).visitor(visitor);
  if (filtered)
    SMS::edge_collapse(sm, stop, np.filter(cgal_wm::internal::Quality_filter()));
  else
    SMS::edge_collapse(sm, stop, np);
  return seconds_since(t0);
}

} // namespace

int main(int argc, char** argv)
{
  std::size_t loop = 0, sqrt3 = 0, repeat = 3;
  bool collapse_only = false;
  bench::Command_line cl("bench_pyramid",
                         "usage: bench_pyramid MESH [COARSE_VERTICES] [--loop K] [--sqrt3 K] [--repeat R] [--collapse-only]\n");
  cl.integer("--loop", loop, 0, 6, "  --loop K    Loop-subdivide the mesh K times first (default 0, at most 6)\n")
      .integer("--sqrt3", sqrt3, 0, 8, "  --sqrt3 K   then sqrt(3)-subdivide it K times (default 0, at most 8)\n")
      .integer("--repeat", repeat, 1, 999999999, "  --repeat R  runs, medians reported (default 3)\n")
      .flag("--collapse-only", collapse_only,
            "  --collapse-only  only the filtered edge_collapse, no pyramid: its time and peak memory\n");
  if (const int status = cl.parse(argc, argv, 2); status >= 0) return status;
  const std::vector<std::string>& positional = cl.positional;
  Mesh mesh;
  if (!CGAL::IO::read_polygon_mesh(positional[0], mesh) || mesh.is_empty()) {
    std::cerr << "bench_pyramid: cannot read a triangle mesh from " << positional[0] << "\n";
    return 2;
  }
  if (loop) CGAL::Subdivision_method_3::Loop_subdivision(mesh, CGAL::parameters::number_of_iterations(unsigned(loop)));
  if (sqrt3) CGAL::Subdivision_method_3::Sqrt3_subdivision(mesh, CGAL::parameters::number_of_iterations(unsigned(sqrt3)));
  const std::size_t n = mesh.number_of_vertices();
  const std::size_t coarse = positional.size() > 1 ? std::stoul(positional[1]) : std::max<std::size_t>(4, n / 10);

  return bench::run("bench_pyramid", [&] {
    nlohmann::json out;
    out["mesh"] = positional[0];
    out["loop_subdivisions"] = loop;
    out["sqrt3_subdivisions"] = sqrt3;
    out["vertices"] = n;
    out["requested_coarse_vertices"] = coarse;
    out["runs"] = repeat;
    if (collapse_only) {
      std::vector<double> filtered;
      for (std::size_t r = 0; r < repeat; ++r) filtered.push_back(plain_edge_collapse_seconds(mesh, coarse, true));
      out["filtered_edge_collapse_seconds"] = median(filtered);
      out["peak_memory_mb"] = peak_memory_mb();
      std::cout << out.dump() << std::endl;
      return;
    }
    std::vector<double> build, collapse, filtered, analysis, synth;
    double roundtrip = 0., memory = 0., held = 0.;
    std::size_t reached = 0;
    const auto bb = CGAL::Polygon_mesh_processing::bbox(mesh);
    const double diag = std::sqrt(CGAL::square(bb.xmax() - bb.xmin()) + CGAL::square(bb.ymax() - bb.ymin()) +
                                  CGAL::square(bb.zmax() - bb.zmin()));
    for (std::size_t r = 0; r < repeat; ++r) {
      const double before = bench::resident_memory_mb();
      auto t0 = std::chrono::steady_clock::now();
      const auto pyr = cgal_wm::build_pyramid(mesh, coarse);
      build.push_back(seconds_since(t0));
      if (r == 0) {
        memory = peak_memory_mb(); // the input mesh and the build, nothing after it
        held = bench::resident_memory_mb() - before;
      }
      reached = pyr.coarse_vertex_count();
      t0 = std::chrono::steady_clock::now();
      const auto a = pyr.original_analysis();
      analysis.push_back(seconds_since(t0));
      t0 = std::chrono::steady_clock::now();
      const auto back = pyr.synthesize(a);
      synth.push_back(seconds_since(t0));
      if (r == 0) {
        const auto& orig = pyr.original_positions();
        for (std::size_t i = 0; i < orig.size(); ++i)
          roundtrip = std::max(roundtrip, std::sqrt(CGAL::squared_distance(orig[i], back[i])) / diag);
      }
      collapse.push_back(plain_edge_collapse_seconds(mesh, reached, false));
      filtered.push_back(plain_edge_collapse_seconds(mesh, reached, true));
    }
    out["coarse_vertices"] = reached;
    out["build_seconds"] = median(build);
    out["edge_collapse_seconds"] = median(collapse);
    out["ratio"] = median(build) / median(collapse);
    out["filtered_edge_collapse_seconds"] = median(filtered);
    out["ratio_to_filtered"] = median(build) / median(filtered);
    out["analysis_seconds"] = median(analysis);
    out["synthesis_seconds"] = median(synth);
    out["roundtrip_error"] = roundtrip;
    out["peak_memory_mb"] = memory;
    out["pyramid_memory_mb"] = held;
    std::cout << out.dump() << std::endl;
  });
}
