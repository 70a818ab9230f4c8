// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// The contracts of the attacks (attacks.h and attacks/*.h) and of the attack registry, on
// head (with a border) and elephant (closed), on Surface_mesh and Polyhedron_3.

#include "test_util.h"

#include <cgal_wm/attacks/registry.h>

#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

namespace {

using test::Mesh;
using test::Point;
using test::Polyhedron;

const char* const two_meshes[] = {"head", "elephant"};

template <typename TM>
std::vector<Point> points_of(const TM& m)
{
  std::vector<Point> p;
  for (auto v : vertices(m)) p.push_back(get(CGAL::vertex_point, m, v));
  return p;
}

template <typename TM>
std::size_t nv(const TM& m)
{
  return static_cast<std::size_t>(std::distance(vertices(m).first, vertices(m).second));
}
template <typename TM>
std::size_t nf(const TM& m)
{
  return static_cast<std::size_t>(std::distance(faces(m).first, faces(m).second));
}

double largest_side(const CGAL::Bbox_3& b)
{
  return std::max({b.xmax() - b.xmin(), b.ymax() - b.ymin(), b.zmax() - b.zmin()});
}

// Largest per-coordinate change between two position lists of equal size.
double max_coordinate_change(const std::vector<Point>& a, const std::vector<Point>& b)
{
  REQUIRE(a.size() == b.size());
  double m = 0.;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(a[i][c] - b[i][c]));
  return m;
}

} // namespace

TEMPLATE_TEST_CASE("noise attacks: bounded per coordinate, connectivity kept, deterministic per seed", "[attacks]", Mesh,
                   Polyhedron)
{
  for (const char* name : two_meshes) {
    INFO(name);
    const TestType m0 = test::load<TestType>(name);
    const auto p0 = points_of(m0);
    const double side = largest_side(CGAL::Polygon_mesh_processing::bbox(m0));
    TestType a = m0, b = m0, c = m0;
    cgal_wm::add_uniform_noise(a, 0.0045, 7);
    cgal_wm::add_uniform_noise(b, 0.0045, 7);
    cgal_wm::add_uniform_noise(c, 0.0045, 8);
    CHECK(nf(a) == nf(m0));
    const double da = max_coordinate_change(p0, points_of(a));
    CHECK(da <= 0.0045 * side);
    CHECK(da > 0.9 * 0.0045 * side); // uniform: the extremes are reached on thousands of draws
    CHECK(points_of(a) == points_of(b));
    CHECK(points_of(a) != points_of(c));

    // benchmark noise: bounded by A times the mean distance to the centroid
    double cx = 0., cy = 0., cz = 0., dbar = 0.;
    for (const auto& p : p0) cx += p.x() / double(p0.size()), cy += p.y() / double(p0.size()), cz += p.z() / double(p0.size());
    for (const auto& p : p0) dbar += std::sqrt(CGAL::squared_distance(p, Point(cx, cy, cz))) / double(p0.size());
    TestType d = m0;
    cgal_wm::add_centroid_noise(d, 0.005, 3);
    const double dd = max_coordinate_change(p0, points_of(d));
    CHECK(dd <= 0.005 * dbar * (1. + 1e-9));
    CHECK(dd > 0.9 * 0.005 * dbar);

    // Gaussian noise: the sample deviation matches sigma (thousands of samples: 5 %)
    TestType g = m0;
    cgal_wm::add_gaussian_noise(g, 0.001, 5);
    const auto pg = points_of(g);
    double s2 = 0.;
    for (std::size_t i = 0; i < p0.size(); ++i)
      for (int k = 0; k < 3; ++k) s2 += CGAL::square(pg[i][k] - p0[i][k]);
    CHECK(std::sqrt(s2 / double(3 * p0.size())) == Approx(0.001 * test::diagonal(m0)).epsilon(0.05));
  }
}

TEMPLATE_TEST_CASE("quantization puts every coordinate on the bounding-box grid", "[attacks]", Mesh, Polyhedron)
{
  for (const char* name : two_meshes) {
    INFO(name);
    TestType m = test::load<TestType>(name);
    const auto b = CGAL::Polygon_mesh_processing::bbox(m);
    const auto p0 = points_of(m);
    cgal_wm::quantize_coordinates(m, 7);
    const auto p = points_of(m);
    for (int c = 0; c < 3; ++c) {
      const double lo = b.min(c), ext = b.max(c) - b.min(c);
      for (const auto& q : p) {
        const double k = (q[c] - lo) / ext * 127.;
        CHECK(std::abs(k - std::round(k)) < 1e-6);
      }
    }
    CHECK(max_coordinate_change(p0, p) <= 0.5 * largest_side(b) / 127. * (1. + 1e-9));
    const auto b2 = CGAL::Polygon_mesh_processing::bbox(m);
    CHECK(b2.xmin() == Approx(b.xmin()));
    CHECK(b2.zmax() == Approx(b.zmax()));
    CHECK_THROWS_AS(cgal_wm::quantize_coordinates(m, 0), cgal_wm::Error);
  }
}

