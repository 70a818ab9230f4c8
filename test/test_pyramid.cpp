// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// The promises of docs/algorithm.md section 3: exact reconstruction, replay, linearity,
// determinism, genericity and clear errors.

#include "test_util.h"

#include <cgal_wm/pyramid.h>
#include <cgal_wm/internal/collapse_policies.h>
#include <cgal_wm/internal/pyramid_rows.h>

#include <CGAL/Surface_mesh_simplification/Edge_collapse_visitor_base.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/boost/graph/generators.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>

#include <boost/property_map/property_map.hpp>

#include <cmath>
#include <cstdint>
#include <random>

using test::K;
using test::Mesh;
using test::Point;

namespace {

std::vector<Point> random_positions(std::size_t n, unsigned seed)
{
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1., 1.);
  std::vector<Point> out;
  for (std::size_t i = 0; i < n; ++i) out.emplace_back(u(gen), u(gen), u(gen));
  return out;
}

// The two pyramids made the same collapses.
template <typename Pyramid>
void require_same_steps(const Pyramid& p1, const Pyramid& p2)
{
  REQUIRE(p1.number_of_steps() == p2.number_of_steps());
  for (std::size_t s = 0; s < p1.number_of_steps(); ++s) {
    REQUIRE(p1.steps()[s].removed == p2.steps()[s].removed);
    REQUIRE(p1.steps()[s].survivor == p2.steps()[s].survivor);
  }
}

namespace SMS = CGAL::Surface_mesh_simplification;

// Records every collapse as (v0, v1, the point kept, its cost) and counts the vertices left.
struct Collapse_log : SMS::Edge_collapse_visitor_base<Mesh> {
  struct Entry {
    Mesh::Vertex_index v0, v1;
    Point kept;
    double cost;
    bool operator==(const Entry& o) const { return v0 == o.v0 && v1 == o.v1 && kept == o.kept && cost == o.cost; }
  };
  std::vector<Entry>* entries;
  std::size_t* current;
  void OnSelected(const SMS::Edge_profile<Mesh>&, boost::optional<double> c, std::size_t, std::size_t)
  {
    last_cost = c ? *c : -1.;
  }
  void OnCollapsing(const SMS::Edge_profile<Mesh>& p, const boost::optional<Point>& placement)
  {
    entries->push_back({p.v0(), p.v1(), *placement, last_cost});
  }
  void OnCollapsed(const SMS::Edge_profile<Mesh>&, Mesh::Vertex_index) { --*current; }
  double last_cost = -1.;
};

// The collapses of CGAL's edge_collapse on a copy of `m` down to `target` vertices with the
// pyramid's filter and either its combined policies or the black-box GH cost and placement.
std::vector<Collapse_log::Entry> collapses(const Mesh& m, std::size_t target, bool combined)
{
  Mesh sm = m;
  using GH = SMS::GarlandHeckbert_plane_policies<Mesh, K>;
  std::vector<Collapse_log::Entry> out;
  std::size_t current = sm.number_of_vertices();
  Collapse_log log;
  log.entries = &out;
  log.current = &current;
  cgal_wm::internal::Vertex_count_stop stop{&current, target};
  const cgal_wm::internal::Quality_filter filter;
  const bool border = !CGAL::is_closed(sm);
  if (combined) {
    const cgal_wm::internal::Quadric_half_edge_policies<Mesh, GH> policies(sm, border);
    SMS::edge_collapse(sm, stop,
                       CGAL::parameters::get_cost(policies.cost()).get_placement(policies.placement()).filter(filter).visitor(log));
  } else {
    const GH gh(sm);
    const cgal_wm::internal::Half_edge_placement<GH> placement{&gh, border};
    SMS::edge_collapse(sm, stop, CGAL::parameters::get_cost(gh).get_placement(placement).filter(filter).visitor(log));
  }
  return out;
}

} // namespace

