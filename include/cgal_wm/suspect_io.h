// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_SUSPECT_IO_H
#define CGAL_WM_SUSPECT_IO_H

/// \file suspect_io.h
/// Reading a suspect from any triangle soup. A detector must not refuse a copy because an
/// attacker (or a careless tool) left it non-manifold: the suspect only needs points and
/// triangles for registration and resampling. Originals stay strict (io.h).

#include <cgal_wm/exceptions.h>
#include <cgal_wm/io.h>

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/boost/graph/helpers.h>

#include <boost/property_map/property_map.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_io
/// What `suspect_from_soup()` repaired, step by step (counts at each step).
struct Suspect_repair_report {
  std::size_t input_points = 0, input_polygons = 0;
  std::size_t non_finite_points = 0;     ///< points with a NaN or infinite coordinate, dropped
  std::size_t invalid_polygons = 0;      ///< out-of-range index, a non-finite point, or < 3 distinct vertices
  std::size_t merged_points = 0;         ///< duplicate points merged into one
  std::size_t triangulated_polygons = 0; ///< polygons of more than 3 vertices triangulated
  std::size_t degenerate_triangles = 0;  ///< triangles with collinear vertices, dropped
  std::size_t duplicate_triangles = 0;   ///< triangles on the same vertices as another (either orientation), dropped
  std::size_t isolated_points = 0;       ///< points no triangle uses, dropped
  /// points duplicated so that the surface becomes an oriented manifold (non-manifold edges
  /// and vertices, inconsistent orientation)
  std::size_t duplicated_points = 0;
  std::size_t components = 0;            ///< connected components of the result
  std::size_t vertices = 0, faces = 0;   ///< the result's size
  /// The file held a valid triangle mesh and `Suspect_reading::keep_valid_mesh` was asked: it
  /// was built as `read_triangle_mesh()` builds it; only the sizes (`input_points`,
  /// `input_polygons`, `vertices`, `faces`) are filled in, `components` is not counted.
  bool kept_as_mesh = false;
  /// Anything at all was changed.
  bool repaired() const
  {
    return non_finite_points + invalid_polygons + merged_points + triangulated_polygons + degenerate_triangles +
               duplicate_triangles + isolated_points + duplicated_points > 0;
  }
};

namespace internal {

// Drops non-finite points and the polygons that use them, out-of-range indices, repeated
// consecutive indices and polygons left with fewer than 3 vertices.
template <typename Point>
void drop_invalid(std::vector<Point>& points, std::vector<std::vector<std::size_t>>& polygons, Suspect_repair_report& r)
{
  std::vector<std::size_t> to(points.size(), std::size_t(-1));
  std::vector<Point> kept;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (std::isfinite(CGAL::to_double(p.x())) && std::isfinite(CGAL::to_double(p.y())) && std::isfinite(CGAL::to_double(p.z()))) {
      to[i] = kept.size();
      kept.push_back(p);
    } else {
      ++r.non_finite_points;
    }
  }
  std::vector<std::vector<std::size_t>> good;
  for (auto& poly : polygons) {
    std::vector<std::size_t> q;
    bool ok = true;
    for (std::size_t v : poly) {
      if (v >= to.size() || to[v] == std::size_t(-1)) ok = false;
      else if (q.empty() || q.back() != to[v]) q.push_back(to[v]);
    }
    while (q.size() > 1 && q.front() == q.back()) q.pop_back();
    if (ok && q.size() >= 3) good.push_back(std::move(q));
    else ++r.invalid_polygons;
  }
  points.swap(kept);
  polygons.swap(good);
}

// Triangulates polygons of more than 3 vertices (minimal-area triangulation of the closed
// polyline, a fan when that fails) and drops triangles with collinear vertices.
template <typename Point>
void triangulate_soup(const std::vector<Point>& points, std::vector<std::vector<std::size_t>>& polygons,
                      Suspect_repair_report& r)
{
  std::vector<std::vector<std::size_t>> tris;
  for (const auto& poly : polygons) {
    if (poly.size() == 3) {
      tris.push_back(poly);
      continue;
    }
    ++r.triangulated_polygons;
    std::vector<Point> line;
    for (std::size_t v : poly) line.push_back(points[v]);
    std::vector<CGAL::Triple<int, int, int>> out;
    CGAL::Polygon_mesh_processing::triangulate_hole_polyline(line, std::back_inserter(out));
    if (out.size() + 2 == poly.size()) {
      for (const auto& t : out) tris.push_back({poly[std::size_t(t.first)], poly[std::size_t(t.second)], poly[std::size_t(t.third)]});
    } else {
      for (std::size_t k = 1; k + 1 < poly.size(); ++k) tris.push_back({poly[0], poly[k], poly[k + 1]});
    }
  }
  polygons.clear();
  for (auto& t : tris) {
    const std::size_t a = t[0], b = t[1], c = t[2];
    if (a == b || b == c || a == c || CGAL::collinear(points[a], points[b], points[c])) ++r.degenerate_triangles;
    else polygons.push_back(std::move(t));
  }
}

} // namespace internal

