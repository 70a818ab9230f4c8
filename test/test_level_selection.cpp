// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// level_selection.h: the level ladder, the analysed level, the marked vertices, weak responders.

#include "test_util.h"

#include <cgal_wm/level_selection.h>
#include <cgal_wm/pyramid_levels.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

using test::K;
using test::Mesh;

TEST_CASE("the level ladder runs from N/4 down by 0.8 to N/64, at least 16 vertices", "[level_selection]")
{
  const auto l = cgal_wm::watermark_level_ladder(6400);
  CHECK(l.pyramid_vertices == 100);
  // 1600, 1280, 1024, 819, ..., 137, 109: 1600 * 0.8^12 = 110 is the last rung above 100
  REQUIRE(l.levels.size() == 13);
  CHECK(l.levels.front() == 1600);
  CHECK(l.levels[1] == 1280);
  CHECK(l.levels[2] == 1024);
  for (std::size_t i = 1; i < l.levels.size(); ++i) CHECK(l.levels[i] < l.levels[i - 1]);
  CHECK(l.levels.back() >= 100);
  CHECK(std::size_t(double(l.levels.back()) * 0.8) < 100);
  // a small mesh: the bottom is 16 vertices, not N/64
  const auto s = cgal_wm::watermark_level_ladder(100);
  CHECK(s.pyramid_vertices == 16);
  CHECK(s.levels == std::vector<std::size_t>{25, 20, 16});
  // a fixed level is the only rung, and the pyramid stops there
  const auto f = cgal_wm::watermark_level_ladder(6400, 500);
  CHECK(f.levels == std::vector<std::size_t>{500});
  CHECK(f.pyramid_vertices == 500);
  CHECK_THROWS_AS(cgal_wm::watermark_level_ladder(6400, 6400), cgal_wm::Invalid_mesh_error);
  CHECK_THROWS_AS(cgal_wm::watermark_level_ladder(6400, 3), cgal_wm::Invalid_mesh_error);
}

TEST_CASE("a level's rings and shortest edges are those of its level mesh", "[level_selection]")
{
  for (const std::string name : {"head", "elephant"}) {
    const Mesh m = test::load(name);
    const auto pyr = cgal_wm::build_pyramid(m, 200);
    for (std::size_t n : {std::size_t(200), std::size_t(600), std::size_t(m.number_of_vertices())}) {
      INFO(name << " level " << n);
      const cgal_wm::Watermark_level<K> level(pyr, n);
      // the level mesh, built apart: its vertex i is fine vertex ids[i]
      Mesh lm;
      const auto ids = cgal_wm::extract_level_mesh(pyr, pyr.analyze(pyr.original_positions(), n), lm);
      std::vector<char> present(pyr.fine_vertex_count(), 0);
      std::size_t mismatched = 0, edges = 0;
      for (auto v : vertices(lm)) {
        const auto fv = ids[v.idx()];
        present[fv] = 1;
        std::vector<cgal_wm::internal::Index> ring;
        double shortest = std::numeric_limits<double>::infinity();
        for (auto u : CGAL::vertices_around_target(lm.halfedge(v), lm)) {
          ring.push_back(cgal_wm::internal::Index(ids[u.idx()]));
          shortest = std::min(shortest, std::sqrt(CGAL::squared_distance(lm.point(v), lm.point(u))));
        }
        std::sort(ring.begin(), ring.end());
        const auto r = level.ring(cgal_wm::internal::Index(fv));
        edges += r.size();
        if (!std::equal(r.begin(), r.end(), ring.begin(), ring.end())) ++mismatched;
        CHECK(level.min_edge(cgal_wm::internal::Index(fv)) == shortest);
      }
      CHECK(mismatched == 0);
      CHECK(edges == 2 * lm.number_of_edges());
      for (std::size_t v = 0; v < present.size(); ++v)
        if (!present[v]) {
          CHECK(level.ring(cgal_wm::internal::Index(v)).empty());
          CHECK(level.row(cgal_wm::internal::Index(v)) == -1);
        }
    }
  }
}

TEST_CASE("marked vertices pass the threshold, are never neighbours and follow the key", "[level_selection]")
{
  const Mesh m = test::load("elephant");
  const auto pyr = cgal_wm::build_pyramid(m, 200);
  const cgal_wm::Watermark_level<K> level(pyr, 600);
  CHECK(level.vertex_count() == 600);
  CHECK(level.present().size() == 600);
  const double T = 0.02 * test::diagonal(m);
  const auto a = cgal_wm::select_marked_vertices(level, "alpha", 250, T);
  const auto a2 = cgal_wm::select_marked_vertices(level, "alpha", 250, T);
  const auto b = cgal_wm::select_marked_vertices(level, "beta", 250, T);
  REQUIRE(!a.marked.empty());
  CHECK(a.fitting_bits == std::min<std::size_t>(250, 3 * a.marked.size()));
  std::set<std::uint32_t> marked;
  std::vector<std::uint32_t> ids_a, ids_a2, ids_b;
  for (const auto& v : a.marked) {
    marked.insert(v.vertex);
    ids_a.push_back(v.vertex);
    CHECK(v.min_edge > T);
    CHECK(v.min_edge == level.min_edge(v.vertex));
  }
  for (const auto& v : a2.marked) ids_a2.push_back(v.vertex);
  for (const auto& v : b.marked) ids_b.push_back(v.vertex);
  CHECK(ids_a == ids_a2);
  CHECK(ids_a != ids_b);
  for (const auto v : marked)
    for (const auto u : level.ring(v)) CHECK(marked.count(u) == 0);
  // bits: three per vertex, the remainder on the last one
  std::size_t bits = 0;
  for (const auto& v : a.marked) bits += v.bits;
  CHECK(bits == a.fitting_bits);
  // a banned vertex is never chosen
  std::vector<char> banned(pyr.fine_vertex_count(), 0);
  banned[a.marked.front().vertex] = 1;
  const auto c = cgal_wm::select_marked_vertices(level, "alpha", 250, T, &banned);
  for (const auto& v : c.marked) CHECK(v.vertex != a.marked.front().vertex);
  // no vertex passes an impossible threshold
  CHECK(cgal_wm::select_marked_vertices(level, "alpha", 250, test::diagonal(m)).marked.empty());
}

TEST_CASE("weak responders are those below a quarter of the median response", "[level_selection]")
{
  CHECK(cgal_wm::weak_responders({}).empty());
  CHECK(cgal_wm::weak_responders({1., 1., 1.}).empty());
  // median 1: the limit is 0.25, so 0.2 and -0.1 are weak, 0.25 is not
  CHECK(cgal_wm::weak_responders({1., 0.2, 1.1, 0.25, -0.1, 0.9, 1.2}) == std::vector<std::size_t>{1, 4});
}