TEMPLATE_TEST_CASE("smoothing attacks: Laplacian shrinks, Taubin much less, factor 1 is the identity", "[attacks]", Mesh,
                   Polyhedron)
{
  for (const char* name : two_meshes) {
    INFO(name);
    const TestType m0 = test::load<TestType>(name);
    const double d0 = test::diagonal(m0);
    TestType lap = m0, tau = m0;
    cgal_wm::laplacian_smooth(lap, 0.5, 15);
    cgal_wm::taubin_smooth(tau, 15);
    CHECK(nv(lap) == nv(m0));
    CHECK(test::diagonal(lap) < d0);
    CHECK(d0 - test::diagonal(tau) < 0.5 * (d0 - test::diagonal(lap)));
    CHECK_THROWS_AS(cgal_wm::laplacian_smooth(lap, 1.5, 1), cgal_wm::Error);
    CHECK_THROWS_AS(cgal_wm::taubin_smooth(tau, 1, 0.5, -0.4), cgal_wm::Error);

    TestType same = m0;
    cgal_wm::relaxation_filter(same, 3, 1.);
    CHECK(max_coordinate_change(points_of(m0), points_of(same)) < 1e-12 * d0);
    TestType filtered = m0, relaxed = m0;
    cgal_wm::relaxation_filter(filtered, 15, 0.);
    cgal_wm::relax_mesh(relaxed, CGAL::parameters::number_of_iterations(15));
    CHECK(max_coordinate_change(points_of(filtered), points_of(relaxed)) < 1e-12 * d0);
    CHECK(max_coordinate_change(points_of(m0), points_of(filtered)) > 1e-4 * d0);
  }
}

TEMPLATE_TEST_CASE("cotangent smoothing keeps a flat mesh's interior in place (linear precision), uniform does not",
                   "[attacks]", Mesh, Polyhedron)
{
  // a jittered 9 x 9 grid in the plane z = 1, triangulated
  const int n = 9;
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2); // no triangle folds
  std::vector<Point> points;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const bool inner = i > 0 && j > 0 && i < n - 1 && j < n - 1;
      points.emplace_back(i + (inner ? jitter(gen) : 0.), j + (inner ? jitter(gen) : 0.), 1.);
    }
  std::vector<std::vector<std::size_t>> triangles;
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const std::size_t a = std::size_t(j * n + i), b = a + 1, c = a + std::size_t(n), d = c + 1;
      triangles.push_back({a, b, d});
      triangles.push_back({a, d, c});
    }
  TestType flat;
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, triangles, flat);
  TestType cot = flat, uni = flat;
  cgal_wm::cotangent_smooth(cot, 0.9, 3);
  cgal_wm::laplacian_smooth(uni, 0.9, 3);
  const auto p0 = points_of(flat), pc = points_of(cot), pu = points_of(uni);
  double inner_cot = 0., inner_uniform = 0., off_plane = 0., off_side = 0.;
  for (std::size_t k = 0; k < p0.size(); ++k) {
    off_plane = std::max(off_plane, std::abs(pc[k].z() - 1.));
    const double x = p0[k].x(), y = p0[k].y();
    const bool on_side = x == 0. || y == 0. || x == n - 1. || y == n - 1.;
    if (!on_side) {
      inner_cot = std::max(inner_cot, std::sqrt(CGAL::squared_distance(p0[k], pc[k])));
      inner_uniform = std::max(inner_uniform, std::sqrt(CGAL::squared_distance(p0[k], pu[k])));
    } else { // on a side, 3 or more vertices from a corner (what the corners' rounding does not reach)
      const bool vertical = x == 0. || x == n - 1.;
      const double along = vertical ? y : x;
      if (std::min(along, n - 1. - along) >= 3.)
        off_side = std::max(off_side, vertical ? std::abs(pc[k].x() - x) : std::abs(pc[k].y() - y));
    }
  }
  INFO("inner vertices moved by at most " << inner_cot << " (cotangent), " << inner_uniform << " (uniform)");
  CHECK(off_plane < 1e-12);
  CHECK(off_side < 1e-12); // border vertices slide along the straight sides
  CHECK(inner_uniform > 0.05);
  // what the border's motion reaches in 3 steps moves, vertices 3 rings in and more stay
  // (linear precision: the weights reproduce every linear function)
  std::size_t still = 0, deep = 0;
  for (std::size_t k = 0; k < p0.size(); ++k) {
    const long i = std::lround(p0[k].x()), j = std::lround(p0[k].y());
    if (std::min({i, j, n - 1 - i, n - 1 - j}) < 3) continue;
    ++deep;
    still += std::sqrt(CGAL::squared_distance(p0[k], pc[k])) < 1e-12;
  }
  CHECK(deep > 0);
  CHECK(still == deep);
  CHECK_THROWS_AS(cgal_wm::cotangent_smooth(cot, 1.5, 1), cgal_wm::Error);
}

