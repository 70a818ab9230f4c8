// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Registration (docs/algorithm.md §8): pinned results, exact copies under random similarities
// and cropped copies recovered, named parameters, bad input. The six-mesh sweeps carry [sweep].

#include "geometry_cases.h"
#include "test_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/internal/geometry.h>
#include <cgal_wm/random.h>
#include <cgal_wm/registration.h>

#include <CGAL/Polygon_mesh_processing/clip.h>

#include <algorithm>
#include <array>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <tuple>

using test::K;
using test::Mesh;
using test::Point;

namespace {

Mesh transformed(const Mesh& m, const cgal_wm::Similarity& s)
{
  Mesh out = m;
  for (auto v : vertices(out)) {
    const Point& p = out.point(v);
    const Eigen::Vector3d x = s(Eigen::Vector3d(p.x(), p.y(), p.z()));
    out.point(v) = Point(x.x(), x.y(), x.z());
  }
  return out;
}

void check_recovers_random_similarities(const std::string& name)
{
  cgal_wm::Keyed_generator g(std::uint64_t(42));
  const Mesh m = test::load(name);
  const double diag = test::diagonal(m);
  for (int trial = 0; trial < 3; ++trial) {
    const auto s = cgal_wm::random_similarity(g.next(), 20. * diag);
    const Mesh suspect = transformed(m, s);
    const auto r = cgal_wm::register_suspect(m, suspect);
    const double worst = test_geometry::worst_return_error(r.transform, suspect, s);
    INFO(name << " trial " << trial << ": scale " << s.scale << ", recovered scale " << 1. / r.transform.scale
              << ", worst vertex error " << worst / diag << " of the diagonal, residual " << r.residual);
    CHECK(worst <= 1e-6 * diag);
    CHECK(r.residual <= 1e-6);
    CHECK(r.transform.scale * s.scale == Approx(1.).epsilon(1e-6));
  }
}

} // namespace

TEST_CASE("the registration of a fixed cropped, moved copy is pinned bit for bit", "[registration][pinned]")
{
  // Reference hashes of (rotation, translation, scale, residual, iterations), recorded when
  // the closest-point searches began to visit the nearer box first (exact searches before and
  // after, but a point at equal distance from two faces may now get the other face's normal,
  // so the transform moved in its last bits: the worst vertex error is 3.2e-12 of the diagonal
  // on head, 7.6e-13 on elephant, as it was with the pins before).
  for (const auto& [name, expected] : {std::make_pair("head", std::uint64_t(0xa9388ab285e2caefULL)),
                                     std::make_pair("elephant", std::uint64_t(0x9055a12b3a4d9923ULL))}) {
    const Mesh m = test::load(name);
    const double diag = test::diagonal(m);
    const Mesh suspect = test_geometry::cropped_moved(m, diag);
    const auto r = cgal_wm::register_suspect(m, suspect);
    std::vector<double> v(r.transform.rotation.data(), r.transform.rotation.data() + 9);
    for (int i = 0; i < 3; ++i) v.push_back(r.transform.translation[i]);
    v.insert(v.end(), {r.transform.scale, r.residual, double(r.iterations)});
    // every suspect vertex comes back to where the crop left it
    const double worst = test_geometry::worst_return_error(r.transform, suspect, test_geometry::fixed_similarity(diag));
    INFO(name << ": hash 0x" << std::hex << test_geometry::hash_doubles(v) << std::dec << ", " << r.iterations
              << " iterations, residual " << r.residual << ", worst vertex error " << worst / diag);
    CHECK(test_geometry::hash_doubles(v) == expected);
    CHECK(r.residual <= 1e-6);
    CHECK(worst <= 1e-6 * diag);
  }
}

