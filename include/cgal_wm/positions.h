// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_POSITIONS_H
#define CGAL_WM_POSITIONS_H

/// \file positions.h
/// Vertex positions of a mesh as a `std::vector`, in the order of `vertices(tm)`: the form in
/// which the pyramid, detection and the attacks pass positions around.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/indexed_mesh.h>

#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/named_params_helper.h>
#include <CGAL/number_utils.h>

#include <iterator>
#include <string>
#include <type_traits>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_positions Positions
/// Reading and writing the vertex positions of a mesh in vertex order.

/// \ingroup cgal_wm_positions
/// Reads the positions of `tm` in the order of `vertices(tm)`.
/// \param tm the mesh
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the points of `tm`}
///     \cgalParamDefault{the internal point map of `tm`}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
auto get_positions(const TriangleMesh& tm, const NamedParameters& np = CGAL::parameters::default_values())
{
  const auto vpm = internal::point_map_of(tm, np);
  using Point = typename boost::property_traits<std::remove_const_t<decltype(vpm)>>::value_type;
  return internal::read_positions<TriangleMesh, decltype(vpm), Point>(tm, vpm);
}

/// \ingroup cgal_wm_positions
/// Writes `positions` to the vertices of `tm`, in the order of `vertices(tm)`.
/// \param tm the mesh
/// \param positions one position per vertex
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the writable point map of `tm` the positions go to}
///     \cgalParamDefault{the internal point map of `tm`}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \throws Mismatch_error if `positions.size() != num_vertices(tm)`
template <typename TriangleMesh, typename Point, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void set_positions(TriangleMesh& tm, const std::vector<Point>& positions,
                   const NamedParameters& np = CGAL::parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                              get_property_map(CGAL::vertex_point, tm));
  using Target = typename boost::property_traits<decltype(vpm)>::value_type;
  const auto nv = static_cast<std::size_t>(std::distance(vertices(tm).first, vertices(tm).second));
  if (nv != positions.size())
    throw Mismatch_error("cgal_wm: " + std::to_string(positions.size()) + " positions for a mesh of " +
                         std::to_string(nv) + " vertices");
  std::size_t i = 0;
  for (auto v : vertices(tm)) {
    const Point& p = positions[i++];
    put(vpm, v, Target(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())));
  }
}

} // namespace cgal_wm

#endif // CGAL_WM_POSITIONS_H
