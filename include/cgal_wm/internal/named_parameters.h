// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_NAMED_PARAMETERS_H
#define CGAL_WM_INTERNAL_NAMED_PARAMETERS_H

// cgal_wm's own named parameters. They live in `cgal_wm::parameters` and chain with CGAL's:
//   cgal_wm::parameters::uniform_weights(true).vertex_point_map(vpm)
// or, to put ours after CGAL's, pass CGAL's chain as the second argument:
//   cgal_wm::parameters::uniform_weights(true, CGAL::parameters::vertex_point_map(vpm))

#include <CGAL/Named_function_parameters.h>

namespace cgal_wm {
namespace internal_np {

#define CGAL_WM_NP_TAG(NAME) enum NAME##_t { NAME };
CGAL_WM_NP_TAG(uniform_weights)
CGAL_WM_NP_TAG(relax_boundary)
CGAL_WM_NP_TAG(min_triangle_angle)
CGAL_WM_NP_TAG(max_normal_change)
CGAL_WM_NP_TAG(relaxation_factor)
#undef CGAL_WM_NP_TAG

} // namespace internal_np

namespace parameters {

#define CGAL_WM_NP_FUNCTION(NAME)                                                           \
  template <typename T, typename Base = CGAL::parameters::Default_named_parameters>        \
  CGAL::Named_function_parameters<T, internal_np::NAME##_t, Base>                          \
  NAME(const T& value, const Base& base = Base())                                          \
  {                                                                                         \
    return CGAL::Named_function_parameters<T, internal_np::NAME##_t, Base>(value, base);   \
  }

/// \ingroup cgal_wm_relaxation
/// `uniform_weights(bool)`: use the connectivity-only divided differences (+1, +1, -1, -1)
/// instead of the geometric ones. Default: `false`.
CGAL_WM_NP_FUNCTION(uniform_weights)
/// \ingroup cgal_wm_relaxation
/// `relax_boundary(bool)`: relax border vertices along their border polygon (`true`) or keep
/// them fixed (`false`). Default: `true`.
CGAL_WM_NP_FUNCTION(relax_boundary)
/// \ingroup cgal_wm_pyramid
/// `min_triangle_angle(double)`, in degrees: a collapse is refused when it would create a
/// triangle whose smallest angle is below this value and below the smallest angle of the
/// triangles it replaces. Default: 10.
CGAL_WM_NP_FUNCTION(min_triangle_angle)
/// \ingroup cgal_wm_pyramid
/// `max_normal_change(double)`, in degrees: a collapse is refused when it turns the normal
/// of a surviving triangle by more than this. Default: 60.
CGAL_WM_NP_FUNCTION(max_normal_change)

/// \ingroup cgal_wm_relaxation
/// `relaxation_factor(double)`: a relaxation step moves each vertex by this fraction of the
/// way to its relaxed position, `p += factor * (R p - p)`. Default 0.5; 1 is the plain step.
CGAL_WM_NP_FUNCTION(relaxation_factor)

#undef CGAL_WM_NP_FUNCTION

} // namespace parameters
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_NAMED_PARAMETERS_H