TEST_CASE("registration on several threads gives the serial result bit for bit", "[registration][threads]")
{
  // The screening, the trials and the refinement's searches split their items among the
  // threads; each item is computed alone and the results are combined in order, so neither the
  // transform nor the residual may move in any bit, whatever the thread count.
  const Mesh m = test::load("elephant");
  const double diag = test::diagonal(m);
  const Mesh suspect = test_geometry::cropped_moved(m, diag);
  auto hash = [](const cgal_wm::Registration_result& r) {
    std::vector<double> v(r.transform.rotation.data(), r.transform.rotation.data() + 9);
    for (int i = 0; i < 3; ++i) v.push_back(r.transform.translation[i]);
    v.insert(v.end(), {r.transform.scale, r.residual, double(r.iterations)});
    return test_geometry::hash_doubles(v);
  };
  const auto serial = cgal_wm::register_suspect(m, suspect);
  REQUIRE(serial.residual <= 1e-6);
  for (unsigned threads : {1u, 2u, 3u, 7u}) {
    const auto r = cgal_wm::register_suspect(m, suspect, cgal_wm::parameters::number_of_threads(threads));
    INFO(threads << " threads: residual " << r.residual << " against " << serial.residual);
    CHECK(hash(r) == hash(serial));
  }
  // and on a point set, whose registration runs the same stages
  std::vector<Point> points(suspect.points().begin(), suspect.points().end());
  const auto serial_points = cgal_wm::register_suspect_points(m, points);
  const auto threaded_points = cgal_wm::register_suspect_points(m, points, cgal_wm::parameters::number_of_threads(2u));
  CHECK(hash(threaded_points) == hash(serial_points));
}

TEST_CASE("the searches behind registration find the nearest vertex and the nearest surface point", "[registration][search]")
{
  // Nearest_point_tree (screening) and the nearer-first closest-point search (trials,
  // refinement, resampling, the surface reading) against brute force, for queries on, near and
  // far from the surface, with and without a start; the vertex set has coincident points.
  const Mesh m = test::load("elephant");
  const double diag = test::diagonal(m);
  std::vector<Eigen::Vector3d> points;
  for (auto v : m.vertices()) points.push_back(cgal_wm::internal::to_eigen(m.point(v)));
  for (std::size_t i = 0; i < 50; ++i) points.push_back(points[37 * i]); // coincident copies
  const cgal_wm::internal::Nearest_point_tree vertices(points);
  const auto tiny = std::vector<Eigen::Vector3d>(points.begin(), points.begin() + 5);
  const cgal_wm::internal::Nearest_point_tree small(tiny); // a single leaf
  auto faces_tree = std::make_unique<cgal_wm::internal::Face_tree<Mesh, Mesh::Property_map<Mesh::Vertex_index, Point>>>(
      faces(m).first, faces(m).second, m, m.points());
  cgal_wm::internal::finish_distance_tree(*faces_tree);

  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1., 1.);
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  for (int k = 0; k < 600; ++k) {
    const double reach = k % 3 == 0 ? 0. : k % 3 == 1 ? 1e-3 * diag : 2. * diag; // on, near, far
    const Eigen::Vector3d q = points[pick(rng)] + reach * Eigen::Vector3d(u(rng), u(rng), u(rng));
    double best = std::numeric_limits<double>::infinity(), best_small = best;
    for (const auto& p : points) best = std::min(best, (p - q).squaredNorm());
    for (const auto& p : tiny) best_small = std::min(best_small, (p - q).squaredNorm());
    CHECK((points[vertices.nearest(q)] - q).squaredNorm() == best);
    CHECK((points[vertices.nearest(q, pick(rng))] - q).squaredNorm() == best);
    CHECK((tiny[small.nearest(q, k % 5)] - q).squaredNorm() == best_small);

    const Point qp(q.x(), q.y(), q.z());
    double surface = std::numeric_limits<double>::infinity();
    for (auto f : m.faces()) {
      const auto h = m.halfedge(f);
      const K::Triangle_3 t(m.point(m.source(h)), m.point(m.target(h)), m.point(m.target(m.next(h))));
      surface = std::min(surface, CGAL::squared_distance(qp, t));
    }
    const auto hit = cgal_wm::internal::closest_point_and_primitive(*faces_tree, qp);
    const auto from_start = cgal_wm::internal::closest_point_and_primitive(
        *faces_tree, qp, std::make_pair(m.point(m.source(m.halfedge(*m.faces().begin()))), *m.faces().begin()));
    for (const auto& h : {hit, from_start}) {
      const double d = CGAL::squared_distance(qp, h.first);
      INFO("query " << k << ": distance " << std::sqrt(d) / diag << ", brute force " << std::sqrt(surface) / diag
                     << " of the diagonal");
      // the projection rounds the point's coordinates: equal up to that
      CHECK(std::abs(std::sqrt(d) - std::sqrt(surface)) <= 1e-12 * diag);
      // the point lies on the face reported with it
      const auto e = m.halfedge(h.second);
      const K::Triangle_3 t(m.point(m.source(e)), m.point(m.target(e)), m.point(m.target(m.next(e))));
      CHECK(CGAL::squared_distance(h.first, t) <= 1e-20 * diag * diag);
    }
  }
}

