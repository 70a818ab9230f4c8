// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Suspects from any triangle soup (suspect_io.h): every repair on soups built for it, files,
// and a marked copy made non-manifold that is still detected.

#include "test_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/suspect_io.h>
#include <cgal_wm/watermark.h>

#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>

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

TEST_CASE("a file with no usable triangle is read as a point set when asked, refused otherwise", "[suspect_io][point_set]")
{
  const std::string off = "suspect_points_test.off", ply = "suspect_points_test.ply", flat = "suspect_points_flat.off";
  {
    std::ofstream f(off);
    f << "OFF\n5 0 0\n0 0 0\n1 0 0\n0 1 0\n1 0 0\n0 0 1\n"; // one point twice
    std::ofstream g(ply);
    g << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
         "end_header\n0 0 0\n1 2 3\n4 5 6\n";
    std::ofstream h(flat);
    h << "OFF\n4 2 0\n0 0 0\n1 0 0\n2 0 0\n0 1 0\n3 0 1 2\n3 0 0 3\n"; // a collinear and a repeated-corner face
  }
  Mesh m;
  std::vector<Point> points;
  auto r = cgal_wm::read_suspect(off, m, points);
  CHECK(r.point_set);
  CHECK(r.merged_points == 1);
  CHECK(r.vertices == 4);
  CHECK(points.size() == 4);
  CHECK(num_vertices(m) == 0);
  r = cgal_wm::read_suspect(ply, m, points, cgal_wm::Suspect_reading::keep_valid_mesh);
  CHECK(r.point_set);
  CHECK_FALSE(r.kept_as_mesh);
  REQUIRE(points.size() == 3);
  CHECK(points[2] == Point(4, 5, 6));
  r = cgal_wm::read_suspect(flat, m, points);
  CHECK(r.point_set);
  CHECK(r.degenerate_triangles + r.invalid_polygons == 2);
  CHECK(points.size() == 4);
  // an XYZ file: one point a line, further columns ignored, comments and blank lines skipped
  const std::string xyz = "suspect_points_test.xyz";
  {
    std::ofstream f(xyz);
    f << "# x y z nx ny nz\n0 0 0 0 0 1\n\n1 0 0 0 0 1\n  0 1 0\n0 0 1e308\n";
  }
  r = cgal_wm::read_suspect(xyz, m, points);
  CHECK(r.point_set);
  CHECK(r.input_points == 4);
  REQUIRE(points.size() == 4);
  CHECK(points[3] == Point(0, 0, 1e308));
  CHECK_THROWS_WITH(cgal_wm::read_suspect(xyz, m), Catch::Contains("holds no triangle"));
  {
    std::ofstream f(xyz);
    f << "0 0 0\n1 0\n";
  }
  CHECK_THROWS_WITH(cgal_wm::read_suspect(xyz, m, points), Catch::Contains("line 2 is not a point"));
  CHECK_THROWS_AS(cgal_wm::read_suspect("no_such_cloud.xyz", m, points), cgal_wm::Io_error);
  std::remove(xyz.c_str());
  // a mesh file is read as a mesh, and the point set is left empty
  const std::string mesh_path = std::string(CGAL_WM_TEST_DATA_DIR) + "/head.off";
  r = cgal_wm::read_suspect(mesh_path, m, points);
  CHECK_FALSE(r.point_set);
  CHECK(points.empty());
  CHECK(num_faces(m) > 0);
  // without a point-set output such files stay refused, and no point at all is refused either way
  CHECK_THROWS_WITH(cgal_wm::read_suspect(off, m), Catch::Contains("no usable triangle"));
  {
    std::ofstream f(off);
    f << "OFF\n0 0 0\n";
  }
  CHECK_THROWS_WITH(cgal_wm::read_suspect(off, m, points), Catch::Contains("no finite point"));
  std::remove(off.c_str());
  std::remove(ply.c_str());
  std::remove(flat.c_str());
}

namespace {

// 64 bits at a vertex RMS of 1.3e-4: about 1e-4 of the diagonal in surface RMS.
cgal_wm::Embedding_options point_set_budget()
{
  cgal_wm::Embedding_options opt;
  opt.bits = 64;
  opt.target_rms = 1.3e-4;
  return opt;
}

std::vector<Point> moved(const std::vector<Point>& points, const cgal_wm::Similarity& s)
{
  std::vector<Point> out;
  for (const Point& p : points) {
    const Eigen::Vector3d x = s(Eigen::Vector3d(p.x(), p.y(), p.z()));
    out.emplace_back(x.x(), x.y(), x.z());
  }
  return out;
}

} // namespace