TEST_CASE("the combined quadric policies make the black-box policies' collapses, costs to the bit", "[pyramid]")
{
  for (const char* name : {"head", "elephant"}) { // with a border, closed
    INFO(name);
    const Mesh m = test::load(name);
    const auto a = collapses(m, m.number_of_vertices() / 10, true);
    const auto b = collapses(m, m.number_of_vertices() / 10, false);
    REQUIRE(a.size() == m.number_of_vertices() - m.number_of_vertices() / 10);
    REQUIRE(a.size() == b.size());
    std::size_t same = 0;
    for (std::size_t i = 0; i < a.size(); ++i) same += a[i] == b[i];
    CHECK(same == a.size());
    for (const auto& e : a) REQUIRE(std::isfinite(e.cost));
  }
}

TEST_CASE("synthesis of the analysis reproduces every test mesh to 1e-9 of the diagonal", "[pyramid]")
{
  for (const auto& name : test::all_meshes()) {
    const Mesh m = test::load(name);
    const std::size_t n = m.number_of_vertices();
    for (std::size_t coarse : {n / 4, std::max<std::size_t>(n / 20, 60)}) {
      const auto pyr = cgal_wm::build_pyramid(m, coarse);
      INFO(name << " down to " << coarse);
      CHECK(pyr.coarse_vertex_count() == coarse);
      CHECK(pyr.number_of_steps() == n - coarse);
      const auto back = pyr.synthesize(pyr.original_analysis());
      const double err = test::max_distance(back, cgal_wm::get_positions(m)) / test::diagonal(m);
      CHECK(err <= 1e-9);
      // the stored relaxation weights of every recorded row sum to exactly one
      for (std::size_t r = 0; r < pyr.number_of_rows(); ++r) {
        double s = 0.;
        for (const auto& e : pyr.row_weights(r)) s += e.second;
        REQUIRE(s == 1.);
      }
    }
  }
}

TEST_CASE("replay of the original gives its own coarse mesh bit for bit", "[pyramid]")
{
  for (const std::string name : {"head", "elephant"}) {
    const Mesh m = test::load(name);
    const auto pyr = cgal_wm::build_pyramid(m, m.number_of_vertices() / 8);
    const auto coarse = pyr.replay(pyr.original_positions());
    const auto ref = pyr.original_analysis().positions;
    for (auto v : pyr.vertices_at(pyr.coarse_vertex_count())) REQUIRE(coarse[v] == ref[v]);
    // through a mesh with the original's connectivity too
    const auto via_mesh = cgal_wm::replay_analysis(pyr, m, pyr.coarse_vertex_count());
    for (auto v : pyr.vertices_at(pyr.coarse_vertex_count())) REQUIRE(via_mesh[v] == ref[v]);
  }
}

TEST_CASE("stored weights are single-precision roundings that keep a row's sum of one exact", "[pyramid]")
{
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-1., 1.);
  for (int t = 0; t < 2000; ++t) {
    // a relaxation-like row: 3 to 30 weights, at most 4 in magnitude, summing to one
    const std::size_t n = 3 + std::size_t(gen() % 28);
    const double range = t % 3 == 0 ? 4. : 1.;
    std::vector<std::pair<int, double>> row(n);
    double sum = 0.;
    for (std::size_t e = 0; e + 1 < n; ++e) sum += row[e].second = range * u(gen) / double(n);
    row[n - 1].second = 1. - sum;
    double largest = 0.;
    for (const auto& e : row) largest = std::max(largest, std::abs(e.second));
    std::vector<float> out(n);
    cgal_wm::internal::round_row_weights(row, out.data());
    double stored = 0.;
    for (float w : out) stored += double(w);
    INFO("row " << t << " of " << n << " weights");
    REQUIRE(stored == 1.);
    // each weight moved by at most half a grid step, the largest by the residue as well
    const double grid = std::ldexp(1., int(std::ceil(std::log2(largest))) - 23);
    for (std::size_t e = 0; e < n; ++e) REQUIRE(std::abs(double(out[e]) - row[e].second) <= 0.5 * double(n) * grid);
  }
  // a row that does not sum to one is rounded to the nearest floats
  const std::vector<std::pair<int, double>> other{{0, 0.3}, {1, 0.1}, {2, 1. / 3.}};
  std::vector<float> out(3);
  cgal_wm::internal::round_row_weights(other, out.data());
  CHECK(out == std::vector<float>{0.3f, 0.1f, float(1. / 3.)});
}

