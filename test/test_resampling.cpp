// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Resampling (docs/algorithm.md §9).

#include "geometry_cases.h"
#include "test_util.h"

#include <cgal_wm/registration.h>
#include <cgal_wm/resampling.h>

#include <cstdint>
#include <vector>

using test::K;
using test::Mesh;

namespace {

template <typename Result>
std::uint64_t resampling_hash(const Result& r)
{
  std::vector<double> v;
  for (const auto& p : r.positions)
    for (int c = 0; c < 3; ++c) v.push_back(p[c]);
  for (char c : r.missing) v.push_back(double(c));
  return test_geometry::hash_doubles(v);
}

double mean_edge_length(const Mesh& m)
{
  double s = 0.;
  for (auto e : m.edges()) s += std::sqrt(CGAL::squared_distance(m.point(m.vertex(e, 0)), m.point(m.vertex(e, 1))));
  return s / double(m.number_of_edges());
}

} // namespace

TEST_CASE("resampled positions of fixed copies are pinned bit for bit", "[resampling][pinned]")
{
  // Reference hashes of the positions and missing flags, recorded from the implementation
  // before it was split into stages (the cropped copies' again when registration's
  // closest-point searches began to start from the last partners, and again when they began
  // to visit the nearer box first: both moved the registered copy in its last bits; the
  // simplified copies, which are not registered, kept their hashes through the second); any
  // change of result shows here.
  struct Pin {
    const char* mesh;
    std::uint64_t cropped, simplified;
    std::size_t matched, projected, missing;
  };
  for (const Pin& pin : {Pin{"head", 0x1836832be25747baULL, 0x81340c2893abda7cULL, 301, 1186, 131},
                        Pin{"elephant", 0x4326e8376221f415ULL, 0xd5e5f5ca8d32f7e3ULL, 326, 2449, 625}}) {
    const Mesh m = test::load(pin.mesh);
    const double diag = test::diagonal(m);
    Mesh cropped = test_geometry::cropped_moved(m, diag);
    cgal_wm::apply_similarity(cropped, cgal_wm::register_suspect(m, cropped).transform);
    const auto rc = cgal_wm::resample_onto_original(m, cropped);
    const auto rs = cgal_wm::resample_onto_original(m, test_geometry::noisy_simplified(m, 0.2 * mean_edge_length(m)));
    INFO(pin.mesh << ": cropped 0x" << std::hex << resampling_hash(rc) << ", simplified 0x" << resampling_hash(rs)
                  << std::dec << ", simplified counts " << rs.matched << " / " << rs.projected << " / "
                  << rs.missing_count << ", cropped missing " << rc.missing_count);
    CHECK(resampling_hash(rc) == pin.cropped);
    CHECK(resampling_hash(rs) == pin.simplified);
    CHECK(rs.matched == pin.matched);
    CHECK(rs.projected == pin.projected);
    CHECK(rc.missing_count == pin.missing);
    // the searches on several threads, the claims and the system settled in order: the same bits
    for (unsigned threads : {2u, 3u}) {
      const auto tc = cgal_wm::resample_onto_original(m, cropped, cgal_wm::parameters::number_of_threads(threads));
      const auto ts = cgal_wm::resample_onto_original(m, test_geometry::noisy_simplified(m, 0.2 * mean_edge_length(m)),
                                                      cgal_wm::parameters::number_of_threads(threads));
      INFO(threads << " threads");
      CHECK(resampling_hash(tc) == pin.cropped);
      CHECK(resampling_hash(ts) == pin.simplified);
    }
  }
}

namespace {

// Two n x n grids side by side, not connected: the vertices along x = n are there twice.
Mesh two_grids(int n)
{
  Mesh g;
  test_geometry::add_grid(g, n, 0., 0.);
  test_geometry::add_grid(g, n, double(n), 0.);
  return g;
}

} // namespace

TEST_CASE("a re-ordered exact copy is matched vertex for vertex, coincident vertices included", "[resampling]")
{
  for (const Mesh& m : {test::load("head"), two_grids(4)}) {
    const auto r = cgal_wm::resample_onto_original(m, test_geometry::reversed(m));
    CHECK(r.matched == m.number_of_vertices());
    CHECK(r.projected == 0);
    CHECK(r.missing_count == 0);
    std::size_t moved = 0;
    for (auto v : m.vertices()) moved += r.positions[v.idx()] != m.point(v);
    CHECK(moved == 0);
  }
}

TEST_CASE("resampling reads the suspect through its point map and takes its options as named parameters",
          "[resampling]")
{
  const Mesh m = test::load("head");
  const Mesh s = test_geometry::noisy_simplified(m, 0.);
  // the suspect's points through a map that shifts them by a tenth of the diagonal along x
  // give what the mesh with those points gives, and not what the unshifted one gives
  Mesh shifted = s, moved = s;
  const double diag = test::diagonal(m);
  auto pm = shifted.add_property_map<Mesh::Vertex_index, test::Point>("v:shifted", test::Point(0., 0., 0.)).first;
  for (auto v : shifted.vertices()) {
    pm[v] = shifted.point(v) + K::Vector_3(0.1 * diag, 0., 0.);
    moved.point(v) = pm[v];
  }
  const auto plain = cgal_wm::resample_onto_original(m, s);
  const auto via_map = cgal_wm::resample_onto_original(m, shifted, CGAL::parameters::default_values(),
                                                       CGAL::parameters::vertex_point_map(pm));
  const auto direct = cgal_wm::resample_onto_original(m, moved);
  CHECK(via_map.positions == direct.positions);
  CHECK(via_map.missing == direct.missing);
  CHECK(direct.matched < plain.matched);
  CHECK(direct.missing_count > plain.missing_count);
  const auto strict = cgal_wm::resample_onto_original(m, s, cgal_wm::parameters::missing_edges(0.));
  CHECK(strict.matched == plain.matched);
  CHECK(strict.projected + strict.missing_count == plain.projected + plain.missing_count);
  CHECK(strict.missing_count > plain.missing_count);
  Mesh no_faces;
  no_faces.add_vertex(test::Point(0., 0., 0.));
  CHECK_THROWS_AS(cgal_wm::resample_onto_original(m, no_faces), cgal_wm::Invalid_mesh_error);
}
