// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_ATTACK_UTILS_H
#define CGAL_WM_INTERNAL_ATTACK_UTILS_H

// Building blocks shared by the attacks: point access through a vertex point map, the
// bounding box and the umbrella operator, and removal of faces chosen by a predicate.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/indexed_mesh.h>

#include <CGAL/Bbox_3.h>
#include <CGAL/Named_function_parameters.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace cgal_wm {
namespace internal {

using Vec3 = std::array<double, 3>;

// The vertex point map named in `np`, or the internal one of `tm`.
template <typename TriangleMesh, typename NamedParameters>
auto attack_point_map(TriangleMesh& tm, const NamedParameters& np)
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  return choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                          get_property_map(CGAL::vertex_point, tm));
}

template <typename Point>
Vec3 as_vec3(const Point& p)
{
  return {{CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())}};
}

// Positions in the order of `vertices(tm)`.
template <typename TriangleMesh, typename VPM>
std::vector<Vec3> vertex_coordinates(const TriangleMesh& tm, const VPM& vpm)
{
  std::vector<Vec3> p;
  for (auto v : vertices(tm)) p.push_back(as_vec3(get(vpm, v)));
  return p;
}

// Writes `p` (in the order of `vertices(tm)`) back through `vpm`.
template <typename TriangleMesh, typename VPM>
void put_coordinates(TriangleMesh& tm, const VPM& vpm, const std::vector<Vec3>& p)
{
  using Point = typename boost::property_traits<VPM>::value_type;
  std::size_t i = 0;
  for (auto v : vertices(tm)) {
    put(vpm, v, Point(p[i][0], p[i][1], p[i][2]));
    ++i;
  }
}

inline CGAL::Bbox_3 coordinates_bbox(const std::vector<Vec3>& p)
{
  CGAL::Bbox_3 b;
  for (const auto& q : p) b += CGAL::Bbox_3(q[0], q[1], q[2], q[0], q[1], q[2]);
  return b;
}

inline double largest_side(const CGAL::Bbox_3& b)
{
  return std::max({b.xmax() - b.xmin(), b.ymax() - b.ymin(), b.zmax() - b.zmin()});
}

inline double diagonal(const CGAL::Bbox_3& b)
{
  return std::sqrt(CGAL::square(b.xmax() - b.xmin()) + CGAL::square(b.ymax() - b.ymin()) +
                   CGAL::square(b.zmax() - b.zmin()));
}

// Simultaneous umbrella steps `p += factor * (mean of the neighbours - p)` on every vertex
// with a neighbour; `factors` are applied in turn, `rounds` times (Laplacian: one factor,
// Taubin: lambda then mu).
template <typename TriangleMesh, typename VPM>
void umbrella_steps(TriangleMesh& tm, const VPM& vpm, const std::vector<double>& factors, unsigned rounds)
{
  const auto vim = make_vertex_indices(tm);
  std::vector<Vec3> p = vertex_coordinates(tm, vpm);
  std::vector<std::pair<std::size_t, std::size_t>> edge_list;
  for (auto e : edges(tm)) edge_list.emplace_back(get(vim, source(e, tm)), get(vim, target(e, tm)));
  std::vector<int> degree(p.size(), 0);
  for (const auto& [a, b] : edge_list) {
    ++degree[a];
    ++degree[b];
  }
  std::vector<Vec3> sum(p.size());
  for (unsigned it = 0; it < rounds; ++it)
    for (double factor : factors) {
      std::fill(sum.begin(), sum.end(), Vec3{{0., 0., 0.}});
      for (const auto& [a, b] : edge_list)
        for (int c = 0; c < 3; ++c) {
          sum[a][c] += p[b][c];
          sum[b][c] += p[a][c];
        }
      for (std::size_t i = 0; i < p.size(); ++i)
        if (degree[i] > 0)
          for (int c = 0; c < 3; ++c) p[i][c] += factor * (sum[i][c] / double(degree[i]) - p[i][c]);
    }
  put_coordinates(tm, vpm, p);
}

// Deletes every face whose centroid `doomed(centroid)` selects, leaving the vertices isolated
// (they stay in the mesh), then splits vertices pinched between two remaining fans so that
// the result is manifold. Returns the number of faces removed.
template <typename TriangleMesh, typename VPM, typename Predicate>
std::size_t remove_faces_by_centroid(TriangleMesh& tm, const VPM& vpm, const Predicate& doomed)
{
  using fd = typename boost::graph_traits<TriangleMesh>::face_descriptor;
  std::vector<fd> gone;
  for (auto f : faces(tm)) {
    Vec3 c{{0., 0., 0.}};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(halfedge(f, tm), tm)) {
      const Vec3 p = as_vec3(get(vpm, v));
      for (int i = 0; i < 3; ++i) c[i] += p[i];
      ++k;
    }
    for (int i = 0; i < 3; ++i) c[i] /= double(k);
    if (doomed(c)) gone.push_back(f);
  }
  for (auto f : gone) CGAL::Euler::remove_face(halfedge(f, tm), tm);
  CGAL::Polygon_mesh_processing::duplicate_non_manifold_vertices(tm, CGAL::parameters::vertex_point_map(vpm));
  return gone.size();
}

// A check of an attack parameter: throws `Error("cgal_wm: <what>")` unless `ok`.
inline void require_parameter(bool ok, const std::string& what)
{
  if (!ok) throw Error("cgal_wm: " + what);
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_ATTACK_UTILS_H