TEST_CASE("multiresolution filtering on the attacker's pyramid: factor 1 resynthesises the copy", "[attacks]")
{
  for (const char* name : two_meshes) {
    INFO(name);
    const Mesh m0 = test::load(name);
    const double d0 = test::diagonal(m0);
    Mesh one = m0, zero = m0, two = m0;
    cgal_wm::multiresolution_filter(one, 0.1875, 1.);
    CHECK(max_coordinate_change(points_of(m0), points_of(one)) < 1e-9 * d0);
    cgal_wm::multiresolution_filter(zero, 0.1875, 0.);
    cgal_wm::multiresolution_filter(two, 0.1875, 2.);
    const double dz = max_coordinate_change(points_of(m0), points_of(zero));
    const double dt = max_coordinate_change(points_of(m0), points_of(two));
    CHECK(dz > 1e-4 * d0);
    CHECK(dt > 1e-4 * d0);
    CHECK(CGAL::is_valid_polygon_mesh(zero));
  }
}

TEMPLATE_TEST_CASE("subdivision: face counts, midpoint keeps the surface, Loop stays in the box", "[attacks]", Mesh,
                   Polyhedron)
{
  for (const char* name : two_meshes) {
    INFO(name);
    const TestType m0 = test::load<TestType>(name);
    const auto b0 = CGAL::Polygon_mesh_processing::bbox(m0);
    const std::size_t V = nv(m0), F = nf(m0), E = std::size_t(std::distance(edges(m0).first, edges(m0).second));
    TestType mid = m0, loop = m0, s3 = m0;
    cgal_wm::subdivide(mid, cgal_wm::Subdivision_scheme::midpoint);
    CHECK(nv(mid) == V + E);
    CHECK(nf(mid) == 4 * F);
    const auto bm = CGAL::Polygon_mesh_processing::bbox(mid);
    CHECK(bm.xmin() == b0.xmin());
    CHECK(bm.ymax() == b0.ymax());
    // every old vertex stays where it was, border vertices too (CGAL's linear mask left their
    // positions uninitialised on head)
    const auto p0 = points_of(m0), pm = points_of(mid);
    std::size_t moved = 0;
    for (std::size_t i = 0; i < V; ++i) moved += !(pm[i] == p0[i]);
    CHECK(moved == 0);
    cgal_wm::subdivide(loop, cgal_wm::Subdivision_scheme::loop);
    CHECK(nf(loop) == 4 * F);
    const auto bl = CGAL::Polygon_mesh_processing::bbox(loop);
    CHECK(bl.xmin() >= b0.xmin() - 1e-12);
    CHECK(bl.zmax() <= b0.zmax() + 1e-12);
    cgal_wm::subdivide(s3, cgal_wm::Subdivision_scheme::sqrt3);
    CHECK(nv(s3) == V + F);
    if (CGAL::is_closed(m0)) CHECK(nf(s3) == 3 * F);
    CHECK(CGAL::is_valid_polygon_mesh(mid));
    CHECK(CGAL::is_valid_polygon_mesh(loop));
    CHECK(CGAL::is_valid_polygon_mesh(s3));
  }
}

TEMPLATE_TEST_CASE("isotropic remeshing reaches the mean edge length and keeps the shape", "[attacks]", Mesh, Polyhedron)
{
  for (const char* name : two_meshes) {
    INFO(name);
    const TestType m0 = test::load<TestType>(name);
    auto mean_edge = [](const TestType& m) {
      double s = 0.;
      std::size_t n = 0;
      for (auto e : edges(m)) {
        s += std::sqrt(CGAL::squared_distance(get(CGAL::vertex_point, m, source(e, m)), get(CGAL::vertex_point, m, target(e, m))));
        ++n;
      }
      return s / double(n);
    };
    TestType r = m0;
    cgal_wm::remesh_isotropically(r);
    CHECK(CGAL::is_valid_polygon_mesh(r));
    CHECK(CGAL::is_triangle_mesh(r));
    CHECK(mean_edge(r) == Approx(mean_edge(m0)).epsilon(0.3));
    CHECK(test::diagonal(r) == Approx(test::diagonal(m0)).epsilon(0.02));
    CHECK(points_of(r) != points_of(m0));
  }
}

