// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Shared helpers of the unit tests: loading the test meshes and a few measures.
#ifndef CGAL_WM_TEST_UTIL_H
#define CGAL_WM_TEST_UTIL_H

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/point_generators_3.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <string>
#include <vector>

namespace test {

// A fresh empty directory, removed with its content at the end of the test.
struct Scratch_dir {
  std::filesystem::path path;
  Scratch_dir()
  {
    namespace fs = std::filesystem;
    std::string t = (fs::temp_directory_path() / "cgal_wm_test.XXXXXX").string();
    REQUIRE(::mkdtemp(&t[0]) != nullptr);
    path = t;
  }
  ~Scratch_dir()
  {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
  std::size_t entries() const
  {
    return std::size_t(
        std::distance(std::filesystem::directory_iterator(path), std::filesystem::directory_iterator()));
  }
};

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Polyhedron = CGAL::Polyhedron_3<K>;

// The shared real-world meshes; "head" has a border, "fandisk" sharp features.
inline const std::vector<std::string>& all_meshes()
{
  static const std::vector<std::string> names{"head", "elephant", "fandisk", "camel", "bunny00",
                                              "refined_elephant"};
  return names;
}

template <typename TM = Mesh>
TM load(const std::string& name)
{
  TM m;
  const std::string path = std::string(CGAL_WM_TEST_DATA_DIR) + "/" + name + ".off";
  INFO("reading " << path);
  REQUIRE(CGAL::IO::read_polygon_mesh(path, m));
  REQUIRE(num_vertices(m) > 0);
  return m;
}

template <typename TM>
double diagonal(const TM& m)
{
  const auto b = CGAL::Polygon_mesh_processing::bbox(m);
  return std::sqrt(CGAL::square(b.xmax() - b.xmin()) + CGAL::square(b.ymax() - b.ymin()) +
                   CGAL::square(b.zmax() - b.zmin()));
}

// A copy of `m` with the given positions (one per vertex, in the order of `vertices(m)`).
template <typename TM, typename P>
TM with_positions(const TM& m, const std::vector<P>& p)
{
  TM out = m;
  std::size_t i = 0;
  for (auto v : vertices(out)) put(get(CGAL::vertex_point, out), v, p[i++]);
  return out;
}

inline double max_distance(const std::vector<Point>& a, const std::vector<Point>& b)
{
  REQUIRE(a.size() == b.size());
  double d = 0.;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::sqrt(CGAL::squared_distance(a[i], b[i])));
  return d;
}

// `n` points drawn uniformly (by area) on the surface of `m`, from seed `seed`: a point
// cloud that samples the surface anywhere, not at its vertices.
template <typename TM>
std::vector<Point> surface_sample(const TM& m, std::size_t n, unsigned seed)
{
  CGAL::Random rng(seed);
  CGAL::Random_points_in_triangle_mesh_3<TM> draw(m, rng);
  std::vector<Point> out;
  out.reserve(n);
  std::copy_n(draw, n, std::back_inserter(out));
  return out;
}

} // namespace test

#endif