TEST_CASE("a step's vertices are one-byte places in its table, or verbatim beyond 256 of them", "[pyramid]")
{
  using Rows = cgal_wm::internal::Pyramid_rows;
  using Row = std::vector<std::pair<std::uint32_t, double>>;
  const boost::typed_identity_property_map<std::uint32_t> ids;
  auto uniform = [](std::vector<std::uint32_t> vs) {
    Row row;
    for (auto v : vs) row.emplace_back(v, 1. / double(vs.size()));
    return row;
  };
  std::vector<std::uint32_t> many; // 300 distinct vertices: more than a table addresses
  for (std::uint32_t v = 100; v < 400; ++v) many.push_back(v);
  // step by step: (row vertex, its entries) and the frame vertices
  struct Step {
    std::uint32_t removed, survivor;
    std::vector<std::pair<std::uint32_t, std::vector<std::uint32_t>>> rows;
    std::vector<std::uint32_t> frame;
  };
  const std::vector<Step> steps{
      {0, 1, {{0, {1, 2, 3}}, {1, {0, 2, 5, 1}}}, {2, 3, 3, 5}},
      {10, 11, {{10, many}, {11, {10, 400, 401}}}, {100, 101}},
      {2, 3, {{2, {3, 5, 1}}, {3, {2, 5}}}, {5, 1}}, // names vertices of step 0 again
  };
  Rows r;
  r.reserve(steps.size(), 1000);
  for (const Step& st : steps) {
    r.begin_step(st.removed, st.survivor);
    for (const auto& [v, entries] : st.rows) r.add_row(v, uniform(entries), ids);
    for (std::size_t k = 0; k < st.frame.size(); k += 2) r.add_frame_pair(st.frame[k], st.frame[k + 1]);
    r.end_step();
  }
  r.end_recording();

  REQUIRE(r.number_of_rows() == 6);
  std::vector<std::uint32_t> all_rows, all_entries, all_frames;
  std::size_t row = 0;
  for (std::size_t s = 0; s < steps.size(); ++s) {
    INFO("step " << s);
    const std::size_t table = r.step_vertex_begin[s + 1] - r.step_vertex_begin[s];
    if (s == 1)
      CHECK(table > Rows::local_table_limit);
    else
      CHECK(table <= Rows::local_table_limit);
    for (const auto& [v, entries] : steps[s].rows) {
      CHECK(r.step_of_row(row) == s);
      CHECK(r.row_vertex(row) == v);
      const auto got = r.row_entries(row);
      REQUIRE(got.size() == entries.size());
      for (std::size_t e = 0; e < got.size(); ++e) {
        CHECK(got[e].first == entries[e]);
        CHECK(std::abs(got[e].second - 1. / double(entries.size())) <= 1e-7);
      }
      all_rows.push_back(v);
      all_entries.insert(all_entries.end(), entries.begin(), entries.end());
      ++row;
    }
    all_frames.insert(all_frames.end(), steps[s].frame.begin(), steps[s].frame.end());
  }
  // the table of step 0 holds its 5 distinct vertices once each
  CHECK(r.step_vertex_begin[1] == 5);
  auto listed = [&](Rows::Part part) {
    std::vector<std::uint32_t> out;
    r.for_each_vertex(part, [&](std::uint32_t v) { out.push_back(v); });
    return out;
  };
  CHECK(listed(Rows::Part::rows) == all_rows);
  CHECK(listed(Rows::Part::entries) == all_entries);
  CHECK(listed(Rows::Part::frames) == all_frames);
  // what a file holds sets the same tables and places again
  Rows again = r;
  again.set_vertices(all_rows, all_entries, all_frames, 1000);
  CHECK(again.step_vertex_begin == r.step_vertex_begin);
  CHECK(again.step_vertex == r.step_vertex);
  CHECK(again.row_local == r.row_local);
  CHECK(again.entry_local == r.entry_local);
  CHECK(again.frame_local == r.frame_local);
}