TEST_CASE("vertex clustering gives a triangle soup of distinct cells, repairable into a surface", "[attacks]")
{
  for (const char* name : two_meshes) {
    INFO(name);
    const Mesh m0 = test::load(name);
    const auto b0 = CGAL::Polygon_mesh_processing::bbox(m0);
    const auto soup = cgal_wm::cluster_vertices(m0, 0.01);
    CHECK(soup.points.size() < m0.number_of_vertices());
    CHECK(soup.points.size() > m0.number_of_vertices() / 10);
    std::set<std::array<std::size_t, 3>> seen;
    for (auto t : soup.triangles) {
      REQUIRE(std::max({t[0], t[1], t[2]}) < soup.points.size());
      CHECK((t[0] != t[1] && t[1] != t[2] && t[0] != t[2]));
      std::sort(t.begin(), t.end());
      CHECK(seen.insert(t).second);
    }
    for (const auto& p : soup.points) CHECK(CGAL::do_overlap(p.bbox(), b0));
    const auto again = cgal_wm::cluster_vertices(m0, 0.01);
    CHECK(again.points == soup.points);
    CHECK(again.triangles == soup.triangles);
    Mesh repaired;
    cgal_wm::soup_to_mesh(soup, repaired);
    CHECK(CGAL::is_valid_polygon_mesh(repaired));
    CHECK(repaired.number_of_faces() > soup.triangles.size() / 2);
  }
}

TEMPLATE_TEST_CASE("crops remove what they promise and leave valid meshes", "[attacks]", Mesh, Polyhedron)
{
  for (const char* name : two_meshes) {
    INFO(name);
    const TestType m0 = test::load<TestType>(name);
    const auto b0 = CGAL::Polygon_mesh_processing::bbox(m0);
    TestType c = m0;
    cgal_wm::crop(c, cgal_wm::Crop_side::y_max, 0.3);
    const double cut = b0.ymax() - 0.3 * (b0.ymax() - b0.ymin());
    for (auto f : faces(c)) {
      double y = 0.;
      for (auto v : CGAL::vertices_around_face(halfedge(f, c), c)) y += get(CGAL::vertex_point, c, v).y() / 3.;
      CHECK(y <= cut);
    }
    CHECK(nv(c) < nv(m0));
    CHECK(CGAL::is_valid_polygon_mesh(c));

    TestType ball = m0, same = m0, other = m0;
    cgal_wm::crop_ball(ball, 0.25, 11);
    cgal_wm::crop_ball(same, 0.25, 11);
    cgal_wm::crop_ball(other, 0.25, 12);
    const double removed = 1. - double(nv(ball)) / double(nv(m0));
    CHECK(removed > 0.15);
    CHECK(removed < 0.35);
    CHECK(points_of(ball) == points_of(same));
    CHECK(points_of(ball) != points_of(other));
    CHECK(CGAL::is_valid_polygon_mesh(ball));
    CHECK_THROWS_AS(cgal_wm::crop_ball(ball, 1.5, 1), cgal_wm::Error);
  }
}

TEMPLATE_TEST_CASE("format conversion: OBJ rounds to its digits, STL welds back to the same vertices", "[attacks]", Mesh,
                   Polyhedron)
{
  for (const char* name : two_meshes) {
    INFO(name);
    const TestType m0 = test::load<TestType>(name);
    TestType obj = m0;
    cgal_wm::convert_through_format(obj, cgal_wm::Text_mesh_format::obj, 6);
    REQUIRE(nv(obj) == nv(m0));
    CHECK(nf(obj) == nf(m0));
    const double change = max_coordinate_change(points_of(m0), points_of(obj));
    CHECK(change <= 1e-5 * largest_side(CGAL::Polygon_mesh_processing::bbox(m0)));
    TestType ply = m0;
    cgal_wm::convert_through_format(ply, cgal_wm::Text_mesh_format::ply, 17);
    CHECK(points_of(ply) == points_of(m0));
    const auto stl = cgal_wm::convert_through_stl(m0);
    CHECK(stl.points.size() == nv(m0)); // the test meshes have no two vertices at one float position
    CHECK(stl.triangles.size() == nf(m0));
  }
}