TEST_CASE("an exact copy under a random similarity is recovered to 1e-6", "[registration]")
{
  for (const std::string name : {"head", "elephant"}) check_recovers_random_similarities(name);
}

TEST_CASE("sweep: an exact copy under a random similarity is recovered to 1e-6", "[registration][sweep]")
{
  for (const std::string name : {"fandisk", "camel", "bunny00", "refined_elephant"}) check_recovers_random_similarities(name);
}

TEST_CASE("sweep: registration of a copy with a quarter cropped away stays accurate", "[registration][sweep]")
{
  cgal_wm::Keyed_generator g(std::uint64_t(7));
  for (const std::string name : {"elephant", "camel"}) {
    const Mesh m = test::load(name);
    const double diag = test::diagonal(m);
    const auto b = CGAL::Polygon_mesh_processing::bbox(m);
    Mesh cropped = m;
    // keep x below the three-quarter mark: a quarter of the bounding box removed
    const double cut = b.xmin() + 0.75 * (b.xmax() - b.xmin());
    CGAL::Polygon_mesh_processing::clip(cropped, K::Plane_3(1., 0., 0., -cut), CGAL::parameters::clip_volume(false));
    REQUIRE(cropped.number_of_faces() > 0);
    const auto s = cgal_wm::random_similarity(g.next(), 20. * diag);
    const Mesh suspect = transformed(cropped, s);
    const auto r = cgal_wm::register_suspect(m, suspect);
    // every suspect vertex lies on the original again
    const double worst = test_geometry::worst_return_error(r.transform, suspect, s);
    INFO(name << ": worst error " << worst / diag << " of the diagonal, residual " << r.residual);
    CHECK(worst <= 1e-6 * diag);
  }
}

TEST_CASE("registration reads both meshes through their point maps and takes its options as named parameters",
          "[registration]")
{
  const Mesh m = test::load("head");
  const double diag = test::diagonal(m);
  const auto s = cgal_wm::random_similarity(3, 5. * diag);
  // the suspect is the original mesh itself, seen through a map of moved points
  Mesh suspect = m;
  auto moved = suspect.add_property_map<Mesh::Vertex_index, Point>("v:moved", Point(0., 0., 0.)).first;
  for (auto v : suspect.vertices()) {
    const Point& p = suspect.point(v);
    const Eigen::Vector3d x = s(Eigen::Vector3d(p.x(), p.y(), p.z()));
    moved[v] = Point(x.x(), x.y(), x.z());
  }
  const auto r = cgal_wm::register_suspect(m, suspect, CGAL::parameters::default_values(),
                                           CGAL::parameters::vertex_point_map(moved));
  CHECK(r.transform.scale * s.scale == Approx(1.).epsilon(1e-6));
  CHECK(r.residual <= 1e-6);
  // without refinement steps the result is the best trial, short of the exact fit
  const auto coarse = cgal_wm::register_suspect(m, suspect, CGAL::parameters::number_of_iterations(0u),
                                                CGAL::parameters::vertex_point_map(moved));
  CHECK(coarse.iterations == 0);
  CHECK(coarse.residual > r.residual);
  // the original through a map too: both moved alike, the identity is the answer
  const auto same = cgal_wm::register_suspect(suspect, suspect, CGAL::parameters::vertex_point_map(moved),
                                              CGAL::parameters::vertex_point_map(moved));
  CHECK(same.residual <= 1e-9);
  CHECK(same.transform.scale == Approx(1.).epsilon(1e-9));
}