TEST_CASE("the analysis does not depend on where the mesh lies", "[pyramid]")
{
  // With weights that summed to one only within float rounding (6e-8), a translation by a
  // million diagonals would leak about 0.06 of the diagonal into every detail.
  for (const std::string name : {"head", "elephant"}) { // with a border, closed
    INFO(name);
    const Mesh m = test::load(name);
    const auto pyr = cgal_wm::build_pyramid(m, num_vertices(m) / 10);
    const double d = test::diagonal(m);
    const K::Vector_3 t(1e6 * d, -0.7e6 * d, 0.4e6 * d);
    std::vector<Point> moved;
    for (const auto& p : pyr.original_positions()) moved.push_back(p + t);
    const auto a = pyr.analyze(moved);
    const auto o = pyr.original_analysis();
    REQUIRE(a.details.size() == o.details.size());
    double worst_detail = 0., worst_position = 0.;
    for (std::size_t r = 0; r < o.details.size(); ++r)
      worst_detail = std::max(worst_detail, std::sqrt((a.details[r] - o.details[r]).squared_length()));
    for (auto v : pyr.vertices_at(pyr.coarse_vertex_count()))
      worst_position = std::max(worst_position, std::sqrt(CGAL::squared_distance(a.positions[v], o.positions[v] + t)));
    CHECK(worst_detail <= 1e-6 * d);
    CHECK(worst_position <= 1e-6 * d);
  }
}

TEST_CASE("replay is linear in the positions", "[pyramid]")
{
  const Mesh m = test::load("fandisk");
  const auto pyr = cgal_wm::build_pyramid(m, 600);
  const auto& X = pyr.original_positions();
  const auto Y = random_positions(X.size(), 11);
  const double a = 0.7, b = -2.5;
  std::vector<Point> Z;
  for (std::size_t i = 0; i < X.size(); ++i)
    Z.push_back(CGAL::ORIGIN + a * (X[i] - CGAL::ORIGIN) + b * (Y[i] - CGAL::ORIGIN));
  const auto rx = pyr.replay(X), ry = pyr.replay(Y), rz = pyr.replay(Z);
  double worst = 0., scale = 0.;
  for (auto v : pyr.vertices_at(pyr.coarse_vertex_count())) {
    const Point expected = CGAL::ORIGIN + a * (rx[v] - CGAL::ORIGIN) + b * (ry[v] - CGAL::ORIGIN);
    worst = std::max(worst, std::sqrt(CGAL::squared_distance(expected, rz[v])));
    scale = std::max(scale, std::sqrt((rz[v] - CGAL::ORIGIN).squared_length()));
  }
  CHECK(worst <= 1e-10 * scale);
  // and an intermediate level obeys it as well
  const std::size_t mid = 3000;
  const auto mx = pyr.replay(X, mid), my = pyr.replay(Y, mid), mz = pyr.replay(Z, mid);
  for (auto v : pyr.vertices_at(mid)) {
    const Point expected = CGAL::ORIGIN + a * (mx[v] - CGAL::ORIGIN) + b * (my[v] - CGAL::ORIGIN);
    REQUIRE(std::sqrt(CGAL::squared_distance(expected, mz[v])) <= 1e-10 * scale);
  }
}

TEST_CASE("pyramids are deterministic run to run", "[pyramid]")
{
  const Mesh m = test::load("camel");
  const auto p1 = cgal_wm::build_pyramid(m, 900);
  const auto p2 = cgal_wm::build_pyramid(m, 900);
  require_same_steps(p1, p2);
  REQUIRE(p1.number_of_rows() == p2.number_of_rows());
  for (std::size_t r = 0; r < p1.number_of_rows(); ++r) REQUIRE(p1.row_weights(r) == p2.row_weights(r));
  REQUIRE(p1.original_analysis().details == p2.original_analysis().details);
  REQUIRE(p1.original_analysis().positions == p2.original_analysis().positions);
}

