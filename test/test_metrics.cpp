// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Metrics (metrics.h): bounding boxes and surface distances, and that bad input throws
// instead of hanging or crashing.

#include "geometry_cases.h"
#include "test_util.h"

#include <cgal_wm/metrics.h>

#include <cmath>
#include <limits>
#include <random>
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
  // parallel planes: the same distance either way
  CHECK(d.rms_a_to_b == Approx(d.rms));
  CHECK(d.rms_b_to_a == Approx(d.rms));
  CHECK(d.max_a_to_b == Approx(d.max));
  CHECK(d.larger_rms() == Approx(d.rms));
}

TEST_CASE("one-sided surface distances: a part of a plane lies on the plane, not the other way", "[metrics]")
{
  // b = [0, 2]^2 is a part of a = [0, 4]^2: every sample of b lies on a, while the samples of
  // a outside b are up to the corner (4, 4) away from it
  const Mesh a = grid(4, 0.), b = grid(2, 0.);
  const auto d = cgal_wm::surface_distance(a, b);
  CHECK(d.rms_b_to_a < 1e-12);
  CHECK(d.max_b_to_a < 1e-12);
  CHECK(d.rms_a_to_b > 0.1 * 2. / std::sqrt(32.));
  CHECK(d.max_a_to_b == Approx(std::sqrt(8.) / std::sqrt(32.)).epsilon(0.05));
  CHECK(d.max_a_to_b <= std::sqrt(8.) / std::sqrt(32.) + 1e-12);
  CHECK(d.larger_rms() == d.rms_a_to_b);
  CHECK(d.max == d.max_a_to_b);
  // the pooled RMS lies between the one-sided ones
  CHECK(d.rms > d.rms_b_to_a);
  CHECK(d.rms < d.rms_a_to_b);
  // swapped, the sides swap (the diagonal is b's now)
  const auto e = cgal_wm::surface_distance(b, a);
  CHECK(e.rms_a_to_b < 1e-12);
  // the same samples of a, the same distances, in model units
  CHECK(e.rms_b_to_a * e.diagonal == Approx(d.rms_a_to_b * d.diagonal));
}

TEST_CASE("the meter of a surface-RMS search measures as surface_distance does", "[metrics]")
{
  // internal::Surface_meter keeps the reference's samples and tree for many copies with its
  // connectivity: its figures are surface_distance()'s, bit for bit
  const Mesh m = test::load("head");
  std::vector<Point> points(m.points().begin(), m.points().end());
  std::vector<cgal_wm::internal::Face_indices> faces;
  for (auto f : m.faces()) {
    cgal_wm::internal::Face_indices t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) t[std::size_t(k++)] = cgal_wm::internal::Index(v.idx());
    faces.push_back(t);
  }
  const cgal_wm::internal::Surface_meter<Point> meter(points, faces);
  const double diag = test::diagonal(m);
  for (unsigned seed : {1u, 2u}) {
    std::mt19937_64 gen(seed);
    std::normal_distribution<double> noise(0., 1e-3 * diag * seed);
    std::vector<Point> moved = points;
    for (auto& p : moved) p = Point(p.x() + noise(gen), p.y() + noise(gen), p.z() + noise(gen));
    const auto a = meter.measure(moved);
    const auto b = cgal_wm::surface_distance(m, test::with_positions(m, moved));
    CHECK(a.rms_a_to_b == b.rms_a_to_b);
    CHECK(a.rms_b_to_a == b.rms_b_to_a);
    CHECK(a.max_a_to_b == b.max_a_to_b);
    CHECK(a.max_b_to_a == b.max_b_to_a);
    CHECK(a.rms == b.rms);
    CHECK(a.diagonal == b.diagonal);
    CHECK(a.rms_a_to_b > 0.);
  }
}

TEST_CASE("surface_distance is the same on every call for a seed, and the samples are uniform by area",
          "[metrics]")
{
  // a marked-like copy: head with every vertex moved by a small, varying offset
  const Mesh m = test::load("head");
  Mesh moved = m;
  int k = 0;
  for (auto v : moved.vertices()) {
    const auto& p = moved.point(v);
    const double e = 1e-3 * std::sin(0.7 * ++k);
    moved.point(v) = Point(p.x() + e, p.y() - 0.5 * e, p.z() + 0.25 * e);
  }
  const auto d1 = cgal_wm::surface_distance(m, moved), d2 = cgal_wm::surface_distance(m, moved);
  CHECK(d1.rms == d2.rms); // bit for bit: the sampler's every draw comes from the seed
  CHECK(d1.max == d2.max);
  const auto other = cgal_wm::surface_distance(m, moved, CGAL::parameters::random_seed(99u));
  CHECK(other.rms != d1.rms);
  CHECK(other.rms == Approx(d1.rms).epsilon(0.05));

  // on a unit square cut into triangles of areas 1/2, 1/4 and 1/4, the share of samples on
  // each follows its area
  Mesh sq;
  const auto a = sq.add_vertex(Point(0, 0, 0)), b = sq.add_vertex(Point(1, 0, 0)), c = sq.add_vertex(Point(1, 1, 0)),
             d = sq.add_vertex(Point(0, 1, 0)), e = sq.add_vertex(Point(0.5, 1, 0));
  sq.add_face(a, b, c);
  sq.add_face(a, c, e);
  sq.add_face(a, e, d);
  const auto samples = cgal_wm::internal::area_samples(sq, get(CGAL::vertex_point, sq), 4000., 5u);
  REQUIRE(samples.size() == 5 + 12000);
  std::size_t left = 0; // x < y/2: the triangle a e d, a quarter of the area
  for (std::size_t i = 5; i < samples.size(); ++i) {
    CHECK(samples[i].z() == 0.);
    CHECK(samples[i].x() >= 0.);
    CHECK(samples[i].x() <= 1.);
    CHECK(samples[i].y() >= 0.);
    CHECK(samples[i].y() <= 1.);
    left += samples[i].x() < 0.5 * samples[i].y() ? 1 : 0;
  }
  // binomial(12000, 1/4): mean 3000, standard deviation 47
  CHECK(left > 3000 - 250);
  CHECK(left < 3000 + 250);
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
