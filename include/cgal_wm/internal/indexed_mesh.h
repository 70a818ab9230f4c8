// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_INDEXED_MESH_H
#define CGAL_WM_INTERNAL_INDEXED_MESH_H

// Conversion between a user's FaceGraph and the index-based data that the algorithms keep:
// vertex i is the i-th vertex of `vertices(tm)`, faces are triples of such indices. Input
// validation lives here too, so that every entry point reports bad meshes the same way.

#include <cgal_wm/exceptions.h>

#include <CGAL/Named_function_parameters.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <CGAL/boost/graph/properties.h>

#include <CGAL/number_utils.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace cgal_wm {
namespace internal {

using Index = std::uint32_t;
using Face_indices = std::array<Index, 3>;

// Vertex -> index map of `tm` in the order of `vertices(tm)`, as a dynamic property map
// (works for every FaceGraph, including Polyhedron_3 without ids).
template <typename FaceGraph>
auto make_vertex_indices(const FaceGraph& tm)
{
  auto vim = get(CGAL::dynamic_vertex_property_t<Index>(), tm);
  Index i = 0;
  for (auto v : vertices(tm)) put(vim, v, i++);
  return vim;
}

// The vertex point map of named parameters `np` for `tm` (default: the internal one),
// read-only.
template <typename TriangleMesh, typename NamedParameters>
auto point_map_of(const TriangleMesh& tm, const NamedParameters& np)
{
  return CGAL::parameters::choose_parameter(CGAL::parameters::get_parameter(np, CGAL::internal_np::vertex_point),
                                            get_const_property_map(CGAL::vertex_point, tm));
}

template <typename FaceGraph, typename VertexPointMap, typename Point>
std::vector<Point> read_positions(const FaceGraph& tm, const VertexPointMap& vpm)
{
  std::vector<Point> out;
  out.reserve(static_cast<std::size_t>(std::distance(vertices(tm).first, vertices(tm).second)));
  for (auto v : vertices(tm)) {
    const auto& p = get(vpm, v);
    out.emplace_back(p.x(), p.y(), p.z());
  }
  return out;
}

// Faces of `tm` as index triples, in the order of `faces(tm)`.
template <typename FaceGraph, typename VertexIndexMap>
std::vector<Face_indices> read_faces(const FaceGraph& tm, const VertexIndexMap& vim)
{
  std::vector<Face_indices> out;
  for (auto f : faces(tm)) {
    Face_indices t{};
    int n = 0;
    for (auto v : CGAL::vertices_around_face(halfedge(f, tm), tm)) {
      if (n < 3) t[n] = get(vim, v);
      ++n;
    }
    if (n != 3)
      throw Invalid_mesh_error("cgal_wm: the mesh has a face with " + std::to_string(n) +
                               " vertices; only triangle meshes are supported "
                               "(triangulate it first, e.g. with "
                               "CGAL::Polygon_mesh_processing::triangulate_faces)");
    out.push_back(t);
  }
  return out;
}

// Coordinates of input meshes must lie within this magnitude, and the largest side of the
// bounding box at or above its inverse: beyond, squared areas and cotangent weights overflow
// or underflow doubles. Rescale the model first.
constexpr double max_coordinate = 1e30;

// Checks the geometry every algorithm needs: finite coordinates within +-max_coordinate, an
// extent of at least 1/max_coordinate, no zero-length edge and no zero-area face. Throws
// Invalid_mesh_error naming the first problem found.
template <typename FaceGraph, typename VertexPointMap>
void check_input_geometry(const FaceGraph& tm, const VertexPointMap& vpm)
{
  double lo[3] = {0., 0., 0.}, hi[3] = {0., 0., 0.};
  bool first = true;
  for (auto v : vertices(tm)) {
    const auto& p = get(vpm, v);
    for (int c = 0; c < 3; ++c) {
      const double x = CGAL::to_double(p[c]);
      if (!std::isfinite(x))
        throw Invalid_mesh_error("cgal_wm: the mesh has a vertex with a non-finite coordinate (NaN or infinity)");
      if (std::abs(x) > max_coordinate)
        throw Invalid_mesh_error("cgal_wm: the mesh has a coordinate beyond 1e30 in magnitude; rescale it first");
      lo[c] = first ? x : std::min(lo[c], x);
      hi[c] = first ? x : std::max(hi[c], x);
    }
    first = false;
  }
  const double side = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  if (!(side >= 1. / max_coordinate))
    throw Invalid_mesh_error("cgal_wm: the mesh has no extent (all vertices coincide) or is smaller than 1e-30; "
                             "rescale it first");
  for (auto e : edges(tm)) {
    const auto h = halfedge(e, tm);
    if (get(vpm, source(h, tm)) == get(vpm, target(h, tm)))
      throw Invalid_mesh_error("cgal_wm: the mesh has a zero-length edge; remove it first (e.g. "
                               "CGAL::Polygon_mesh_processing::remove_degenerate_edges)");
  }
  std::size_t degenerate = 0;
  for (auto f : faces(tm)) {
    const auto h = halfedge(f, tm);
    const auto &p = get(vpm, source(h, tm)), &q = get(vpm, target(h, tm)), &r = get(vpm, target(next(h, tm), tm));
    double u[3], w[3];
    for (int c = 0; c < 3; ++c) {
      u[c] = (CGAL::to_double(q[c]) - CGAL::to_double(p[c])) / side;
      w[c] = (CGAL::to_double(r[c]) - CGAL::to_double(p[c])) / side;
    }
    if (u[1] * w[2] - u[2] * w[1] == 0. && u[2] * w[0] - u[0] * w[2] == 0. && u[0] * w[1] - u[1] * w[0] == 0.)
      ++degenerate;
  }
  if (degenerate)
    throw Invalid_mesh_error("cgal_wm: the mesh has " + std::to_string(degenerate) +
                             " zero-area faces (collinear vertices); remove them first (e.g. "
                             "CGAL::Polygon_mesh_processing::remove_degenerate_faces)");
}

// Checks what every algorithm of the library needs of an input mesh (connectivity, then
// check_input_geometry() with the points of `vpm`) and throws Invalid_mesh_error naming the
// first problem found.
template <typename FaceGraph, typename VertexPointMap>
void check_input_mesh(const FaceGraph& tm, const VertexPointMap& vpm)
{
  const auto nv = std::distance(vertices(tm).first, vertices(tm).second);
  if (nv == 0 || faces(tm).first == faces(tm).second)
    throw Invalid_mesh_error("cgal_wm: the mesh is empty (no vertices or no faces)");
  if (nv > static_cast<decltype(nv)>(UINT32_MAX - 1))
    throw Invalid_mesh_error("cgal_wm: more than 2^32-2 vertices are not supported");
  if (!CGAL::is_triangle_mesh(tm))
    throw Invalid_mesh_error("cgal_wm: the mesh has non-triangular faces; triangulate it first "
                             "(e.g. CGAL::Polygon_mesh_processing::triangulate_faces)");
  // the halfedges that point to each vertex, to compare with those its circulation meets
  auto incoming = get(CGAL::dynamic_vertex_property_t<std::size_t>(), tm);
  for (auto v : vertices(tm)) put(incoming, v, std::size_t(0));
  for (auto h : halfedges(tm)) put(incoming, target(h, tm), get(incoming, target(h, tm)) + 1);
  std::size_t isolated = 0, non_manifold = 0;
  for (auto v : vertices(tm)) {
    if (halfedge(v, tm) == boost::graph_traits<FaceGraph>::null_halfedge()) {
      ++isolated;
      continue;
    }
    // In a halfedge structure a vertex where the faces meet in several umbrellas shows as one
    // umbrella with several border gaps (a pinch) or, when the umbrella its halfedge starts
    // is closed, as fewer halfedges around it than point to it. Collapsing edges there, as
    // the pyramid does, corrupts the structure (a circulation that never ends).
    int gaps = 0;
    std::size_t met = 0;
    for (auto h : CGAL::halfedges_around_target(v, tm)) {
      gaps += CGAL::is_border(h, tm) ? 1 : 0;
      ++met;
    }
    if (gaps > 1 || met != get(incoming, v)) ++non_manifold;
  }
  if (isolated)
    throw Invalid_mesh_error("cgal_wm: the mesh has " + std::to_string(isolated) +
                             " isolated vertices; remove them first (e.g. "
                             "CGAL::Polygon_mesh_processing::remove_isolated_vertices)");
  if (non_manifold)
    throw Invalid_mesh_error("cgal_wm: the mesh has " + std::to_string(non_manifold) +
                             " non-manifold vertices; repair it first (e.g. "
                             "CGAL::Polygon_mesh_processing::duplicate_non_manifold_vertices)");
  check_input_geometry(tm, vpm);
}

// The same with the mesh's internal point map.
template <typename FaceGraph>
void check_input_mesh(const FaceGraph& tm)
{
  check_input_mesh(tm, get(CGAL::vertex_point, tm));
}

// Builds a Surface_mesh whose vertex i is vertex i of the indexed input. Throws when the faces
// do not form an oriented 2-manifold.
template <typename Point>
CGAL::Surface_mesh<Point> make_surface_mesh(const std::vector<Point>& points,
                                            const std::vector<Face_indices>& faces_)
{
  using SM = CGAL::Surface_mesh<Point>;
  SM sm;
  sm.reserve(static_cast<typename SM::size_type>(points.size()),
             static_cast<typename SM::size_type>(3 * faces_.size() / 2 + 3),
             static_cast<typename SM::size_type>(faces_.size()));
  for (const auto& p : points) sm.add_vertex(p);
  for (const auto& f : faces_) {
    const auto fd = sm.add_face(typename SM::Vertex_index(f[0]), typename SM::Vertex_index(f[1]),
                                typename SM::Vertex_index(f[2]));
    if (fd == SM::null_face())
      throw Invalid_mesh_error("cgal_wm: the faces do not form an oriented 2-manifold "
                               "(a non-manifold edge or inconsistent orientation)");
  }
  return sm;
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_INDEXED_MESH_H
