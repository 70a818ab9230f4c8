// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_GEOMETRY_PARAMETERS_H
#define CGAL_WM_INTERNAL_GEOMETRY_PARAMETERS_H

// Named parameters of registration, resampling and metrics. They live in `cgal_wm::parameters`
// beside the others (internal/named_parameters.h) and chain the same way:
//   cgal_wm::parameters::final_trim(0.4, cgal_wm::parameters::trim(0.2)).vertex_point_map(vpm)
// What each means, and its default, is documented with the function that reads it.

#include <CGAL/Named_function_parameters.h>

// One tag and its function per name.
#define CGAL_WM_GEOMETRY_NP(NAME)                                                                                     \
  namespace internal_np {                                                                                             \
  enum NAME##_t { NAME };                                                                                             \
  }                                                                                                                   \
  namespace parameters {                                                                                              \
  template <typename T, typename Base = CGAL::parameters::Default_named_parameters>                                   \
  CGAL::Named_function_parameters<T, internal_np::NAME##_t, Base> NAME(const T& value, const Base& base = Base())     \
  {                                                                                                                   \
    return CGAL::Named_function_parameters<T, internal_np::NAME##_t, Base>(value, base);                              \
  }                                                                                                                   \
  }

namespace cgal_wm {
// registration.h
CGAL_WM_GEOMETRY_NP(trim)
CGAL_WM_GEOMETRY_NP(final_trim)
CGAL_WM_GEOMETRY_NP(trial_iterations)
CGAL_WM_GEOMETRY_NP(tolerance)
CGAL_WM_GEOMETRY_NP(max_points)
CGAL_WM_GEOMETRY_NP(trial_points)
CGAL_WM_GEOMETRY_NP(random_rotations)
CGAL_WM_GEOMETRY_NP(screening_iterations)
CGAL_WM_GEOMETRY_NP(screening_points)
CGAL_WM_GEOMETRY_NP(candidates)
// registration.h and resampling.h (threads of their searches)
CGAL_WM_GEOMETRY_NP(number_of_threads)
// resampling.h
CGAL_WM_GEOMETRY_NP(match_fraction)
CGAL_WM_GEOMETRY_NP(neighborhood_match_fraction)
CGAL_WM_GEOMETRY_NP(missing_edges)
CGAL_WM_GEOMETRY_NP(deformation_weight)
CGAL_WM_GEOMETRY_NP(tangential_weight)
CGAL_WM_GEOMETRY_NP(projection_rounds)
CGAL_WM_GEOMETRY_NP(cg_iterations)
// metrics.h
CGAL_WM_GEOMETRY_NP(samples_per_face)
} // namespace cgal_wm

#undef CGAL_WM_GEOMETRY_NP

namespace cgal_wm {
namespace internal_np {
// Internal: every setting of registration or resampling at once, as the settings struct
// (internal::Registration_settings, internal::Resampling_settings); the parameters by name
// override it. align_copy() forwards Copy_detection_options this way.
enum all_registration_settings_t { all_registration_settings };
enum all_resampling_settings_t { all_resampling_settings };
} // namespace internal_np
namespace internal {

// The value of named parameter `tag` in `np`, or `default_value` (converted to its type).
template <typename NamedParameters, typename Tag, typename T>
T parameter_or(const NamedParameters& np, Tag tag, T default_value)
{
  return static_cast<T>(CGAL::parameters::choose_parameter(CGAL::parameters::get_parameter(np, tag), default_value));
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_GEOMETRY_PARAMETERS_H