TEST_CASE("a point set is registered: the vertices in any order, a sample of the surface, a cropped sample, "
          "on Surface_mesh and Polyhedron",
          "[registration][point_set]")
{
  cgal_wm::Keyed_generator g(std::uint64_t(11));
  for (const std::string name : {"head", "elephant"}) {
    const Mesh m = test::load(name);
    const auto poly = test::load<test::Polyhedron>(name);
    const double diag = test::diagonal(m);
    std::vector<Point> cloud(m.points().begin(), m.points().end());
    std::shuffle(cloud.begin(), cloud.end(), std::mt19937(3));
    const std::vector<Point> sample = test::surface_sample(m, 3 * num_vertices(m), 5);
    std::vector<Point> cropped;
    const auto b = CGAL::Polygon_mesh_processing::bbox(m);
    for (const Point& p : sample)
      if (p.x() < b.xmin() + 0.75 * (b.xmax() - b.xmin())) cropped.push_back(p);
    for (const auto& [what, points] : {std::make_pair("vertices", cloud), std::make_pair("surface sample", sample),
                                       std::make_pair("cropped sample", cropped)}) {
      const auto s = cgal_wm::random_similarity(g.next(), 20. * diag);
      std::vector<Point> moved;
      for (const Point& p : points) {
        const Eigen::Vector3d x = s(Eigen::Vector3d(p.x(), p.y(), p.z()));
        moved.emplace_back(x.x(), x.y(), x.z());
      }
      const auto r = cgal_wm::register_suspect_points(m, moved);
      const auto back = s.inverse();
      double worst = 0.;
      for (const Point& p : moved) {
        const Eigen::Vector3d q(p.x(), p.y(), p.z());
        worst = std::max(worst, (r.transform(q) - back(q)).norm());
      }
      INFO(name << ", " << what << " (" << points.size() << " points): worst error " << worst / diag
                << " of the diagonal, residual " << r.residual);
      CHECK(worst <= 1e-6 * diag);
      CHECK(r.residual <= 1e-6);
      // the same on a Polyhedron_3 original
      const auto rp = cgal_wm::register_suspect_points(poly, moved);
      CHECK(rp.transform.scale == Approx(r.transform.scale).epsilon(1e-9));
      CHECK((rp.transform.translation - r.transform.translation).norm() <= 1e-6 * diag);
    }
  }
  const Mesh m = test::load("head");
  CHECK_THROWS_AS(cgal_wm::register_suspect_points(m, std::vector<Point>()), cgal_wm::Invalid_mesh_error);
  CHECK_THROWS_AS(cgal_wm::register_suspect_points(
                      m, std::vector<Point>{Point(0., 0., 0.), Point(std::numeric_limits<double>::infinity(), 0., 0.)}),
                  cgal_wm::Invalid_mesh_error);
}

TEST_CASE("registration refuses empty, flat-to-nothing and non-finite meshes", "[registration]")
{
  const Mesh m = test::load("head");
  Mesh empty, collapsed = m, broken = m;
  for (auto v : collapsed.vertices()) collapsed.point(v) = Point(1., 1., 1.);
  broken.point(*broken.vertices().begin()) = Point(std::numeric_limits<double>::quiet_NaN(), 0., 0.);
  CHECK_THROWS_AS(cgal_wm::register_suspect(m, empty), cgal_wm::Invalid_mesh_error);
  CHECK_THROWS_AS(cgal_wm::register_suspect(m, collapsed), cgal_wm::Invalid_mesh_error);
  CHECK_THROWS_AS(cgal_wm::register_suspect(m, broken), cgal_wm::Invalid_mesh_error);
  CHECK_THROWS_AS(cgal_wm::register_suspect(broken, m), cgal_wm::Invalid_mesh_error);
}

#include <cgal_wm/resampling.h>
#include <cgal_wm/watermark.h>

