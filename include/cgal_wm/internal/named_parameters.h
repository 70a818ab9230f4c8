// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_NAMED_PARAMETERS_H
#define CGAL_WM_INTERNAL_NAMED_PARAMETERS_H

// cgal_wm's own named parameters. They live in `cgal_wm::parameters` and chain with CGAL's:
//   cgal_wm::parameters::uniform_weights(true).vertex_point_map(vpm)
// or, to put ours after CGAL's, pass CGAL's chain as the second argument:
//   cgal_wm::parameters::uniform_weights(true, CGAL::parameters::vertex_point_map(vpm))

#include <CGAL/Named_function_parameters.h>

#include <string>

namespace cgal_wm {
namespace internal_np {

#define CGAL_WM_NP_TAG(NAME) enum NAME##_t { NAME };
CGAL_WM_NP_TAG(uniform_weights)
CGAL_WM_NP_TAG(relax_boundary)
CGAL_WM_NP_TAG(min_triangle_angle)
CGAL_WM_NP_TAG(max_normal_change)
CGAL_WM_NP_TAG(relaxation_factor)
CGAL_WM_NP_TAG(number_of_bits)
CGAL_WM_NP_TAG(strength)
CGAL_WM_NP_TAG(target_rms)
CGAL_WM_NP_TAG(target_surface_rms)
CGAL_WM_NP_TAG(threshold)
CGAL_WM_NP_TAG(coarse_vertices)
CGAL_WM_NP_TAG(closed_loop)
CGAL_WM_NP_TAG(message)
CGAL_WM_NP_TAG(output_vertex_point_map)
CGAL_WM_NP_TAG(max_false_positive_rate)
CGAL_WM_NP_TAG(registration)
CGAL_WM_NP_TAG(resampling)
CGAL_WM_NP_TAG(extractor)
CGAL_WM_NP_TAG(statistic)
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

/// \name Embedding (embed_watermark(); defaults in defaults.h)
/// @{
/// \ingroup cgal_wm_watermark
/// `number_of_bits(std::size_t)`: watermark bits requested. Default `defaults::bits` (250).
CGAL_WM_NP_FUNCTION(number_of_bits)
/// \ingroup cgal_wm_watermark
/// `strength(double)`: alpha, offsets of `alpha * min_edge`. Default `defaults::strength` (0.08).
CGAL_WM_NP_FUNCTION(strength)
/// \ingroup cgal_wm_watermark
/// `target_rms(double)`: distortion budget, RMS vertex displacement / diagonal; 0 (default)
/// takes the budget from the strength.
CGAL_WM_NP_FUNCTION(target_rms)
/// \ingroup cgal_wm_watermark
/// `target_surface_rms(double)`: distortion budget, the larger one-sided surface RMS distance
/// between original and copy / diagonal (see surface_distance()); 0 (default) leaves the
/// budget to `target_rms` or the strength.
CGAL_WM_NP_FUNCTION(target_surface_rms)
/// \ingroup cgal_wm_watermark
/// `threshold(double)`: T, the shortest edge of a marked vertex in units of the largest
/// bounding-box side. Default `defaults::threshold` (0.03).
CGAL_WM_NP_FUNCTION(threshold)
/// \ingroup cgal_wm_watermark
/// `coarse_vertices(std::size_t)`: the watermark level as a vertex count; 0 (default) searches it.
CGAL_WM_NP_FUNCTION(coarse_vertices)
/// \ingroup cgal_wm_watermark
/// `closed_loop(bool)`: closed loop (default `true`) or the paper's open loop.
CGAL_WM_NP_FUNCTION(closed_loop)
/// \ingroup cgal_wm_watermark
/// `output_vertex_point_map(map)`: a writable vertex point map that receives the marked
/// positions. Default: the `vertex_point_map`, so that the mesh is marked in place.
CGAL_WM_NP_FUNCTION(output_vertex_point_map)
/// @}

/// \name Detection (detect_watermark())
/// @{
/// \ingroup cgal_wm_watermark
/// `max_false_positive_rate(double)`: detected when the p-value is at most this. Default
/// `defaults::max_false_positive_rate` (1e-6).
CGAL_WM_NP_FUNCTION(max_false_positive_rate)
/// \ingroup cgal_wm_watermark
/// `registration(bool)`: register a suspect not in the original's frame. Default `true`.
CGAL_WM_NP_FUNCTION(registration)
/// \ingroup cgal_wm_watermark
/// `resampling(bool)`: resample a suspect whose connectivity differs. Default `true`.
CGAL_WM_NP_FUNCTION(resampling)
/// \ingroup cgal_wm_watermark
/// `extractor(cgal_wm::Extractor)`: the extractor to use instead of the record's.
CGAL_WM_NP_FUNCTION(extractor)
/// `statistic(cgal_wm::Detection_statistic)`: the statistic detection decides on (sign test,
/// informed amplitudes, or both with a union bound).
CGAL_WM_NP_FUNCTION(statistic)
/// @}

#undef CGAL_WM_NP_FUNCTION

/// \ingroup cgal_wm_watermark
/// `message(std::string)`: embed this text (1 to 255 bytes) instead of random bits.
template <typename Base = CGAL::parameters::Default_named_parameters>
CGAL::Named_function_parameters<std::string, internal_np::message_t, Base> message(const std::string& text,
                                                                                  const Base& base = Base())
{
  return CGAL::Named_function_parameters<std::string, internal_np::message_t, Base>(text, base);
}

} // namespace parameters
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_NAMED_PARAMETERS_H
