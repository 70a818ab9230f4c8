// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_ATTACKS_CROPPING_H
#define CGAL_WM_ATTACKS_CROPPING_H

/// \file attacks/cropping.h
/// Cropping by face removal: a slab from one side of the bounding box, or a ball around a
/// random vertex. Faces are never cut, so these work on any input, self-intersecting and very
/// thin meshes included; vertices pinched between two remaining fans are split, so the
/// result is a valid manifold mesh with a jagged open border along the cut. Vertices left
/// without a face are removed with their faces (`CGAL::Euler::remove_face()`).

#include <cgal_wm/internal/attack_utils.h>
#include <cgal_wm/random.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_attacks
/// A side of the axis-aligned bounding box.
enum class Crop_side { x_min, x_max, y_min, y_max, z_min, z_max };

/// \ingroup cgal_wm_attacks
/// Removes the part of `tm` within `fraction` of the bounding box's extent from `side`: every
/// face whose centroid lies beyond the plane is deleted. The paper's cropping removes a
/// quarter from each side in turn.
/// \tparam TriangleMesh a model of `MutableFaceGraph`
/// \param tm the mesh, changed in place
/// \param side the side of the bounding box the slab is taken from
/// \param fraction the thickness of the slab, a fraction of the extent along its axis
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `0 <= fraction <= 1`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void crop(TriangleMesh& tm, Crop_side side, double fraction, const NamedParameters& np = CGAL::parameters::default_values())
{
  internal::require_parameter(fraction >= 0. && fraction <= 1., "crop() takes a fraction in [0, 1]");
  const auto vpm = internal::attack_point_map(tm, np);
  const CGAL::Bbox_3 b = internal::coordinates_bbox(internal::vertex_coordinates(tm, vpm));
  const int axis = int(side) / 2;
  const bool from_max = int(side) % 2 == 1;
  const double lo = b.min(axis), hi = b.max(axis);
  const double cut = from_max ? hi - fraction * (hi - lo) : lo + fraction * (hi - lo);
  internal::remove_faces_by_centroid(tm, vpm, [&](const internal::Vec3& c) {
    return from_max ? c[axis] > cut : c[axis] < cut;
  });
}

/// \ingroup cgal_wm_attacks
/// Removes a ball around a random vertex (drawn from `Keyed_generator(seed)`): the radius is
/// the distance to the centre within which `fraction` of the vertices lie, and every face
/// whose centroid lies inside it is deleted.
/// \param tm the mesh, changed in place
/// \param fraction the fraction of the vertices inside the ball
/// \param seed the seed that draws the centre
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `0 <= fraction <= 1`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void crop_ball(TriangleMesh& tm, double fraction, std::uint64_t seed,
               const NamedParameters& np = CGAL::parameters::default_values())
{
  internal::require_parameter(fraction >= 0. && fraction <= 1., "crop_ball() takes a fraction in [0, 1]");
  const auto vpm = internal::attack_point_map(tm, np);
  const std::vector<internal::Vec3> p = internal::vertex_coordinates(tm, vpm);
  if (p.empty() || fraction == 0.) return;
  Keyed_generator g(seed);
  const internal::Vec3 centre = p[std::size_t(g.below(p.size()))];
  auto d2 = [&](const internal::Vec3& q) {
    return CGAL::square(q[0] - centre[0]) + CGAL::square(q[1] - centre[1]) + CGAL::square(q[2] - centre[2]);
  };
  std::vector<double> dist;
  for (const auto& q : p) dist.push_back(d2(q));
  const std::size_t k = std::min(p.size() - 1, std::size_t(fraction * double(p.size())));
  std::nth_element(dist.begin(), dist.begin() + std::ptrdiff_t(k), dist.end());
  const double r2 = fraction >= 1. ? std::numeric_limits<double>::infinity() : dist[k];
  internal::remove_faces_by_centroid(tm, vpm, [&](const internal::Vec3& c) { return d2(c) < r2; });
}

} // namespace cgal_wm

#endif // CGAL_WM_ATTACKS_CROPPING_H
