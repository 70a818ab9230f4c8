// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// The promises of docs/algorithm.md sections 1-2: divided differences and relaxation weights.

#include "test_util.h"

#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/relaxation.h>

#include <CGAL/Subdivision_method_3/subdivision_methods_3.h>
#include <CGAL/boost/graph/generators.h>

#include <map>
#include <random>

using test::K;
using test::Mesh;
using test::Point;
using V = Mesh::Vertex_index;

namespace {

Mesh from_faces(const std::vector<Point>& pts, const std::vector<cgal_wm::internal::Face_indices>& fs)
{
  return cgal_wm::internal::make_surface_mesh(pts, fs);
}

// Triangular lattice of side 1 on (-r..r)^2 in lattice coordinates; returns the mesh and the
// index of the lattice point (0,0).
Mesh equilateral_grid(int r, std::size_t& centre)
{
  std::vector<Point> pts;
  std::map<std::pair<int, int>, cgal_wm::internal::Index> id;
  for (int j = -r; j <= r; ++j)
    for (int i = -r; i <= r; ++i) {
      id[{i, j}] = cgal_wm::internal::Index(pts.size());
      pts.emplace_back(i + 0.5 * j, j * std::sqrt(3.) / 2., 0.);
    }
  std::vector<cgal_wm::internal::Face_indices> fs;
  for (int j = -r; j < r; ++j)
    for (int i = -r; i < r; ++i) {
      fs.push_back({id[{i, j}], id[{i + 1, j}], id[{i, j + 1}]});
      fs.push_back({id[{i + 1, j}], id[{i + 1, j + 1}], id[{i, j + 1}]});
    }
  centre = id[{0, 0}];
  return from_faces(pts, fs);
}

// Square grid split into triangles, in the plane z = 0.3x - 0.2y + 1, interior vertices
// jittered inside the plane; border vertices jittered along the (straight) border sides.
Mesh jittered_planar_grid(int n, unsigned seed)
{
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<Point> pts;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      double x = i, y = j;
      const bool bx = (i == 0 || i == n), by = (j == 0 || j == n);
      if (!bx) x += u(gen);
      if (!by) y += u(gen);
      pts.emplace_back(x, y, 0.3 * x - 0.2 * y + 1.);
    }
  std::vector<cgal_wm::internal::Face_indices> fs;
  auto at = [n](int i, int j) { return cgal_wm::internal::Index(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      fs.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      fs.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return from_faces(pts, fs);
}

double weight_of(const std::vector<std::pair<V, double>>& row, V v)
{
  for (const auto& [u, w] : row)
    if (u == v) return w;
  return 0.;
}

double row_sum(const std::vector<std::pair<V, double>>& row)
{
  double s = 0.;
  for (const auto& e : row) s += e.second;
  return s;
}

bool in_one_ring(V v, V u, const Mesh& m)
{
  for (auto w : CGAL::vertices_around_target(v, m))
    if (w == u) return true;
  return false;
}

} // namespace

TEST_CASE("divided difference coefficients sum to zero on every interior edge", "[relaxation]")
{
  for (const std::string name : {"head", "fandisk", "camel"}) {
    const Mesh m = test::load(name);
    std::size_t defined = 0;
    for (auto h : halfedges(m)) {
      const auto dd = cgal_wm::divided_difference(h, m);
      if (!dd.defined) {
        CHECK((CGAL::is_border_edge(h, m) || dd.coefficients == std::array<double, 4>{{0., 0., 0., 0.}}));
        continue;
      }
      ++defined;
      double sum = 0., scale = 0.;
      for (double c : dd.coefficients) {
        sum += c;
        scale = std::max(scale, std::abs(c));
      }
      INFO(name << " halfedge " << h);
      REQUIRE(std::abs(sum) <= 1e-12 * scale);
      // the two flap coefficients are positive, as in the cotangent form
      REQUIRE(dd.coefficients[0] > 0.);
      REQUIRE(dd.coefficients[1] > 0.);
    }
    CHECK(defined > 0);
  }
}

TEST_CASE("divided differences annihilate affine functions of a flat diamond, convex or not", "[relaxation]")
{
  // l2 beyond k: the unfolded quad is not convex at k, so H_k < 0 and c_j > 0.
  for (const auto& l2 : {Point(0.4, -0.7, 0.), Point(2., -0.2, 0.), Point(-1.5, -0.1, 0.)}) {
    const std::vector<Point> flat{Point(0, 0, 0), Point(1, 0, 0), Point(0.5, 1, 0), l2};
    // the same diamond tilted into an arbitrary plane
    const std::vector<Point> tilted = [&] {
      std::vector<Point> t;
      for (const auto& p : flat)
        t.emplace_back(0.8 * p.x() - 0.6 * p.y() + 3., 0.36 * p.x() + 0.48 * p.y() + 1.,
                       0.48 * p.x() + 0.64 * p.y() + 2.);
      return t;
    }();
    for (const std::vector<Point>* pts : {&flat, &tilted}) {
      const Mesh m = from_faces(*pts, {{0, 1, 2}, {1, 0, 3}});
      const auto h = halfedge(V(0), V(1), m).first;
      const auto dd = cgal_wm::divided_difference(h, m);
      REQUIRE(dd.defined);
      REQUIRE(dd.vertices[0] == V(2));
      REQUIRE(dd.vertices[1] == V(3));
      REQUIRE(dd.vertices[2] == V(0));
      REQUIRE(dd.vertices[3] == V(1));
      for (int c = 0; c < 3; ++c) {
        double s = 0., one = 0.;
        for (int i = 0; i < 4; ++i) {
          s += dd.coefficients[i] * m.point(dd.vertices[i])[c];
          one += dd.coefficients[i];
        }
        CHECK(std::abs(s) < 1e-12);
        CHECK(std::abs(one) < 1e-12);
      }
      if (l2.x() > 1.) CHECK(dd.coefficients[2] > 0.);
      if (l2.x() < 0.) CHECK(dd.coefficients[3] > 0.);
    }
  }
}

TEST_CASE("uniform sanity case: four equilateral triangles give (+1, +1, -1, -1)", "[relaxation]")
{
  std::size_t c = 0;
  const Mesh m = equilateral_grid(3, c);
  for (auto h : CGAL::halfedges_around_target(V(c), m)) {
    const auto dd = cgal_wm::divided_difference(h, m);
    REQUIRE(dd.defined);
    const double unit = dd.coefficients[0];
    CHECK(dd.coefficients[1] == Approx(unit));
    CHECK(dd.coefficients[2] == Approx(-unit));
    CHECK(dd.coefficients[3] == Approx(-unit));
  }
}

TEST_CASE("regular equilateral grid: 1-ring weight 1/4, flap weight -1/12", "[relaxation]")
{
  std::size_t c = 0;
  const Mesh m = equilateral_grid(4, c);
  for (bool uniform : {false, true}) {
    const auto row = cgal_wm::relaxation_weights(V(c), m, cgal_wm::parameters::uniform_weights(uniform));
    REQUIRE(row.size() == 12);
    for (const auto& [u, w] : row) {
      if (in_one_ring(V(c), u, m)) CHECK(w == Approx(0.25).margin(1e-14));
      else CHECK(w == Approx(-1. / 12.).margin(1e-14));
    }
    CHECK(row_sum(row) == Approx(1.).margin(1e-14));
  }
}

TEST_CASE("uniform coefficients give 3/(2K) on the 1-ring and -1/(2K) on flaps", "[relaxation]")
{
  Mesh m;
  CGAL::make_icosahedron(m, Point(0, 0, 0), 1.);
  CGAL::Subdivision_method_3::Loop_subdivision(m, CGAL::parameters::number_of_iterations(1));
  std::set<std::size_t> valences;
  for (auto v : vertices(m)) {
    const std::size_t K_ = degree(v, m);
    valences.insert(K_);
    const auto row = cgal_wm::relaxation_weights(v, m, cgal_wm::parameters::uniform_weights(true));
    REQUIRE(row.size() == 2 * K_);
    for (const auto& [u, w] : row) {
      if (in_one_ring(v, u, m)) CHECK(w == Approx(3. / (2. * K_)).margin(1e-14));
      else CHECK(w == Approx(-1. / (2. * K_)).margin(1e-14));
    }
  }
  CHECK(valences == std::set<std::size_t>{5, 6});
}

TEST_CASE("relaxation weights sum to one and are not symmetric", "[relaxation]")
{
  for (const auto& name : test::all_meshes()) {
    if (name == "bunny00" || name == "refined_elephant") continue; // same code path, larger
    const Mesh m = test::load(name);
    bool asymmetric = false;
    for (auto v : vertices(m)) {
      const auto row = cgal_wm::relaxation_weights(v, m);
      INFO(name << " vertex " << v);
      REQUIRE(row_sum(row) == Approx(1.).margin(1e-10));
      for (const auto& [u, w] : row) {
        REQUIRE(u != v);
        if (!asymmetric && in_one_ring(v, u, m)) {
          const auto back = cgal_wm::relaxation_weights(u, m);
          asymmetric = std::abs(weight_of(back, v) - w) > 1e-6;
        }
      }
    }
    CHECK(asymmetric);
  }
}

TEST_CASE("a flat mesh is a fixed point of relaxation", "[relaxation]")
{
  Mesh m = jittered_planar_grid(8, 7);
  const Mesh before = m;
  std::vector<V> interior;
  for (auto v : vertices(m))
    if (!CGAL::is_border(v, m)) interior.push_back(v);
  cgal_wm::relax(interior, m, CGAL::parameters::number_of_iterations(3));
  for (auto v : vertices(m)) CHECK(std::sqrt(CGAL::squared_distance(m.point(v), before.point(v))) < 1e-12);
}

TEST_CASE("degenerate diamonds are dropped whole", "[relaxation]")
{
  SECTION("sliver flap")
  {
    const Mesh m = from_faces({Point(0, 0, 0), Point(1, 0, 0), Point(0.5, 1e-10, 0), Point(0.5, -1, 0)},
                              {{0, 1, 2}, {1, 0, 3}});
    const auto dd = cgal_wm::divided_difference(halfedge(V(0), V(1), m).first, m);
    CHECK_FALSE(dd.defined);
    CHECK(dd.coefficients == std::array<double, 4>{{0., 0., 0., 0.}});
  }
  SECTION("zero-length edge")
  {
    const Mesh m = from_faces({Point(0, 0, 0), Point(0, 0, 0), Point(0.5, 1, 0), Point(0.5, -1, 0)},
                              {{0, 1, 2}, {1, 0, 3}});
    CHECK_FALSE(cgal_wm::divided_difference(halfedge(V(0), V(1), m).first, m).defined);
  }
  SECTION("a vertex without any usable difference keeps its position")
  {
    Mesh m;
    CGAL::make_icosahedron(m, Point(0, 0, 0), 1.);
    for (auto v : vertices(m)) m.point(v) = Point(1, 2, 3);
    const auto v0 = *vertices(m).begin();
    const auto row = cgal_wm::relaxation_weights(v0, m);
    REQUIRE(row.size() == 1);
    CHECK(row[0].first == v0);
    CHECK(row[0].second == 1.);
    cgal_wm::relax_mesh(m);
    CHECK(m.point(v0) == Point(1, 2, 3));
  }
  SECTION("a sliver next to a vertex changes its weights but keeps them finite and summing to one")
  {
    std::size_t c = 0;
    Mesh m = equilateral_grid(3, c);
    // squash one flap of the centre's link: move a 2-ring vertex onto the line of a link edge
    const auto h = *CGAL::halfedges_around_target(V(c), m).begin();
    const auto link = prev(h, m);
    const auto far = target(next(opposite(link, m), m), m);
    const Point a = m.point(source(link, m)), b = m.point(target(link, m));
    m.point(far) = CGAL::midpoint(a, b) + 1e-12 * (b - a);
    const auto row = cgal_wm::relaxation_weights(V(c), m);
    CHECK(row_sum(row) == Approx(1.).margin(1e-12));
    for (const auto& e : row) CHECK(std::isfinite(e.second));
    CHECK(weight_of(row, far) == 0.);
  }
}

TEST_CASE("border vertices relax along the border polygon, or stay fixed", "[relaxation]")
{
  const Mesh head = test::load("head");
  std::size_t border_vertices = 0;
  for (auto v : vertices(head)) {
    if (!CGAL::is_border(v, head)) continue;
    ++border_vertices;
    const auto row = cgal_wm::relaxation_weights(v, head);
    INFO("vertex " << v);
    REQUIRE(row.size() <= 4);
    REQUIRE(row_sum(row) == Approx(1.).margin(1e-12));
    for (const auto& e : row) REQUIRE(bool(CGAL::is_border(e.first, head)));
    const auto fixed = cgal_wm::relaxation_weights(v, head, cgal_wm::parameters::relax_boundary(false));
    REQUIRE(fixed.size() == 1);
    REQUIRE(fixed[0] == std::make_pair(v, 1.));
  }
  CHECK(border_vertices == 58);

  // Unevenly spaced vertices on a straight border side are a fixed point (the 1-D non-uniform
  // difference annihilates linear functions of arc length); corners are not.
  Mesh grid = jittered_planar_grid(10, 3);
  std::vector<V> straight;
  for (auto v : vertices(grid)) {
    if (!CGAL::is_border(v, grid)) continue;
    const auto row = cgal_wm::relaxation_weights(v, grid);
    double x = 0, y = 0, z = 0;
    for (const auto& [u, w] : row) {
      x += w * grid.point(u).x();
      y += w * grid.point(u).y();
      z += w * grid.point(u).z();
    }
    const double moved = std::sqrt(CGAL::squared_distance(Point(x, y, z), grid.point(v)));
    // the 1-D differences at v and at its border neighbours must all be on one side
    auto corner = [&](V u) {
      const Point& p = grid.point(u);
      return (p.x() == 0. || p.x() == 10.) && (p.y() == 0. || p.y() == 10.);
    };
    bool near_corner = corner(v);
    for (const auto& e : row) near_corner = near_corner || corner(e.first);
    if (!near_corner) {
      straight.push_back(v);
      CHECK(moved < 1e-12);
    }
  }
  CHECK(straight.size() == 20);
}

TEST_CASE("relaxation is generic: Polyhedron_3 gives the weights of Surface_mesh", "[relaxation][generic]")
{
  const Mesh sm = test::load("head");
  test::Polyhedron poly = test::load<test::Polyhedron>("head");
  REQUIRE(num_vertices(poly) == num_vertices(sm));
  using PV = boost::graph_traits<test::Polyhedron>::vertex_descriptor;
  std::map<PV, std::size_t> pid;
  std::vector<PV> ph;
  for (auto v : vertices(poly)) {
    pid[v] = ph.size();
    ph.push_back(v);
  }
  for (auto v : vertices(sm)) {
    auto a = cgal_wm::relaxation_weights(v, sm);
    auto b = cgal_wm::relaxation_weights(ph[v.idx()], poly);
    REQUIRE(a.size() == b.size());
    std::map<std::size_t, double> wa, wb;
    for (const auto& e : a) wa[e.first.idx()] = e.second;
    for (const auto& e : b) wb[pid[e.first]] = e.second;
    for (const auto& [k, w] : wa) REQUIRE(wb[k] == Approx(w).margin(1e-12));
  }
  test::Polyhedron p2 = poly;
  cgal_wm::relax_mesh(p2, CGAL::parameters::number_of_iterations(2));
  Mesh s2 = sm;
  cgal_wm::relax_mesh(s2, CGAL::parameters::number_of_iterations(2));
  std::size_t i = 0;
  for (auto v : vertices(p2)) {
    CHECK(std::sqrt(CGAL::squared_distance(v->point(), s2.point(V(i)))) < 1e-12);
    ++i;
  }
}

TEST_CASE("repeated relaxation is stable with the default damping", "[relaxation]")
{
  // The plain step amplifies the highest frequencies (symbol -5/4 on the regular grid, -5/3
  // along a border); the default factor 1/2 keeps every sweep a smoothing.
  for (const std::string name : {"head", "elephant"}) {
    Mesh damped = test::load(name), plain = damped;
    const Mesh original = damped;
    cgal_wm::relax_mesh(damped, CGAL::parameters::number_of_iterations(15));
    cgal_wm::relax_mesh(plain, cgal_wm::parameters::relaxation_factor(1.).number_of_iterations(15));
    double worst_damped = 0., worst_plain = 0.;
    for (auto v : vertices(original)) {
      worst_damped = std::max(worst_damped, std::sqrt(CGAL::squared_distance(damped.point(v), original.point(v))));
      worst_plain = std::max(worst_plain, std::sqrt(CGAL::squared_distance(plain.point(v), original.point(v))));
    }
    INFO(name << ": largest displacement after 15 sweeps, damped " << worst_damped / test::diagonal(original)
              << ", plain " << worst_plain / test::diagonal(original) << " of the diagonal");
    CHECK(worst_damped < 0.05 * test::diagonal(original));
    CHECK(worst_damped < worst_plain);
  }
}
