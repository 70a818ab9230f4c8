// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_ATTACKS_NOISE_H
#define CGAL_WM_ATTACKS_NOISE_H

/// \file attacks/noise.h
/// Additive noise and coordinate quantization. Noise is drawn from `Keyed_generator(seed)`,
/// vertex by vertex in the order of `vertices(tm)`, x then y then z, so a seed fixes the
/// result. None of them changes the connectivity.

#include <cgal_wm/internal/attack_utils.h>
#include <cgal_wm/random.h>

#include <CGAL/Named_function_parameters.h>

#include <cmath>
#include <cstdint>
#include <vector>

namespace cgal_wm {

namespace internal {

// Adds uniform noise in [-a, a] to every coordinate of `p`, drawn from Keyed_generator(seed)
// point by point, x then y then z.
inline void add_uniform_noise_to(std::vector<Vec3>& p, double a, std::uint64_t seed)
{
  Keyed_generator g(seed);
  for (auto& q : p)
    for (int i = 0; i < 3; ++i) q[i] += a * (2. * g.uniform01() - 1.);
}

// Reads the coordinates of `tm` through the vertex point map of `np`, lets `f` change them
// (a `std::vector<Vec3>` in the order of `vertices(tm)`) and writes them back.
template <typename TriangleMesh, typename NamedParameters, typename Transform>
void transform_coordinates(TriangleMesh& tm, const NamedParameters& np, const Transform& f)
{
  const auto vpm = attack_point_map(tm, np);
  std::vector<Vec3> p = vertex_coordinates(tm, vpm);
  f(p);
  put_coordinates(tm, vpm, p);
}

} // namespace internal

/// \ingroup cgal_wm_attacks
/// The paper's noise: independent uniform noise in `[-amplitude, amplitude] * largest_side`
/// on every coordinate of every vertex, where `largest_side` is the largest side of the
/// mesh's bounding box (Table 1 uses `amplitude = 0.0045`, its combined chain 0.002).
/// \param tm the mesh, changed in place
/// \param amplitude the noise amplitude, a fraction of the largest bounding-box side
/// \param seed the seed of the noise
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `0 <= amplitude <= 1`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void add_uniform_noise(TriangleMesh& tm, double amplitude, std::uint64_t seed,
                       const NamedParameters& np = CGAL::parameters::default_values())
{
  internal::require_parameter(amplitude >= 0. && amplitude <= 1., "add_uniform_noise() takes an amplitude in [0, 1]");
  internal::transform_coordinates(tm, np, [&](std::vector<internal::Vec3>& p) {
    internal::add_uniform_noise_to(p, amplitude * internal::largest_side(internal::coordinates_bbox(p)), seed);
  });
}

/// \ingroup cgal_wm_attacks
/// The noise of Wang, Lavoué, Denis and Baskurt's benchmark (SMI 2010): every coordinate of
/// every vertex gets independent uniform noise in `[-amplitude, amplitude] * d`, where `d` is
/// the mean distance of the vertices to their centroid. The benchmark uses `amplitude` =
/// 0.0005, 0.001, 0.003 and 0.005 (0.05 % to 0.5 %).
/// \param tm the mesh, changed in place
/// \param amplitude the noise amplitude, a fraction of the mean vertex-centroid distance
/// \param seed the seed of the noise
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `0 <= amplitude <= 1`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void add_centroid_noise(TriangleMesh& tm, double amplitude, std::uint64_t seed,
                        const NamedParameters& np = CGAL::parameters::default_values())
{
  internal::require_parameter(amplitude >= 0. && amplitude <= 1., "add_centroid_noise() takes an amplitude in [0, 1]");
  internal::transform_coordinates(tm, np, [&](std::vector<internal::Vec3>& p) {
    if (p.empty()) return;
    internal::Vec3 c{{0., 0., 0.}};
    for (const auto& q : p)
      for (int i = 0; i < 3; ++i) c[i] += q[i] / double(p.size());
    double d = 0.;
    for (const auto& q : p)
      d += std::sqrt(CGAL::square(q[0] - c[0]) + CGAL::square(q[1] - c[1]) + CGAL::square(q[2] - c[2]));
    internal::add_uniform_noise_to(p, amplitude * d / double(p.size()), seed);
  });
}

/// \ingroup cgal_wm_attacks
/// Independent Gaussian noise of standard deviation `sigma * diagonal` on every coordinate,
/// `diagonal` being the bounding-box diagonal (Box–Muller on `Keyed_generator(seed)`).
/// \param tm the mesh, changed in place
/// \param sigma the standard deviation, a fraction of the bounding-box diagonal
/// \param seed the seed of the noise
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `0 <= sigma <= 1`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void add_gaussian_noise(TriangleMesh& tm, double sigma, std::uint64_t seed,
                        const NamedParameters& np = CGAL::parameters::default_values())
{
  internal::require_parameter(sigma >= 0. && sigma <= 1., "add_gaussian_noise() takes sigma in [0, 1]");
  internal::transform_coordinates(tm, np, [&](std::vector<internal::Vec3>& p) {
    const double s = sigma * internal::diagonal(internal::coordinates_bbox(p));
    Keyed_generator g(seed);
    const double two_pi = 6.283185307179586476925;
    for (auto& q : p)
      for (int i = 0; i < 3; ++i) {
        const double u = 1. - g.uniform01(), v = g.uniform01(); // u in (0, 1]
        q[i] += s * std::sqrt(-2. * std::log(u)) * std::cos(two_pi * v);
      }
  });
}

/// \ingroup cgal_wm_attacks
/// Coordinate quantization as in Wang et al.'s benchmark: each coordinate is rounded to the
/// nearest of `2^bits` evenly spaced values spanning the bounding box along its axis (the
/// benchmark uses 11, 10, 9, 8 and 7 bits). Deterministic.
/// \param tm the mesh, changed in place
/// \param bits bits per coordinate
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `1 <= bits <= 30`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void quantize_coordinates(TriangleMesh& tm, unsigned bits, const NamedParameters& np = CGAL::parameters::default_values())
{
  internal::require_parameter(bits >= 1 && bits <= 30, "quantize_coordinates() takes 1 to 30 bits");
  internal::transform_coordinates(tm, np, [&](std::vector<internal::Vec3>& p) {
    const CGAL::Bbox_3 b = internal::coordinates_bbox(p);
    const double cells = double((1u << bits) - 1u);
    for (auto& q : p)
      for (int i = 0; i < 3; ++i) {
        const double lo = b.min(i), extent = b.max(i) - b.min(i);
        if (extent > 0.) q[i] = lo + std::round((q[i] - lo) / extent * cells) / cells * extent;
      }
  });
}

} // namespace cgal_wm

#endif // CGAL_WM_ATTACKS_NOISE_H