/// \ingroup cgal_wm_io
/// Turns a polygon soup into a triangle mesh a detector can use, repairing whatever stands in
/// the way, in this order: drop points with non-finite coordinates and every polygon that uses
/// one or an index out of range; merge duplicate points; drop repeated consecutive vertices
/// and polygons left with fewer than 3; triangulate larger polygons
/// (`PMP::triangulate_hole_polyline()`); drop triangles with collinear vertices and duplicate
/// triangles (`PMP::merge_duplicate_polygons_in_polygon_soup()`) and unused points; orient
/// the soup, duplicating points at non-manifold edges and vertices
/// (`PMP::orient_polygon_soup()`); build the mesh (`PMP::polygon_soup_to_polygon_mesh()`) and
/// split any remaining non-manifold vertex. Several components are allowed.
///
/// \tparam Point a CGAL point type whose kernel `TriangleMesh`'s point map accepts
/// \tparam TriangleMesh a model of `MutableFaceGraph`, e.g. `CGAL::Surface_mesh`
/// \param points, polygons the soup (taken by value: it is repaired in place)
/// \param tm cleared, then receives the mesh
/// \return what was repaired
/// \throws Invalid_mesh_error when no triangle is left.
template <typename Point, typename TriangleMesh>
Suspect_repair_report suspect_from_soup(std::vector<Point> points, std::vector<std::vector<std::size_t>> polygons,
                                        TriangleMesh& tm)
{
  namespace PMP = CGAL::Polygon_mesh_processing;
  Suspect_repair_report r;
  r.input_points = points.size();
  r.input_polygons = polygons.size();
  internal::drop_invalid(points, polygons, r);
  r.merged_points = PMP::merge_duplicate_points_in_polygon_soup(points, polygons);
  internal::drop_invalid(points, polygons, r); // merged points may repeat within a polygon
  internal::triangulate_soup(points, polygons, r);
  r.duplicate_triangles = PMP::merge_duplicate_polygons_in_polygon_soup(points, polygons);
  r.isolated_points = PMP::remove_isolated_points_in_polygon_soup(points, polygons);
  if (polygons.empty()) throw Invalid_mesh_error("cgal_wm: the suspect holds no usable triangle");
  const std::size_t n = points.size();
  PMP::orient_polygon_soup(points, polygons);
  r.duplicated_points = points.size() - n;
  if (!PMP::is_polygon_soup_a_polygon_mesh(polygons))
    throw Invalid_mesh_error("cgal_wm: the suspect soup could not be made manifold");
  clear(tm);
  PMP::polygon_soup_to_polygon_mesh(points, polygons, tm);
  const std::size_t v0 = num_vertices(tm);
  PMP::duplicate_non_manifold_vertices(tm);
  r.duplicated_points += num_vertices(tm) - v0;
  std::map<typename boost::graph_traits<TriangleMesh>::face_descriptor, std::size_t> component;
  r.components = PMP::connected_components(tm, boost::make_assoc_property_map(component));
  r.vertices = num_vertices(tm);
  r.faces = num_faces(tm);
  return r;
}

/// \ingroup cgal_wm_io
/// What `read_suspect()` does with a file that already holds a valid triangle mesh.
enum class Suspect_reading {
  /// Repair every file with `suspect_from_soup()`, valid meshes too (duplicate points of a
  /// valid mesh, e.g. along texture seams, are then merged).
  repair,
  /// Build a valid triangle mesh as it is, vertex for vertex, as `read_triangle_mesh()` does,
  /// and repair only what is not one. The file is parsed once either way.
  keep_valid_mesh
};

/// \ingroup cgal_wm_io
/// Reads any file CGAL reads as a polygon soup (.off, .obj, .ply, .stl, .ts by extension), with
/// the checks of `read_checked_polygon_soup()`, and repairs it with `suspect_from_soup()`, or,
/// with `Suspect_reading::keep_valid_mesh`, builds it as it is when it is a valid triangle mesh.
/// \param reading what to do with a valid triangle mesh; default `Suspect_reading::repair`
/// \throws Io_error if the file is missing, unreadable or of another extension,
///   Invalid_mesh_error if it cannot be parsed, announces more than it holds, or holds no
///   usable triangle.
template <typename TriangleMesh>
Suspect_repair_report read_suspect(const std::string& path, TriangleMesh& tm,
                                   Suspect_reading reading = Suspect_reading::repair)
{
  using Point = typename boost::property_traits<
      typename boost::property_map<TriangleMesh, CGAL::vertex_point_t>::type>::value_type;
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  read_checked_polygon_soup(path, points, polygons);
  if (reading == Suspect_reading::keep_valid_mesh) {
    try {
      internal::triangle_mesh_from_checked_soup(path, points, polygons, tm);
      Suspect_repair_report r;
      r.input_points = r.vertices = num_vertices(tm);
      r.input_polygons = r.faces = num_faces(tm);
      r.kept_as_mesh = true;
      return r;
    } catch (const Invalid_mesh_error&) {
      // not a valid triangle mesh: repaired below
    }
  }
  return suspect_from_soup(std::move(points), std::move(polygons), tm);
}

} // namespace cgal_wm

#endif // CGAL_WM_SUSPECT_IO_H