TEST_CASE("a second owner's mark keeps the connectivity and depends on the key only", "[attacks]")
{
  const Mesh m0 = test::load("head");
  Mesh a = m0, b = m0, c = m0;
  cgal_wm::add_second_watermark(a, "pirate", 250, 0.08);
  cgal_wm::add_second_watermark(b, "pirate", 250, 0.08);
  cgal_wm::add_second_watermark(c, "pirate", 350, 0.04, 0.0625);
  CHECK(a.number_of_vertices() == m0.number_of_vertices());
  CHECK(points_of(a) == points_of(b));
  CHECK(points_of(a) != points_of(m0));
  CHECK(points_of(c) != points_of(a));
  CHECK_THROWS_AS(cgal_wm::add_second_watermark(a, "pirate", 250, 0.08, 0.9), cgal_wm::Error);
}

TEST_CASE("the registry runs every attack with its defaults, deterministically per seed", "[attacks][registry]")
{
  const Mesh m0 = test::load("head");
  std::set<std::string> names;
  for (const auto& attack : cgal_wm::attack_registry<Mesh>()) {
    INFO(attack.name);
    CHECK(names.insert(attack.name).second);
    for (const auto& p : attack.parameters) {
      CHECK(p.default_value >= p.min);
      CHECK(p.default_value <= p.max);
    }
    const auto a = cgal_wm::run_attack(attack, m0, {}, 5);
    const auto b = cgal_wm::run_attack(attack, m0, {}, 5);
    if (a.is_soup) {
      CHECK(!a.soup.triangles.empty());
      CHECK(a.soup.points == b.soup.points);
    } else {
      CHECK(CGAL::is_valid_polygon_mesh(a.mesh));
      CHECK(a.mesh.number_of_faces() > 0);
      CHECK(points_of(a.mesh) == points_of(b.mesh));
      if (attack.seeded) CHECK(points_of(cgal_wm::run_attack(attack, m0, {}, 6).mesh) != points_of(a.mesh));
    }
  }
  CHECK(names.size() >= 20);
}

TEST_CASE("the registry refuses bad arguments", "[attacks][registry]")
{
  const auto& relax = cgal_wm::find_attack<Mesh>("relax");
  CHECK_THROWS_AS(cgal_wm::find_attack<Mesh>("frobnicate"), cgal_wm::Error);
  CHECK_THROWS_AS(cgal_wm::complete_arguments(relax, {{"steps", -1.}}), cgal_wm::Error);
  CHECK_THROWS_AS(cgal_wm::complete_arguments(relax, {{"steps", 4e9}}), cgal_wm::Error);
  CHECK_THROWS_AS(cgal_wm::complete_arguments(relax, {{"steps", 2.5}}), cgal_wm::Error);
  CHECK_THROWS_AS(cgal_wm::complete_arguments(relax, {{"steps", std::numeric_limits<double>::quiet_NaN()}}),
                  cgal_wm::Error);
  CHECK_THROWS_AS(cgal_wm::complete_arguments(relax, {{"factor", std::numeric_limits<double>::infinity()}}),
                  cgal_wm::Error);
  CHECK_THROWS_AS(cgal_wm::complete_arguments(relax, {{"lambda", 0.5}}), cgal_wm::Error);
  const auto full = cgal_wm::complete_arguments(relax, {{"steps", 3.}});
  CHECK(full.at("steps") == 3.);
  CHECK(full.at("factor") == 0.);
  const auto& crop = cgal_wm::find_attack<Mesh>("crop");
  CHECK_THROWS_AS(cgal_wm::complete_arguments(crop, {{"side", 6.}}), cgal_wm::Error);
}

TEST_CASE("reorder and similarity keep the surface", "[attacks]")
{
  const Mesh m0 = test::load("elephant");
  const auto r = cgal_wm::run_attack(cgal_wm::find_attack<Mesh>("reorder"), m0, {}, 3).mesh;
  auto p0 = points_of(m0), p1 = points_of(r);
  CHECK(p0 != p1);
  std::sort(p0.begin(), p0.end());
  std::sort(p1.begin(), p1.end());
  CHECK(p0 == p1);
  const auto s = cgal_wm::run_attack(cgal_wm::find_attack<Mesh>("similarity"), m0, {}, 3).mesh;
  const auto q0 = points_of(m0), q1 = points_of(s);
  const double k = std::sqrt(CGAL::squared_distance(q1[0], q1[1]) / CGAL::squared_distance(q0[0], q0[1]));
  for (std::size_t i = 2; i < q0.size(); i += 97)
    CHECK(std::sqrt(CGAL::squared_distance(q1[0], q1[i])) == Approx(k * std::sqrt(CGAL::squared_distance(q0[0], q0[i]))).epsilon(1e-9));
}
