// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Suspects from any triangle soup (suspect_io.h): every repair on soups built for it, files,
// and a marked copy made non-manifold that is still detected.

#include "test_util.h"

#include <cgal_wm/suspect_io.h>
#include <cgal_wm/watermark.h>

#include <CGAL/boost/graph/helpers.h>

#include <cstdio>
#include <fstream>
#include <limits>

using test::Mesh;
using test::Point;
using Soup = std::vector<std::vector<std::size_t>>;

namespace {

// A unit cube as 6 quads (outward), its corners at offset (d, 0, 0).
void add_cube(std::vector<Point>& pts, Soup& polys, double d = 0.)
{
  const std::size_t b = pts.size();
  for (int i = 0; i < 8; ++i) pts.emplace_back(d + (i & 1), (i >> 1) & 1, (i >> 2) & 1);
  for (const auto& q : Soup{{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}) {
    polys.push_back({});
    for (std::size_t v : q) polys.back().push_back(b + v);
  }
}

// A tetrahedron (outward triangles) whose first corner is `apex`.
void add_tetrahedron(std::vector<Point>& pts, Soup& polys, const Point& apex)
{
  const std::size_t b = pts.size();
  pts.push_back(apex);
  pts.emplace_back(apex.x() + 1, apex.y(), apex.z());
  pts.emplace_back(apex.x(), apex.y() + 1, apex.z());
  pts.emplace_back(apex.x(), apex.y(), apex.z() + 1);
  for (const auto& t : Soup{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}) polys.push_back({b + t[0], b + t[1], b + t[2]});
}

cgal_wm::Suspect_repair_report repaired(const std::vector<Point>& pts, const Soup& polys, Mesh& m)
{
  const auto r = cgal_wm::suspect_from_soup(pts, polys, m);
  REQUIRE(CGAL::is_valid_polygon_mesh(m));
  REQUIRE(CGAL::is_triangle_mesh(m));
  CHECK(r.vertices == num_vertices(m));
  CHECK(r.faces == num_faces(m));
  return r;
}

} // namespace

TEST_CASE("suspect soups: quads, duplicates, unused and non-finite points, degenerate triangles", "[suspect_io]")
{
  std::vector<Point> pts;
  Soup polys;
  Mesh m;
  add_cube(pts, polys);
  auto r = repaired(pts, polys, m);
  CHECK(r.triangulated_polygons == 6);
  CHECK(num_faces(m) == 12);
  CHECK(CGAL::is_closed(m));
  CHECK(r.components == 1);
  CHECK_FALSE(r.duplicated_points);

  // a tetrahedron with one face twice and once reversed, three unused points, a NaN point
  // used by an extra triangle, a collinear triangle and one with an index out of range
  pts.clear();
  polys.clear();
  add_tetrahedron(pts, polys, Point(0, 0, 0));
  polys.push_back(polys[1]);
  polys.push_back({polys[1][2], polys[1][1], polys[1][0]});
  pts.emplace_back(5, 5, 5);
  pts.emplace_back(6, 5, 5);
  pts.emplace_back(0, 0, 0); // a duplicate of the apex, unused
  pts.emplace_back(std::numeric_limits<double>::quiet_NaN(), 0., 0.);
  polys.push_back({0, 1, pts.size() - 1});
  pts.emplace_back(0.5, 0., 0.); // on the edge 0-1
  polys.push_back({0, 1, pts.size() - 1});
  polys.push_back({0, 1, 99});
  r = repaired(pts, polys, m);
  CHECK(r.non_finite_points == 1);
  CHECK(r.invalid_polygons == 2);
  CHECK(r.duplicate_triangles == 2);
  CHECK(r.degenerate_triangles == 1);
  CHECK(r.merged_points == 1);
  CHECK(r.isolated_points == 3); // (5,5,5), (6,5,5), the point on the edge
  CHECK(num_vertices(m) == 4);
  CHECK(num_faces(m) == 4);
  CHECK(CGAL::is_closed(m));
  CHECK(r.repaired());

  // nothing usable
  CHECK_THROWS_AS(cgal_wm::suspect_from_soup(std::vector<Point>{Point(0, 0, 0), Point(1, 0, 0), Point(2, 0, 0)},
                                             Soup{{0, 1, 2}}, m),
                  cgal_wm::Invalid_mesh_error);
}

TEST_CASE("suspect soups: non-manifold edges and vertices, inconsistent orientation, two components", "[suspect_io]")
{
  std::vector<Point> pts{Point(0, 0, 0), Point(1, 0, 0), Point(0, 1, 0), Point(0, -1, 0), Point(0, 0, 1)};
  Soup polys{{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}; // three triangles on edge 0-1, one turned the other way
  Mesh m;
  auto r = repaired(pts, polys, m);
  CHECK(num_faces(m) == 3);
  CHECK(r.duplicated_points >= 2);

  // two tetrahedra touching at one vertex, and a cube elsewhere
  pts.clear();
  polys.clear();
  add_tetrahedron(pts, polys, Point(0, 0, 0));
  const std::size_t b = pts.size();
  pts.emplace_back(-1, 0, 0);
  pts.emplace_back(0, -1, 0);
  pts.emplace_back(0, 0, -1);
  for (const auto& t : Soup{{0, b, b + 1}, {0, b + 2, b}, {0, b + 1, b + 2}, {b, b + 2, b + 1}}) polys.push_back(t);
  add_cube(pts, polys, 10.);
  r = repaired(pts, polys, m);
  CHECK(r.components == 3);
  CHECK(r.duplicated_points == 1);
  CHECK(num_vertices(m) == 7 + 1 + 8);
  CHECK(num_faces(m) == 8 + 12);
  CHECK(CGAL::is_closed(m));
}

TEST_CASE("suspect files: OFF and OBJ soups are read and repaired, bad files are clear errors", "[suspect_io]")
{
  const std::string off = "suspect_soup_test.off", obj = "suspect_soup_test.obj", bad = "suspect_soup_test_bad.off";
  {
    std::ofstream f(off);
    f << "OFF\n9 4 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n0 -1 0\n7 7 7\n0 0 0\n1 0 0\n"
         "4 0 1 2 3\n3 0 1 4\n3 1 0 5\n3 7 8 4\n"; // a quad, three triangles on edge 0-1 (two via duplicate points)
    std::ofstream g(obj);
    g << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\nf 1 2 3 4\n";
    std::ofstream h(bad);
    h << "OFF\n3 1 0\n0 0\n";
  }
  Mesh m;
  auto r = cgal_wm::read_suspect(off, m);
  CHECK(CGAL::is_valid_polygon_mesh(m));
  CHECK(r.triangulated_polygons == 1);
  CHECK(r.merged_points == 2);
  CHECK(r.isolated_points == 1);
  CHECK(num_faces(m) == 2 + 2); // the quad's two triangles; one of the two equal triangles 0 1 4
  CHECK(r.duplicate_triangles == 1);
  r = cgal_wm::read_suspect(obj, m);
  CHECK(num_faces(m) == 2);
  CHECK(r.duplicate_triangles == 2); // equal quads triangulate alike
  CHECK_THROWS_AS(cgal_wm::read_suspect("no_such_suspect.off", m), cgal_wm::Io_error);
  CHECK_THROWS_AS(cgal_wm::read_suspect(bad, m), cgal_wm::Invalid_mesh_error);
  // the reader's size checks apply to suspects too: this face asks for 8e13 bytes
  {
    std::ofstream h(bad);
    h << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n9999999999999 0 1 2\n";
  }
  CHECK_THROWS_WITH(cgal_wm::read_suspect(bad, m), Catch::Contains("a face of 9999999999999 vertices"));
  CHECK_THROWS_WITH(cgal_wm::read_suspect(bad, m, cgal_wm::Suspect_reading::keep_valid_mesh),
                    Catch::Contains("a face of 9999999999999 vertices"));
  // keep_valid_mesh repairs what is not a valid triangle mesh exactly as the default does
  r = cgal_wm::read_suspect(off, m, cgal_wm::Suspect_reading::keep_valid_mesh);
  CHECK_FALSE(r.kept_as_mesh);
  CHECK(r.merged_points == 2);
  CHECK(num_faces(m) == 4);
  std::remove(off.c_str());
  std::remove(obj.c_str());
  std::remove(bad.c_str());
}

TEST_CASE("keep_valid_mesh builds a valid mesh as read_triangle_mesh() does, duplicate points kept",
          "[suspect_io][io]")
{
  // two triangles on the four corners of a square, one corner written twice (a seam): a valid
  // mesh with a boundary; the default reading merges the two copies, keep_valid_mesh does not
  const std::string path = "suspect_valid_seam.off";
  {
    std::ofstream f(path);
    f << "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n1 1 0\n3 0 1 2\n3 0 4 3\n";
  }
  Mesh kept, read, repaired;
  const auto r = cgal_wm::read_suspect(path, kept, cgal_wm::Suspect_reading::keep_valid_mesh);
  cgal_wm::read_triangle_mesh(path, read);
  CHECK(r.kept_as_mesh);
  CHECK(r.vertices == 5);
  CHECK(r.faces == 2);
  REQUIRE(num_vertices(kept) == num_vertices(read));
  REQUIRE(num_faces(kept) == num_faces(read));
  auto vr = vertices(read).first;
  for (auto v : vertices(kept)) CHECK(kept.point(v) == read.point(*vr++));
  auto fr = faces(read).first;
  for (auto f : faces(kept)) {
    auto hr = halfedge(*fr++, read);
    for (auto h : CGAL::halfedges_around_face(halfedge(f, kept), kept)) {
      CHECK(std::size_t(target(h, kept)) == std::size_t(target(hr, read)));
      hr = next(hr, read);
    }
  }
  const auto d = cgal_wm::read_suspect(path, repaired);
  CHECK_FALSE(d.kept_as_mesh);
  CHECK(d.merged_points == 1);
  CHECK(num_vertices(repaired) == 4);
  std::remove(path.c_str());
}

TEST_CASE("a marked copy made non-manifold is read and detected", "[suspect_io][watermark]")
{
  const Mesh m = test::load("head");
  const cgal_wm::Watermark_embedder<test::K> e(m);
  const auto marked = e.embed("owner");
  std::vector<Point> pts(marked.positions);
  Soup polys;
  for (const auto& f : e.pyramid().fine_faces()) polys.push_back({f[0], f[1], f[2]});
  // a flap on an edge (non-manifold edge), every tenth face twice, a few stray points
  const auto& f0 = e.pyramid().fine_faces()[0];
  pts.push_back(Point(pts[f0[0]].x() + 0.01, pts[f0[0]].y() - 0.02, pts[f0[0]].z() + 0.03));
  polys.push_back({f0[0], f0[1], pts.size() - 1});
  for (std::size_t i = 0; i < e.pyramid().fine_faces().size(); i += 10) polys.push_back(polys[i]);
  for (int i = 0; i < 5; ++i) pts.emplace_back(i, 2. * i, 3.);
  Mesh suspect;
  const auto r = cgal_wm::suspect_from_soup(pts, polys, suspect);
  CHECK(r.duplicate_triangles == (e.pyramid().fine_faces().size() + 9) / 10);
  CHECK(r.isolated_points == 5);
  CHECK(r.duplicated_points >= 1);
  const cgal_wm::Watermark_detector<test::K> det(m, marked.record);
  const auto d = det.detect_copy(m, suspect, "owner");
  INFO("correlation " << d.correlation << ", matched " << d.matched);
  CHECK(d.resampled);
  CHECK(d.detected);
}
