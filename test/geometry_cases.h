// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Fixed attacked copies for the registration and resampling tests, built from CGAL alone (no
// cgal_wm attack), so that the pinned results depend only on the algorithms under test.
#ifndef CGAL_WM_TEST_GEOMETRY_CASES_H
#define CGAL_WM_TEST_GEOMETRY_CASES_H

#include "test_util.h"

#include <cgal_wm/random.h>
#include <cgal_wm/similarity.h>

#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_ratio_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <cstdint>
#include <cstring>

namespace test_geometry {

using test::K;
using test::Mesh;
using test::Point;

// FNV-1a over the bit patterns of the doubles: equal hashes mean bit-identical results.
inline std::uint64_t hash_doubles(const std::vector<double>& values)
{
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (double x : values) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    for (int b = 0; b < 8; ++b) {
      h ^= (bits >> (8 * b)) & 0xffU;
      h *= 0x100000001b3ULL;
    }
  }
  return h;
}

// A fixed similarity far from the identity: 1 radian about (1, 2, 3), scale 1.7, a translation
// of a few diagonals.
inline cgal_wm::Similarity fixed_similarity(double diagonal)
{
  cgal_wm::Similarity s;
  s.rotation = Eigen::AngleAxisd(1., Eigen::Vector3d(1., 2., 3.).normalized()).toRotationMatrix();
  s.scale = 1.7;
  s.translation = Eigen::Vector3d(3. * diagonal, -diagonal, 0.5 * diagonal);
  return s;
}

inline void move_fixed(Mesh& m, double diagonal)
{
  const cgal_wm::Similarity s = fixed_similarity(diagonal);
  for (auto v : m.vertices()) {
    const Point& p = m.point(v);
    const Eigen::Vector3d x = s.scale * (s.rotation * Eigen::Vector3d(p.x(), p.y(), p.z())) + s.translation;
    m.point(v) = Point(x.x(), x.y(), x.z());
  }
}

// Largest distance, over the vertices of `suspect`, between where `found` takes a vertex and
// where the inverse of `applied` does.
inline double worst_return_error(const cgal_wm::Similarity& found, const Mesh& suspect, const cgal_wm::Similarity& applied)
{
  const cgal_wm::Similarity back = applied.inverse();
  double worst = 0.;
  for (auto v : suspect.vertices()) {
    const Eigen::Vector3d q(suspect.point(v).x(), suspect.point(v).y(), suspect.point(v).z());
    worst = std::max(worst, (found(q) - back(q)).norm());
  }
  return worst;
}

// The part of `m` below the three-quarter mark of x (CGAL's clip), moved by the fixed similarity.
inline Mesh cropped_moved(const Mesh& m, double diagonal)
{
  const auto b = CGAL::Polygon_mesh_processing::bbox(m);
  Mesh out = m;
  const double cut = b.xmin() + 0.75 * (b.xmax() - b.xmin());
  CGAL::Polygon_mesh_processing::clip(out, K::Plane_3(1., 0., 0., -cut), CGAL::parameters::clip_volume(false));
  out.collect_garbage();
  move_fixed(out, diagonal);
  return out;
}

// Every vertex moved by a keyed uniform offset of up to `amplitude` per coordinate, then
// Lindstrom-Turk edge collapses (CGAL's defaults) down to half the edges.
inline Mesh noisy_simplified(const Mesh& m, double amplitude)
{
  Mesh out = m;
  cgal_wm::Keyed_generator g(std::uint64_t(2026));
  for (auto v : out.vertices()) {
    const Point& p = out.point(v);
    const double dx = (2. * g.uniform01() - 1.) * amplitude, dy = (2. * g.uniform01() - 1.) * amplitude,
                 dz = (2. * g.uniform01() - 1.) * amplitude;
    out.point(v) = Point(p.x() + dx, p.y() + dy, p.z() + dz);
  }
  namespace SMS = CGAL::Surface_mesh_simplification;
  SMS::edge_collapse(out, SMS::Count_ratio_stop_predicate<Mesh>(0.5));
  out.collect_garbage();
  return out;
}

// Adds to `g` a flat n x n grid of unit squares from (x0, 0, z) to (x0 + n, n, z), two
// triangles a square.
inline void add_grid(Mesh& g, int n, double x0, double z)
{
  std::vector<Mesh::Vertex_index> id;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) id.push_back(g.add_vertex(Point(x0 + i, j, z)));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto v00 = id[j * (n + 1) + i], v10 = id[j * (n + 1) + i + 1], v01 = id[(j + 1) * (n + 1) + i],
                 v11 = id[(j + 1) * (n + 1) + i + 1];
      g.add_face(v00, v10, v11);
      g.add_face(v00, v11, v01);
    }
}

// The same surface with its vertices numbered in reverse order (faces in reverse order too).
inline Mesh reversed(const Mesh& m)
{
  Mesh out;
  std::vector<Mesh::Vertex_index> id(m.number_of_vertices());
  for (std::size_t k = m.number_of_vertices(); k-- > 0;) id[k] = out.add_vertex(m.point(Mesh::Vertex_index(Mesh::size_type(k))));
  std::vector<Mesh::Face_index> fs(m.faces().begin(), m.faces().end());
  for (auto f = fs.rbegin(); f != fs.rend(); ++f) {
    std::vector<Mesh::Vertex_index> t;
    for (auto v : CGAL::vertices_around_face(m.halfedge(*f), m)) t.push_back(id[v.idx()]);
    out.add_face(t);
  }
  return out;
}

} // namespace test_geometry

#endif
