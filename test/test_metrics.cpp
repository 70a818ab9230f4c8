// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Metrics (metrics.h): bounding boxes and surface distances, and that bad input throws
// instead of hanging or crashing.

#include "geometry_cases.h"
#include "test_util.h"

#include <cgal_wm/metrics.h>

#include <limits>
#include <vector>

using test::Mesh;
using test::Point;

namespace {

Mesh grid(int n, double height)
{
  Mesh g;
  test_geometry::add_grid(g, n, 0., height);
  return g;
}

} // namespace

TEST_CASE("bounding-box measures follow the vertex point map", "[metrics]")
{
  const Mesh g = grid(4, 0.);
  CHECK(cgal_wm::bounding_box_diagonal(g) == Approx(std::sqrt(32.)));
  CHECK(cgal_wm::largest_bounding_box_side(g) == 4.);
  Mesh h = g;
  auto stretched = h.add_property_map<Mesh::Vertex_index, Point>("v:stretched", Point(0., 0., 0.)).first;
  for (auto v : h.vertices()) stretched[v] = Point(3. * h.point(v).x(), h.point(v).y(), 0.);
  CHECK(cgal_wm::largest_bounding_box_side(h, CGAL::parameters::vertex_point_map(stretched)) == 12.);
  CHECK(cgal_wm::bounding_box_diagonal(h, CGAL::parameters::vertex_point_map(stretched)) == Approx(std::sqrt(160.)));
}

TEST_CASE("surface distances: zero for a copy, the offset for parallel planes", "[metrics]")
{
  const Mesh m = test::load("head");
  const auto same = cgal_wm::surface_distance(m, m);
  CHECK(same.rms < 1e-12);
  CHECK(same.max < 1e-12);
  CHECK(same.diagonal == Approx(test::diagonal(m)));

  // every sample of one plane lies 0.25 from the other, and the samples of the other plane
  // lie within it too (its border matches), so both RMS and maximum are 0.25 / diagonal
  const Mesh a = grid(4, 0.), b = grid(4, 0.25);
  const auto d = cgal_wm::surface_distance(a, b);
  CHECK(d.diagonal == Approx(std::sqrt(32.)));
  CHECK(d.rms == Approx(0.25 / std::sqrt(32.)));
  CHECK(d.max == Approx(0.25 / std::sqrt(32.)));
  // the same through a point map of the first mesh that lifts it onto the second
  Mesh lifted = a;
  auto up = lifted.add_property_map<Mesh::Vertex_index, Point>("v:up", Point(0., 0., 0.)).first;
  for (auto v : lifted.vertices()) up[v] = Point(lifted.point(v).x(), lifted.point(v).y(), 0.25);
  CHECK(cgal_wm::surface_distance(lifted, b, CGAL::parameters::vertex_point_map(up)).max < 1e-12);
  // more samples do not move a constant distance; the seed does not either
  CHECK(cgal_wm::surface_distance(a, b, cgal_wm::parameters::samples_per_face(10.)).rms == Approx(d.rms));
  CHECK(cgal_wm::surface_distance(a, b, CGAL::parameters::random_seed(7u)).max == Approx(d.max));
}

TEST_CASE("surface_distance throws on input it cannot measure instead of hanging or crashing", "[metrics]")
{
  const Mesh good = grid(3, 0.);
  for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
    Mesh m = good;
    m.point(*std::next(m.vertices().begin(), 5)) = Point(bad, 0., 0.);
    INFO("coordinate " << bad);
    CHECK_THROWS_AS(cgal_wm::surface_distance(m, good), cgal_wm::Invalid_mesh_error);
    CHECK_THROWS_AS(cgal_wm::surface_distance(good, m), cgal_wm::Invalid_mesh_error);
  }
  // every face degenerate: all vertices on one line, then all on one point
  Mesh line = good, point = good;
  for (auto v : line.vertices()) line.point(v) = Point(line.point(v).x() + 0.5 * line.point(v).y(), 0., 0.);
  for (auto v : point.vertices()) point.point(v) = Point(1., 2., 3.);
  CHECK_THROWS_AS(cgal_wm::surface_distance(line, good), cgal_wm::Invalid_mesh_error);
  CHECK_THROWS_AS(cgal_wm::surface_distance(good, point), cgal_wm::Invalid_mesh_error);
  // finite coordinates whose areas overflow
  Mesh huge = good;
  for (auto v : huge.vertices()) huge.point(v) = Point(1e300 * huge.point(v).x(), 1e300 * huge.point(v).y(), 0.);
  CHECK_THROWS_AS(cgal_wm::surface_distance(huge, good), cgal_wm::Invalid_mesh_error);
  // no faces
  Mesh empty;
  CHECK_THROWS_AS(cgal_wm::surface_distance(empty, good), cgal_wm::Invalid_mesh_error);
  CHECK_THROWS_AS(cgal_wm::surface_distance(good, good, cgal_wm::parameters::samples_per_face(-1.)), cgal_wm::Error);
}

TEST_CASE("surface_distance measures meshes with some degenerate faces", "[metrics]")
{
  // one vertex moved onto its neighbour: the two faces at that edge have zero area
  const Mesh a = grid(3, 0.);
  Mesh b = a;
  const auto v = *std::next(b.vertices().begin(), 5), w = *std::next(b.vertices().begin(), 6);
  b.point(v) = b.point(w);
  const auto d = cgal_wm::surface_distance(a, b);
  CHECK(std::isfinite(d.rms));
  CHECK(d.max < 1e-12); // still the same square
}
