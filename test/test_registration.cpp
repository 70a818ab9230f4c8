// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Registration (docs/algorithm.md §8): exact copies under random similarities are recovered.

#include "test_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/random.h>
#include <cgal_wm/registration.h>

#include <CGAL/Polygon_mesh_processing/clip.h>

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

} // namespace

TEST_CASE("an exact copy under a random similarity is recovered to 1e-6", "[registration]")
{
  cgal_wm::Keyed_generator g(std::uint64_t(42));
  for (const std::string name : {"head", "elephant", "fandisk", "camel"}) {
    const Mesh m = test::load(name);
    const double diag = test::diagonal(m);
    for (int trial = 0; trial < 3; ++trial) {
      const auto s = cgal_wm::random_similarity(g.next(), 20. * diag);
      const Mesh suspect = transformed(m, s);
      const auto r = cgal_wm::register_suspect(m, suspect);
      double worst = 0.;
      for (auto v : vertices(m)) {
        const Point& q = suspect.point(v);
        const Eigen::Vector3d back = r.transform(Eigen::Vector3d(q.x(), q.y(), q.z()));
        const Point& p = m.point(v);
        worst = std::max(worst, (back - Eigen::Vector3d(p.x(), p.y(), p.z())).norm());
      }
      INFO(name << " trial " << trial << ": scale " << s.scale << ", recovered scale " << 1. / r.transform.scale
                << ", worst vertex error " << worst / diag << " of the diagonal, residual " << r.residual);
      CHECK(worst <= 1e-6 * diag);
      CHECK(r.residual <= 1e-6);
      CHECK(r.transform.scale * s.scale == Approx(1.).epsilon(1e-6));
    }
  }
}

TEST_CASE("registration of a copy with a quarter cropped away stays accurate", "[registration]")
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
    double worst = 0.;
    for (auto v : vertices(suspect)) {
      const Point& q = suspect.point(v);
      const Eigen::Vector3d back = r.transform(Eigen::Vector3d(q.x(), q.y(), q.z()));
      const Eigen::Vector3d expected = s.inverse()(Eigen::Vector3d(q.x(), q.y(), q.z()));
      worst = std::max(worst, (back - expected).norm());
    }
    INFO(name << ": worst error " << worst / diag << " of the diagonal, residual " << r.residual);
    CHECK(worst <= 1e-6 * diag);
  }
}

#include <cgal_wm/attacks.h>
#include <cgal_wm/watermark.h>

TEST_CASE("attacked copies are registered, resampled and detected", "[registration][resampling]")
{
  for (const std::string name : {"elephant", "head"}) {
    const Mesh m = test::load(name);
    const cgal_wm::Watermark_embedder<K> e(m);
    const auto marked = e.embed("owner");
    Mesh copy = m;
    cgal_wm::set_positions(copy, marked.positions);
    const cgal_wm::Watermark_detector<K> det(e, marked.record);

    SECTION(name + ": vertex reorder only")
    {
      const Mesh s = cgal_wm::reorder_vertices(copy, 5);
      const auto r = det.detect_copy(m, s, "owner");
      INFO("correlation " << r.correlation << ", matched " << r.matched << ", projected " << r.projected);
      CHECK(r.resampled);
      CHECK(r.correlation >= 0.99);
      CHECK(r.erased == 0);
    }
    SECTION(name + ": similarity only")
    {
      Mesh s = copy;
      cgal_wm::apply_similarity(s, cgal_wm::random_similarity(11, 10. * test::diagonal(m)));
      const auto r = det.detect_copy(m, s, "owner");
      INFO("correlation " << r.correlation << ", residual " << r.registration_residual);
      CHECK(r.registered);
      CHECK(r.correlation >= 0.99);
      CHECK(r.detected);
    }
    SECTION(name + ": a quarter cropped away (in the original's frame)")
    {
      // Cropped vertices are erasures, not wrong bits. (Crops combined with a similarity, and
      // simplification to 1/8, are not detected reliably yet: see the resampling notes.)
      Mesh s = copy;
      cgal_wm::crop(s, 0, 0.25, true);
      const auto r = det.detect_copy(m, s, "owner");
      INFO("correlation " << r.correlation << " over " << r.bits << " bits, " << r.erased << " erased, p " << r.p_value
                          << ", missing vertices " << r.missing << ", projected " << r.projected);
      CHECK(r.resampled);
      CHECK(r.missing > 0);
      CHECK(r.erased > 0);
      if (name == "elephant") CHECK(r.detected);
    }
  }
}