TEST_CASE("the pyramid is generic: Polyhedron_3 gives the pyramid of Surface_mesh", "[pyramid][generic]")
{
  const Mesh sm = test::load("elephant");
  test::Polyhedron poly = test::load<test::Polyhedron>("elephant");
  const auto ps = cgal_wm::build_pyramid(sm, 300);
  const auto pp = cgal_wm::build_pyramid(poly, 300);
  require_same_steps(pp, ps);
  // analysis, edit, synthesis and write-back on the Polyhedron itself
  auto a = pp.original_analysis();
  for (auto& d : a.details) d = d * 0.5;
  cgal_wm::set_positions(poly, pp.synthesize(a));
  const auto again = cgal_wm::replay_analysis(pp, poly, pp.coarse_vertex_count());
  const auto smoothed_sm = ps.synthesize([&] {
    auto b = ps.original_analysis();
    for (auto& d : b.details) d = d * 0.5;
    return b;
  }());
  CHECK(test::max_distance(cgal_wm::get_positions(poly), smoothed_sm) <= 1e-12 * test::diagonal(sm));
  // replay through the Polyhedron equals replay of the same positions with the other pyramid
  const auto on_sm = ps.replay(smoothed_sm);
  for (auto v : pp.vertices_at(pp.coarse_vertex_count()))
    CHECK(std::sqrt(CGAL::squared_distance(again[v], on_sm[v])) <= 1e-12 * test::diagonal(sm));
  test::Polyhedron coarse;
  const auto ids = cgal_wm::extract_level_mesh(pp, pp.original_analysis(), coarse);
  CHECK(ids.size() == 300);
  CHECK(coarse.size_of_vertices() == 300);
  CHECK(coarse.is_valid());
}

TEST_CASE("the pyramid reads the vertex_point_map it is given, for its input checks too", "[pyramid][generic]")
{
  // `collapsed` keeps its own points all at the origin (which the input checks refuse) and
  // holds the elephant scaled by 2 in a property map; `scaled` holds the same points as its own.
  const Mesh m = test::load("elephant");
  Mesh scaled = m, collapsed = m;
  auto vpm = collapsed.add_property_map<Mesh::Vertex_index, Point>("v:scaled").first;
  for (auto v : vertices(m)) {
    scaled.point(v) = CGAL::ORIGIN + 2. * (m.point(v) - CGAL::ORIGIN);
    vpm[v] = scaled.point(v);
    collapsed.point(v) = CGAL::ORIGIN;
  }
  const auto np = CGAL::parameters::vertex_point_map(vpm);
  CHECK_THROWS_AS(cgal_wm::build_pyramid(collapsed, 300), cgal_wm::Invalid_mesh_error);
  const auto pv = cgal_wm::build_pyramid(collapsed, 300, np);
  const auto ps = cgal_wm::build_pyramid(scaled, 300);
  require_same_steps(pv, ps);
  REQUIRE(pv.original_positions() == ps.original_positions());
  REQUIRE(pv.original_analysis().details == ps.original_analysis().details);
  CHECK(cgal_wm::get_positions(collapsed, np) == cgal_wm::get_positions(scaled));
  CHECK(cgal_wm::replay_analysis(pv, collapsed, 500, np) == ps.replay(ps.original_positions(), 500));
}

