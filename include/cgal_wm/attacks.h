// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_ATTACKS_H
#define CGAL_WM_ATTACKS_H

/// \file attacks.h
/// Attacks a watermark has to survive, as library functions with explicit parameters and a
/// seed, so that robustness figures can be reproduced. Single-resolution filtering is
/// `relax_mesh()` (relaxation.h) and multiresolution filtering `scale_details()` (pyramid.h).

#include <cgal_wm/random.h>

#include <CGAL/Bbox_3.h>
#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <algorithm>
#include <cstdint>

namespace cgal_wm {

/// \defgroup cgal_wm_attacks Attacks

/// \ingroup cgal_wm_attacks
/// Adds independent uniform noise in `[-amplitude, amplitude] * largest_side` to every
/// coordinate of every vertex, where `largest_side` is the largest side of the mesh's
/// bounding box (the paper's noise attack uses `amplitude = 0.0045`). The noise is drawn from
/// `Keyed_generator(seed)`, vertex by vertex in the order of `vertices(tm)`, x then y then z.
/// \param np optional named parameters: `vertex_point_map` (default: internal point map).
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void add_uniform_noise(TriangleMesh& tm, double amplitude, std::uint64_t seed,
                       const NamedParameters& np = CGAL::parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                              get_property_map(CGAL::vertex_point, tm));
  using Point = typename boost::property_traits<decltype(vpm)>::value_type;
  CGAL::Bbox_3 bb;
  for (auto v : vertices(tm)) bb += get(vpm, v).bbox();
  const double a = amplitude * std::max({bb.xmax() - bb.xmin(), bb.ymax() - bb.ymin(), bb.zmax() - bb.zmin()});
  Keyed_generator g(seed);
  for (auto v : vertices(tm)) {
    const Point p = get(vpm, v);
    const double dx = a * (2. * g.uniform01() - 1.), dy = a * (2. * g.uniform01() - 1.),
                 dz = a * (2. * g.uniform01() - 1.);
    put(vpm, v, Point(CGAL::to_double(p.x()) + dx, CGAL::to_double(p.y()) + dy, CGAL::to_double(p.z()) + dz));
  }
}

} // namespace cgal_wm

#endif // CGAL_WM_ATTACKS_H
