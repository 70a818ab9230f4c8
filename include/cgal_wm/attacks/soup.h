// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_ATTACKS_SOUP_H
#define CGAL_WM_ATTACKS_SOUP_H

/// \file attacks/soup.h
/// Triangle soups: the output of attacks whose result need not be a manifold surface
/// (vertex clustering, STL conversion), and their conversion to a face graph.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/attack_utils.h>

#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/boost/graph/iterator.h>

#include <array>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_attacks
/// Points and triangles with no further structure: edges may be shared by more than two
/// triangles and vertices may be pinched.
template <typename Point>
struct Triangle_soup {
  /// The points.
  std::vector<Point> points;
  /// Triangles as indices into `points`.
  std::vector<std::array<std::size_t, 3>> triangles;
};

/// \ingroup cgal_wm_attacks
/// The points and triangles of `tm`, points in the order of `vertices(tm)`.
/// \pre `tm` is a triangle mesh
template <typename TriangleMesh>
auto mesh_to_soup(const TriangleMesh& tm)
{
  using Point = typename boost::property_traits<
      typename boost::property_map<TriangleMesh, CGAL::vertex_point_t>::const_type>::value_type;
  Triangle_soup<Point> s;
  const auto vim = internal::make_vertex_indices(tm);
  for (auto v : vertices(tm)) s.points.push_back(get(CGAL::vertex_point, tm, v));
  for (const auto& f : internal::read_faces(tm, vim)) s.triangles.push_back({{f[0], f[1], f[2]}});
  return s;
}

/// \ingroup cgal_wm_attacks
/// Makes a face graph of `soup` with CGAL's soup repair: duplicate points are merged,
/// degenerate and duplicate triangles dropped, the triangles oriented consistently, and
/// vertices and edges that are not manifold split (`orient_polygon_soup()`), then the
/// surface is built with `polygon_soup_to_polygon_mesh()` into `out` (cleared first). The
/// surface keeps every triangle that survived the repair; points no triangle uses are dropped.
/// \tparam TriangleMesh a model of `MutableFaceGraph` with an internal point map
/// \throws Error if no triangle survives.
template <typename Point, typename TriangleMesh>
void soup_to_mesh(Triangle_soup<Point> soup, TriangleMesh& out)
{
  namespace PMP = CGAL::Polygon_mesh_processing;
  std::vector<std::vector<std::size_t>> polygons;
  for (const auto& t : soup.triangles) polygons.push_back({t[0], t[1], t[2]});
  PMP::repair_polygon_soup(soup.points, polygons);
  PMP::orient_polygon_soup(soup.points, polygons);
  if (polygons.empty()) throw Error("cgal_wm: the triangle soup has no valid triangle");
  clear(out);
  PMP::polygon_soup_to_polygon_mesh(soup.points, polygons, out);
}

} // namespace cgal_wm

#endif // CGAL_WM_ATTACKS_SOUP_H
