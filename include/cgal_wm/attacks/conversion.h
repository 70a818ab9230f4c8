// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_ATTACKS_CONVERSION_H
#define CGAL_WM_ATTACKS_CONVERSION_H

/// \file attacks/conversion.h
/// Format conversion as a pipeline does it, through CGAL's writers and readers in memory:
/// OBJ and ASCII PLY keep the connectivity and round the coordinates to a number of
/// significant digits; binary STL stores every triangle with its own float coordinates, so
/// reading it back welds the vertices again (by exact float position) and gives a soup.

#include <cgal_wm/attacks/soup.h>
#include <cgal_wm/exceptions.h>

#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>
#include <CGAL/boost/graph/IO/OBJ.h>
#include <CGAL/boost/graph/IO/PLY.h>
#include <CGAL/boost/graph/IO/STL.h>

#include <sstream>

namespace cgal_wm {

/// \ingroup cgal_wm_attacks
/// A text mesh format of `convert_through_format()`.
enum class Text_mesh_format { obj, ply };

/// \ingroup cgal_wm_attacks
/// Writes `tm` as `format` with `digits` significant digits (6 is the C++ streams' default,
/// what most exporters write) and reads it back into `tm`. The vertex order and the faces are
/// kept; the coordinates are rounded.
/// \tparam TriangleMesh a model of `MutableFaceGraph` with an internal point map
/// \pre `1 <= digits <= 17`
/// \throws Error otherwise, or if the round trip fails.
template <typename TriangleMesh>
void convert_through_format(TriangleMesh& tm, Text_mesh_format format, int digits = 6)
{
  internal::require_parameter(digits >= 1 && digits <= 17, "convert_through_format() takes 1 to 17 digits");
  std::stringstream s;
  const auto np = CGAL::parameters::stream_precision(digits).use_binary_mode(false);
  const bool written = format == Text_mesh_format::obj ? CGAL::IO::write_OBJ(s, tm, np) : CGAL::IO::write_PLY(s, tm, np);
  TriangleMesh back;
  const bool read = written && (format == Text_mesh_format::obj ? CGAL::IO::read_OBJ(s, back) : CGAL::IO::read_PLY(s, back));
  if (!read) throw Error("cgal_wm: the format round trip failed");
  tm = std::move(back);
}

/// \ingroup cgal_wm_attacks
/// Writes `tm` as binary STL (float coordinates, one triangle at a time) and reads it back as
/// a triangle soup, the vertices welded by exact position (CGAL's STL reader). The order of
/// the points is the order in which the triangles first use them.
template <typename TriangleMesh>
auto convert_through_stl(const TriangleMesh& tm)
{
  using Point = typename boost::property_traits<
      typename boost::property_map<TriangleMesh, CGAL::vertex_point_t>::const_type>::value_type;
  std::stringstream s(std::ios::in | std::ios::out | std::ios::binary);
  if (!CGAL::IO::write_STL(s, tm, CGAL::parameters::use_binary_mode(true)))
    throw Error("cgal_wm: writing STL failed");
  Triangle_soup<Point> soup;
  if (!CGAL::IO::read_STL(s, soup.points, soup.triangles, CGAL::parameters::use_binary_mode(true)))
    throw Error("cgal_wm: reading STL back failed");
  return soup;
}

} // namespace cgal_wm

#endif // CGAL_WM_ATTACKS_CONVERSION_H