TEST_CASE("bad input gets a clear exception", "[pyramid][errors]")
{
  SECTION("empty mesh")
  {
    Mesh empty;
    CHECK_THROWS_AS(cgal_wm::build_pyramid(empty, 1), cgal_wm::Invalid_mesh_error);
  }
  SECTION("non-triangle faces")
  {
    Mesh quads;
    CGAL::make_hexahedron(Point(0, 0, 0), Point(1, 0, 0), Point(1, 1, 0), Point(0, 1, 0), Point(0, 1, 1),
                          Point(0, 0, 1), Point(1, 0, 1), Point(1, 1, 1), quads);
    CHECK_THROWS_WITH(cgal_wm::build_pyramid(quads, 4), Catch::Contains("non-triangular"));
  }
  SECTION("non-manifold vertex")
  {
    // two triangles that share only a vertex
    Mesh bow;
    const auto c = bow.add_vertex(Point(0, 0, 0));
    const auto a1 = bow.add_vertex(Point(1, 0, 0)), b1 = bow.add_vertex(Point(1, 1, 0));
    const auto a2 = bow.add_vertex(Point(-1, 0, 0)), b2 = bow.add_vertex(Point(-1, -1, 0));
    bow.add_face(c, a1, b1);
    bow.add_face(c, a2, b2);
    CHECK_THROWS_WITH(cgal_wm::build_pyramid(bow, 3), Catch::Contains("non-manifold"));
  }
  SECTION("isolated vertex")
  {
    Mesh m = test::load("head");
    m.add_vertex(Point(0, 0, 0));
    CHECK_THROWS_WITH(cgal_wm::build_pyramid(m, 100), Catch::Contains("isolated"));
  }
  SECTION("zero-length edge")
  {
    Mesh m = test::load("head");
    const auto e = *edges(m).begin();
    m.point(target(e, m)) = m.point(source(e, m));
    CHECK_THROWS_WITH(cgal_wm::build_pyramid(m, 100), Catch::Contains("zero-length"));
  }
  SECTION("requested level not below the vertex count")
  {
    const Mesh m = test::load("head");
    CHECK_THROWS_AS(cgal_wm::build_pyramid(m, m.number_of_vertices()), cgal_wm::Invalid_mesh_error);
    CHECK_THROWS_AS(cgal_wm::build_pyramid(m, m.number_of_vertices() + 5), cgal_wm::Invalid_mesh_error);
    CHECK_THROWS_AS(cgal_wm::build_pyramid(m, 0), cgal_wm::Invalid_mesh_error);
  }
  SECTION("replay on the wrong data")
  {
    const Mesh m = test::load("head");
    const auto pyr = cgal_wm::build_pyramid(m, 300);
    CHECK_THROWS_AS(pyr.replay(std::vector<Point>(10)), cgal_wm::Mismatch_error);
    CHECK_THROWS_AS(pyr.replay(pyr.original_positions(), 10), cgal_wm::Mismatch_error);
    const Mesh other = test::load("elephant");
    CHECK_THROWS_AS(cgal_wm::replay_analysis(pyr, other, 300), cgal_wm::Mismatch_error);
    Mesh flipped = m; // same vertex count, different faces
    CGAL::Polygon_mesh_processing::reverse_face_orientations(flipped);
    CHECK_THROWS_AS(cgal_wm::replay_analysis(pyr, flipped, 300), cgal_wm::Mismatch_error);
  }
  SECTION("more weights than 32-bit offsets hold")
  {
    // about 50 million vertices: too large to build here, so the limit is checked directly
    using Rows = cgal_wm::internal::Pyramid_rows;
    CHECK(Rows::check_offset(0xffffffffu) == 0xffffffffu);
    CHECK_THROWS_WITH(Rows::check_offset(std::size_t(1) << 32), Catch::Contains("too large for a pyramid"));
    CHECK_THROWS_AS(Rows::check_offset(std::size_t(1) << 32), cgal_wm::Invalid_mesh_error);
  }
  SECTION("the errors share one base class")
  {
    Mesh empty;
    CHECK_THROWS_AS(cgal_wm::build_pyramid(empty, 1), cgal_wm::Error);
  }
}

TEST_CASE("a level that the quality filter cannot reach stops the pyramid early", "[pyramid]")
{
  // An icosahedron cannot go below 4 vertices (a tetrahedron): ask for 2.
  Mesh m;
  CGAL::make_icosahedron(m, Point(0, 0, 0), 1.);
  const auto pyr = cgal_wm::build_pyramid(m, 2);
  CHECK(pyr.coarse_vertex_count() > 2);
  CHECK(pyr.coarse_vertex_count() < 12);
  CHECK(test::max_distance(pyr.synthesize(pyr.original_analysis()), pyr.original_positions()) < 1e-12);
}