TEST_CASE("a marked copy given as a point set is detected at a surface RMS of 1e-4, an unmarked one is not, "
          "on Surface_mesh and Polyhedron",
          "[suspect_io][point_set][watermark]")
{
  const Mesh m = test::load("head");
  const cgal_wm::Watermark_embedder<test::K> e(m, point_set_budget());
  const auto marked = e.embed("owner");
  const Mesh marked_mesh = test::with_positions(m, marked.positions);
  const cgal_wm::Watermark_detector<test::K> det(e, marked.record);
  const double diag = marked.record.diagonal;
  const auto s = cgal_wm::random_similarity(17, 10. * diag);
  std::vector<Point> cloud = marked.positions;
  std::shuffle(cloud.begin(), cloud.end(), std::mt19937(9));

  SECTION("the marked copy's vertices, shuffled and moved: read as the copy itself")
  {
    const auto d = det.detect_point_set(moved(cloud, s), "owner");
    INFO("p " << d.p_value << ", sign p " << d.sign_p_value << ", informed p " << d.informed_p_value << ", matched "
              << d.matched);
    CHECK(d.registered);
    CHECK(d.resampled);
    CHECK(d.matched == num_vertices(m));
    CHECK(d.erased == 0);
    CHECK(d.correlation == 1.);
    CHECK(d.detected);
    CHECK(d.informed_p_value >= std::min(1., 2. * d.surface_p_value)); // the union bound of the readings
    CHECK(d.p_value == cgal_wm::combined_p_value(d.sign_p_value, d.informed_p_value));
    CHECK_FALSE(det.detect_point_set(moved(cloud, s), "someone else").detected);
    // half of them: the other half's bits are erased, the rest still decide
    const std::vector<Point> half(cloud.begin(), cloud.begin() + std::ptrdiff_t(cloud.size() / 2));
    const auto dh = det.detect_point_set(half, "owner");
    INFO("half: p " << dh.p_value << ", erased " << dh.erased);
    CHECK(dh.missing >= num_vertices(m) / 2 - 1);
    CHECK(dh.detected);
  }

  SECTION("points drawn anywhere on the marked surface: the surface reading decides")
  {
    const auto sample = moved(test::surface_sample(marked_mesh, 3 * num_vertices(m), 21), s);
    const auto d = det.detect_point_set(sample, "owner");
    INFO("p " << d.p_value << ", sign p " << d.sign_p_value << ", surface p " << d.surface_p_value << ", filter "
              << d.informed_filter);
    CHECK(d.informed_filter == "surface");
    CHECK(d.detected);
    CHECK_FALSE(det.detect_point_set(sample, "someone else").detected);
    // the one-shot function, on Surface_mesh and on a Polyhedron_3 original
    const auto once = cgal_wm::detect_watermark_in_point_set(m, sample, marked.record, "owner");
    CHECK(once.p_value == d.p_value);
    const auto poly = test::load<test::Polyhedron>("head");
    const auto on_poly = cgal_wm::detect_watermark_in_point_set(poly, sample, marked.record, "owner");
    CHECK(on_poly.detected);
    CHECK(on_poly.p_value == Approx(d.p_value).epsilon(1e-6));
  }

  SECTION("unmarked point sets, and resampling switched off")
  {
    std::vector<Point> plain(m.points().begin(), m.points().end());
    for (const auto& points : {moved(plain, s), moved(test::surface_sample(m, 3 * num_vertices(m), 23), s)}) {
      const auto d = det.detect_point_set(points, "owner");
      INFO("p " << d.p_value);
      CHECK_FALSE(d.detected);
      CHECK(d.p_value > 1e-3);
    }
    cgal_wm::Copy_detection_options o;
    o.resampling = false;
    CHECK_THROWS_AS(det.detect_point_set(cloud, "owner", 1e-6, o), cgal_wm::Mismatch_error);
    CHECK_THROWS_AS(det.detect_point_set(std::vector<Point>(), "owner"), cgal_wm::Invalid_mesh_error);
  }

  SECTION("the readings of point sets keep their promise (1,000 keys each)")
  {
    // what detect_point_set() decides on, read once per point set: the matched positions and
    // the points on the surface; a key the points do not carry has fair signs
    const cgal_wm::Informed_reference<test::K> ref(e.pyramid(), marked.record);
    std::vector<std::pair<std::string, std::vector<Point>>> sets;
    sets.emplace_back("unmarked surface sample", moved(test::surface_sample(m, 3 * num_vertices(m), 29), s));
    sets.emplace_back("unmarked vertices, noise 0.2%", [&] {
      Mesh c = m;
      cgal_wm::add_uniform_noise(c, 0.002, 31);
      return std::vector<Point>(c.points().begin(), c.points().end());
    }());
    sets.emplace_back("marked surface sample, other keys", test::surface_sample(marked_mesh, 3 * num_vertices(m), 37));
    for (const auto& [name, points] : sets) {
      const auto a = cgal_wm::align_points(e.pyramid(), m, points);
      const auto matched = cgal_wm::observe_informed(ref, a.positions, &a.missing);
      const auto surface = cgal_wm::observe_on_surface(ref, a.suspect_points);
      std::size_t low = 0;
      double smallest = 1.;
      cgal_wm::Keyed_generator g(std::uint64_t(2039));
      const cgal_wm::Rademacher_tail matched_null(matched.y), surface_null(surface.y);
      for (int t = 0; t < 1000; ++t) {
        const std::string key = "random key " + std::to_string(g.next());
        const double pv =
            std::min(1., 2. * std::min(cgal_wm::decide_informed(marked.record, matched, matched_null, key).p_value,
                                       cgal_wm::decide_informed(marked.record, surface, surface_null, key).p_value));
        low += pv <= 0.01;
        smallest = std::min(smallest, pv);
      }
      INFO(name << ": rate of p <= 0.01 " << double(low) / 1000. << ", smallest p " << smallest);
      CHECK(double(low) / 1000. <= 0.02);
      CHECK(smallest > 1e-6);
    }
  }
}
