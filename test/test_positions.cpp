// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// positions.h: positions in the order of vertices(tm), through any vertex point map.

#include "test_util.h"

#include <cgal_wm/positions.h>

#include <vector>

using test::Mesh;
using test::Point;

TEST_CASE("positions are read and written in vertex order through the map given", "[positions]")
{
  Mesh m = test::load("head");
  const std::vector<Point> own = cgal_wm::get_positions(m);
  std::size_t i = 0;
  for (auto v : vertices(m)) CHECK(own[i++] == m.point(v));
  auto other = m.add_property_map<Mesh::Vertex_index, Point>("v:other", Point(0, 0, 0)).first;
  std::vector<Point> p;
  for (std::size_t k = 0; k < own.size(); ++k) p.emplace_back(double(k), 2. * double(k), -double(k));
  const auto np = CGAL::parameters::vertex_point_map(other);
  cgal_wm::set_positions(m, p, np);
  CHECK(cgal_wm::get_positions(m, np) == p);
  CHECK(cgal_wm::get_positions(m) == own); // the mesh's own points are untouched
  test::Polyhedron poly = test::load<test::Polyhedron>("head");
  cgal_wm::set_positions(poly, p);
  CHECK(cgal_wm::get_positions(poly) == p);
  CHECK_THROWS_AS(cgal_wm::set_positions(m, std::vector<Point>(3, Point(0, 0, 0))), cgal_wm::Mismatch_error);
  CHECK(cgal_wm::get_positions(m) == own);
}
