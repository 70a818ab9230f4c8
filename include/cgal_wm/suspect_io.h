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

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <locale>
#include <map>
#include <sstream>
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
  /// No usable triangle was left and a point-set output was given: the mesh is empty and the
  /// points (finite, duplicates merged; `vertices` of them) went to the point set.
  bool point_set = false;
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

// suspect_from_soup(), with the points of a soup with no usable triangle going to
// `*point_set` (when given) instead of an error.
// `r` holds what reading the file counted already (an XYZ file's non-finite points).
template <typename Point, typename TriangleMesh>
Suspect_repair_report repair_soup(std::vector<Point> points, std::vector<std::vector<std::size_t>> polygons,
                                  TriangleMesh& tm, std::vector<Point>* point_set,
                                  Suspect_repair_report r = Suspect_repair_report())
{
  namespace PMP = CGAL::Polygon_mesh_processing;
  r.input_points = std::max(r.input_points, points.size());
  r.input_polygons = polygons.size();
  internal::drop_invalid(points, polygons, r);
  r.merged_points = PMP::merge_duplicate_points_in_polygon_soup(points, polygons);
  internal::drop_invalid(points, polygons, r); // merged points may repeat within a polygon
  internal::triangulate_soup(points, polygons, r);
  r.duplicate_triangles = PMP::merge_duplicate_polygons_in_polygon_soup(points, polygons);
  if (polygons.empty() && point_set && !points.empty()) {
    clear(tm);
    r.point_set = true;
    r.vertices = points.size();
    point_set->swap(points);
    return r;
  }
  r.isolated_points = PMP::remove_isolated_points_in_polygon_soup(points, polygons);
  if (polygons.empty())
    throw Invalid_mesh_error(point_set ? "cgal_wm: the suspect holds no finite point"
                                       : "cgal_wm: the suspect holds no usable triangle");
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
  return internal::repair_soup(std::move(points), std::move(polygons), tm, static_cast<std::vector<Point>*>(nullptr));
}

/// \ingroup cgal_wm_io
/// The same, except that a soup with no usable triangle (a point cloud, or a file whose faces
/// are all invalid or degenerate) is not refused: `tm` is then cleared, `point_set` receives
/// its points (finite, duplicates merged) and the report's `point_set` is true. Otherwise
/// `point_set` is cleared. Watermark_detector::detect_point_set() tests such a suspect.
/// \throws Invalid_mesh_error when the soup holds no finite point.
template <typename Point, typename TriangleMesh>
Suspect_repair_report suspect_from_soup(std::vector<Point> points, std::vector<std::vector<std::size_t>> polygons,
                                        TriangleMesh& tm, std::vector<Point>& point_set)
{
  point_set.clear();
  return internal::repair_soup(std::move(points), std::move(polygons), tm, &point_set);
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

namespace internal {

// The points of an XYZ file: one point a line, its first three numbers (more columns, e.g.
// normals, are ignored); blank lines and lines starting with '#' are skipped. Points with a
// non-finite coordinate are counted in `r` and dropped. Invalid_mesh_error, naming the line,
// for a line with fewer than three numbers.
template <typename Point>
void read_xyz_points(const std::string& path, std::vector<Point>& points, Suspect_repair_report& r)
{
  check_readable_file(path);
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream words(line);
    words.imbue(std::locale::classic());
    double x[3];
    if (!(words >> x[0] >> x[1] >> x[2]))
      throw Invalid_mesh_error("cgal_wm: '" + path + "' line " + std::to_string(number) +
                               " is not a point (three numbers)");
    ++r.input_points;
    if (std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2])) points.emplace_back(x[0], x[1], x[2]);
    else ++r.non_finite_points;
  }
  if (in.bad()) throw Io_error("cgal_wm: cannot read '" + path + "'");
}

// read_suspect(), with the points of a file with no usable triangle going to `*point_set`
// (when given) instead of an error.
template <typename TriangleMesh, typename Point>
Suspect_repair_report read_suspect_soup(const std::string& path, TriangleMesh& tm, std::vector<Point>* point_set,
                                        Suspect_reading reading)
{
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  if (point_set) point_set->clear();
  if (file_extension(path) == ".xyz") {
    if (!point_set)
      throw Invalid_mesh_error("cgal_wm: '" + path + "' is a point cloud (.xyz), which holds no triangle");
    Suspect_repair_report r;
    read_xyz_points(path, points, r);
    return repair_soup(std::move(points), std::move(polygons), tm, point_set, r);
  }
  read_checked_polygon_soup(path, points, polygons);
  if (reading == Suspect_reading::keep_valid_mesh) {
    try {
      triangle_mesh_from_checked_soup(path, points, polygons, tm);
      Suspect_repair_report r;
      r.input_points = r.vertices = num_vertices(tm);
      r.input_polygons = r.faces = num_faces(tm);
      r.kept_as_mesh = true;
      return r;
    } catch (const Invalid_mesh_error&) {
      // not a valid triangle mesh: repaired below
    }
  }
  return repair_soup(std::move(points), std::move(polygons), tm, point_set);
}

} // namespace internal

/// \ingroup cgal_wm_io
/// Reads any file CGAL reads as a polygon soup (.off, .obj, .ply, .stl, .ts by extension), with
/// the checks of `read_checked_polygon_soup()`, and repairs it with `suspect_from_soup()`, or,
/// with `Suspect_reading::keep_valid_mesh`, builds it as it is when it is a valid triangle mesh.
/// \param reading what to do with a valid triangle mesh; default `Suspect_reading::repair`
/// \throws Io_error if the file is missing, unreadable or of another extension,
///   Invalid_mesh_error if it cannot be parsed, announces more than it holds, or holds no
///   usable triangle (an XYZ file never does).
template <typename TriangleMesh>
Suspect_repair_report read_suspect(const std::string& path, TriangleMesh& tm,
                                   Suspect_reading reading = Suspect_reading::repair)
{
  using Point = typename boost::property_traits<
      typename boost::property_map<TriangleMesh, CGAL::vertex_point_t>::type>::value_type;
  return internal::read_suspect_soup(path, tm, static_cast<std::vector<Point>*>(nullptr), reading);
}

/// \ingroup cgal_wm_io
/// The same, except that a file with no usable triangle (a point cloud: an OFF or PLY file of
/// vertices alone, an XYZ file of one point a line (`x y z`, further columns ignored, blank and
/// `#` lines skipped), or a file whose faces are all invalid or degenerate) is read as a point set:
/// `tm` is then empty, `point_set` holds the points (finite, duplicates merged) and the
/// report's `point_set` is true; otherwise `point_set` is empty.
/// Watermark_detector::detect_point_set() tests such a suspect.
/// \tparam Point the point type of `TriangleMesh`'s internal point map
/// \throws Io_error as above; Invalid_mesh_error if the file cannot be parsed, announces more
///   than it holds, or holds no finite point.
template <typename TriangleMesh, typename Point>
Suspect_repair_report read_suspect(const std::string& path, TriangleMesh& tm, std::vector<Point>& point_set,
                                   Suspect_reading reading = Suspect_reading::repair)
{
  return internal::read_suspect_soup(path, tm, &point_set, reading);
}

} // namespace cgal_wm

#endif // CGAL_WM_SUSPECT_IO_H