TEST_CASE("sweep: attacked copies are registered, resampled and detected", "[registration][resampling][sweep]")
{
  // The musts on the four small shared meshes, with the default options: reorder and
  // similarity keep the unattacked correlation; a quarter cropped from any side (with a
  // similarity), the paper's simplification A (half-edge collapses down to 1/8 of the
  // vertices) and a Lindstrom-Turk simplification to 1/2 are detected at 1e-6.
  for (const std::string name : {"head", "elephant", "fandisk", "camel"}) {
    const Mesh m = test::load(name);
    const double diag = test::diagonal(m);
    const cgal_wm::Watermark_embedder<K> e(m);
    const auto marked = e.embed("owner");
    Mesh copy = m;
    cgal_wm::set_positions(copy, marked.positions);
    const cgal_wm::Watermark_detector<K> det(e, marked.record);
    REQUIRE(det.detect(copy, "owner").correlation == Approx(1.));

    {
      const Mesh s = cgal_wm::reorder_vertices(copy, 5);
      const auto r = det.detect_copy(m, s, "owner");
      INFO(name << " reorder: correlation " << r.correlation << ", matched " << r.matched << ", projected "
                << r.projected);
      CHECK(r.resampled);
      // a few vertices are projected rather than matched (45 of camel's 9770; camel has no
      // coincident vertices, and the k-d tree reporting indices left that number unchanged)
      CHECK(double(r.matched) >= 0.99 * double(num_vertices(m)));
      CHECK(r.correlation >= 0.99);
      CHECK(r.erased == 0);
    }
    {
      Mesh s = copy;
      cgal_wm::apply_similarity(s, cgal_wm::random_similarity(11, 10. * diag));
      const auto r = det.detect_copy(m, s, "owner");
      INFO(name << " similarity: correlation " << r.correlation << ", residual " << r.registration_residual);
      CHECK(r.registered);
      CHECK_FALSE(r.resampled);
      CHECK(r.correlation >= 0.99);
    }
    {
      // same connectivity: registration from the vertex correspondences, unbiased by noise
      Mesh noisy = copy;
      cgal_wm::add_uniform_noise(noisy, 0.001, 3);
      Mesh s = noisy;
      const auto applied = cgal_wm::random_similarity(12, 10. * diag);
      cgal_wm::apply_similarity(s, applied);
      const auto r = det.detect_copy(m, s, "owner");
      const auto in_frame = det.detect(noisy, "owner");
      double worst = 0.;
      const auto pn = cgal_wm::get_positions(noisy);
      for (const auto& p : pn) {
        const Eigen::Vector3d x(p.x(), p.y(), p.z());
        worst = std::max(worst, (r.transform(applied(x)) - x).norm());
      }
      INFO(name << " noise 0.1% + similarity: correlation " << r.correlation << " (in frame " << in_frame.correlation
                << "), transform error " << worst / diag << " of the diagonal");
      CHECK(r.registered);
      // the registration error stays well below the marks it must preserve
      CHECK(worst <= 0.5 * marked.record.rms * diag);
      CHECK(in_frame.detected);
      CHECK(r.detected);
    }
    for (int axis = 0; axis < 3; ++axis)
      for (const bool from_max : {false, true}) {
        // Cropped vertices are erasures: with the copy left in the original's frame, every
        // bit of a marked vertex reported missing is erased, and the rest decide.
        Mesh s = copy;
        cgal_wm::crop(s, axis, 0.25, from_max);
        s.collect_garbage();
        REQUIRE(CGAL::is_valid_polygon_mesh(s));
        const auto rs = cgal_wm::resample_onto_original(m, s);
        std::vector<Point> positions(rs.positions.begin(), rs.positions.end());
        const auto r = det.detect(positions, "owner", 1e-6, &rs.missing);
        std::size_t erased_by_crop = 0;
        for (std::size_t j = 0, k = 0; j < marked.record.marked.size(); ++j)
          for (unsigned c = 0; c < marked.record.marked[j].bits; ++c, ++k)
            if (rs.missing[marked.record.marked[j].vertex]) {
              CHECK(r.extracted[k] == 0);
              ++erased_by_crop;
            }
        // and the same crop under a similarity, through the whole detection
        cgal_wm::apply_similarity(s, cgal_wm::random_similarity(20 + 2 * axis + from_max, 10. * diag));
        const auto rc = det.detect_copy(m, s, "owner");
        INFO(name << " crop axis " << axis << (from_max ? " max" : " min") << ": correlation " << r.correlation
                  << " (" << rc.correlation << " with a similarity) over " << r.bits << " bits, " << r.erased
                  << " erased, " << rs.missing_count << " vertices missing");
        CHECK(rs.missing_count > 0);
        CHECK(erased_by_crop > 0);
        CHECK(r.erased >= erased_by_crop);
        CHECK(r.detected);
        CHECK(rc.detected);
      }
    for (const auto& [keep, placement, label] :
         {std::make_tuple(0.125, cgal_wm::Simplification_placement::half_edge, "half-edge 1/8"),
          std::make_tuple(0.5, cgal_wm::Simplification_placement::lindstrom_turk, "Lindstrom-Turk 1/2")}) {
      Mesh s = cgal_wm::reorder_vertices(copy, 9);
      cgal_wm::simplify(s, keep, placement);
      s.collect_garbage();
      cgal_wm::apply_similarity(s, cgal_wm::random_similarity(31, 10. * diag));
      const auto r = det.detect_copy(m, s, "owner");
      INFO(name << " simplification " << label << " to " << num_vertices(s) << " vertices: correlation "
                << r.correlation << ", p " << r.p_value << ", matched " << r.matched << ", projected " << r.projected);
      CHECK(double(num_vertices(s)) <= 1.05 * keep * double(num_vertices(m)));
      CHECK(r.detected);
    }
  }
}

