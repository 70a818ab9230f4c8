// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// pyramid_levels.h: multiresolution filtering and enhancement over a range of levels
// (docs/algorithm.md section 3), and the meshes of the levels.

#include "test_util.h"

#include <cgal_wm/pyramid_levels.h>

#include <CGAL/boost/graph/helpers.h>

#include <map>

using test::K;
using test::Mesh;

namespace {

// High-frequency energy: sum of squared residuals p - R p of the relaxation operator, with
// weights fixed from the reference mesh's geometry.
double roughness(const Mesh& m, const Mesh& reference)
{
  double r = 0.;
  for (auto v : vertices(m)) {
    K::Vector_3 acc = m.point(v) - CGAL::ORIGIN;
    for (const auto& [u, w] : cgal_wm::relaxation_weights(v, reference)) acc = acc - w * (m.point(u) - CGAL::ORIGIN);
    r += acc.squared_length();
  }
  return r;
}

} // namespace

TEST_CASE("multiresolution filtering and enhancement", "[pyramid_levels]")
{
  const Mesh m = test::load("elephant");
  const auto pyr = cgal_wm::build_pyramid(m, 400);
  const auto& X = pyr.original_positions();
  const std::size_t N = pyr.fine_vertex_count(), n0 = pyr.coarse_vertex_count();
  // factor 1 is the identity
  CHECK(test::max_distance(cgal_wm::scale_details(pyr, X, 1., n0, N), X) <= 1e-9 * test::diagonal(m));
  Mesh filtered = m, enhanced = m;
  cgal_wm::set_positions(filtered, cgal_wm::scale_details(pyr, X, 0., n0, N));
  cgal_wm::set_positions(enhanced, cgal_wm::scale_details(pyr, X, 2., n0, N));
  const double r = roughness(m, m), rf = roughness(filtered, m), re = roughness(enhanced, m);
  INFO("roughness: original " << r << ", filtered " << rf << ", enhanced " << re);
  CHECK(rf < r);
  CHECK(re > r);
  // a range that excludes the finest levels leaves the vertices present at its top untouched
  // in their coarse-level values, and changes the mesh less than the full range does
  const auto partial = cgal_wm::scale_details(pyr, X, 0., n0, 1000);
  CHECK(test::max_distance(partial, X) > 0.);
  CHECK_THROWS_AS(cgal_wm::scale_details(pyr, X, 0., 10, N), cgal_wm::Mismatch_error);
}

TEST_CASE("levels can be extracted as meshes", "[pyramid_levels]")
{
  for (const std::string name : {"head", "elephant"}) {
    const Mesh m = test::load(name);
    const auto pyr = cgal_wm::build_pyramid(m, 200);
    const int euler = int(m.number_of_vertices()) - int(m.number_of_edges()) + int(m.number_of_faces());
    for (std::size_t level : {std::size_t(200), std::size_t(700), std::size_t(m.number_of_vertices())}) {
      const auto a = pyr.analyze(pyr.original_positions(), level);
      Mesh lm;
      const auto ids = cgal_wm::extract_level_mesh(pyr, a, lm);
      INFO(name << " level " << level);
      CHECK(lm.number_of_vertices() == level);
      CHECK(ids.size() == level);
      CHECK(CGAL::is_valid_polygon_mesh(lm));
      CHECK(CGAL::is_triangle_mesh(lm));
      CHECK(CGAL::is_closed(lm) == CGAL::is_closed(m));
      CHECK(int(lm.number_of_vertices()) - int(lm.number_of_edges()) + int(lm.number_of_faces()) == euler);
      std::size_t i = 0;
      for (auto v : vertices(lm)) CHECK(lm.point(v) == a.positions[ids[i++]]);
    }
  }
  // border vertices only ever collapse along the border: the coarse border keeps its place
  const Mesh head = test::load("head");
  const auto pyr = cgal_wm::build_pyramid(head, 200);
  Mesh coarse;
  const auto ids = cgal_wm::extract_level_mesh(pyr, pyr.original_analysis(), coarse);
  std::map<std::size_t, bool> fine_border;
  for (auto v : vertices(head)) fine_border[v.idx()] = bool(CGAL::is_border(v, head));
  std::size_t i = 0;
  for (auto v : vertices(coarse)) {
    if (CGAL::is_border(v, coarse)) CHECK(fine_border[ids[i]]);
    ++i;
  }
}