TEST_CASE("attacks keep meshes valid and do what they say", "[attacks]")
{
  const Mesh m = test::load("camel");
  const auto b = CGAL::Polygon_mesh_processing::bbox(m);
  SECTION("crop removes the faces beyond the cut, also where CGAL's clip() gives up")
  {
    Mesh s = m;
    cgal_wm::crop(s, 1, 0.25, false);
    const double cut = b.ymin() + 0.25 * (b.ymax() - b.ymin());
    CHECK(CGAL::is_valid_polygon_mesh(s));
    CHECK(s.number_of_faces() < m.number_of_faces());
    for (auto f : s.faces()) {
      double c = 0.;
      for (auto v : CGAL::vertices_around_face(s.halfedge(f), s)) c += s.point(v).y() / 3.;
      CHECK(c >= cut);
    }
    CHECK_THROWS_AS(cgal_wm::crop(s, 3, 0.25, false), cgal_wm::Error);
  }
  SECTION("half-edge simplification keeps a subset of the vertices in place")
  {
    Mesh s = m;
    cgal_wm::simplify(s, 0.125);
    s.collect_garbage();
    CHECK(double(s.number_of_vertices()) <= 1.05 * double(m.number_of_vertices()) / 8.);
    CHECK(CGAL::is_valid_polygon_mesh(s));
    std::set<std::array<double, 3>> input;
    for (auto v : m.vertices()) input.insert({{m.point(v).x(), m.point(v).y(), m.point(v).z()}});
    std::size_t kept = 0;
    for (auto v : s.vertices()) kept += input.count({{s.point(v).x(), s.point(v).y(), s.point(v).z()}});
    CHECK(kept == s.number_of_vertices());
    CHECK_THROWS_AS(cgal_wm::simplify(s, 0.), cgal_wm::Error);
  }
  SECTION("uniform Laplacian smoothing fixes a plane and shrinks a closed surface")
  {
    Mesh s = m;
    cgal_wm::laplacian_smooth(s, 0.5, 10);
    const auto a = CGAL::Polygon_mesh_processing::bbox(s);
    CHECK(a.xmax() - a.xmin() < b.xmax() - b.xmin());
    Mesh copy = m;
    cgal_wm::laplacian_smooth(copy, 0.5, 0);
    CHECK(test::max_distance(cgal_wm::get_positions(copy), cgal_wm::get_positions(m)) == 0.);
    // a flat regular grid with its border held by symmetry is a fixed point: use the flat
    // interior of a subdivided square (all neighbours average to the vertex itself)
    Mesh grid;
    test_geometry::add_grid(grid, 6, 0., 0.);
    cgal_wm::laplacian_smooth(grid, 0.3, 5);
    for (auto v : grid.vertices()) CHECK(grid.point(v).z() == 0.);
    CHECK_THROWS_AS(cgal_wm::laplacian_smooth(grid, 1.5, 1), cgal_wm::Error);
  }
}
