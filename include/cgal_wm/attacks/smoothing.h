// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_ATTACKS_SMOOTHING_H
#define CGAL_WM_ATTACKS_SMOOTHING_H

/// \file attacks/smoothing.h
/// Low-pass and high-pass attacks: uniform and cotangent Laplacian and Taubin smoothing, the paper's
/// single-resolution filtering and enhancement (Guskov relaxation sweeps) and its
/// multiresolution filtering and enhancement on a pyramid the attacker builds from the copy.
/// None of them changes the connectivity; all are deterministic (no seed).

#include <cgal_wm/internal/attack_utils.h>
#include <cgal_wm/internal/linear_filters.h>
#include <cgal_wm/pyramid.h>
#include <cgal_wm/relaxation.h>

#include <CGAL/Named_function_parameters.h>

#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_attacks
/// Uniform ("umbrella") Laplacian smoothing: `iterations` simultaneous steps
/// `p_i <- p_i + lambda * (mean of the neighbours of i - p_i)` on every vertex, border
/// vertices included. It shrinks the mesh, unlike `relax_mesh()`, which follows the
/// non-uniform relaxation of the pyramid. Wang et al.'s benchmark (SMI 2010) uses
/// `lambda = 0.03` with 5, 10, 30 and 50 iterations; a strong pipeline smoothing is
/// `lambda = 0.5` with 15.
/// \tparam TriangleMesh a model of `FaceListGraph` and `EdgeListGraph`
/// \param tm the mesh, changed in place
/// \param lambda the step
/// \param iterations the number of steps
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `0 <= lambda <= 1`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void laplacian_smooth(TriangleMesh& tm, double lambda, unsigned iterations,
                      const NamedParameters& np = CGAL::parameters::default_values())
{
  internal::require_parameter(lambda >= 0. && lambda <= 1., "laplacian_smooth() takes lambda in [0, 1]");
  internal::umbrella_steps(tm, internal::attack_point_map(tm, np), {lambda}, iterations);
}

/// \ingroup cgal_wm_attacks
/// Taubin's λ|μ smoothing with uniform weights: `steps` times an umbrella step of factor
/// `lambda` followed by one of factor `mu` (negative), which smooths without the shrinkage of
/// plain Laplacian smoothing. Taubin's usual pair is `lambda = 0.5`, `mu = -0.53`.
/// \param tm the mesh, changed in place
/// \param steps the number of lambda-mu pairs
/// \param lambda the shrinking step
/// \param mu the inflating step (negative)
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `0 < lambda <= 1` and `-1 <= mu < -lambda`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void taubin_smooth(TriangleMesh& tm, unsigned steps, double lambda = 0.5, double mu = -0.53,
                   const NamedParameters& np = CGAL::parameters::default_values())
{
  internal::require_parameter(lambda > 0. && lambda <= 1. && mu >= -1. && mu < -lambda,
                              "taubin_smooth() takes 0 < lambda <= 1 and -1 <= mu < -lambda");
  internal::umbrella_steps(tm, internal::attack_point_map(tm, np), {lambda, mu}, steps);
}

/// \ingroup cgal_wm_attacks
/// Cotangent-weighted Laplacian smoothing, as modelling tools do it (MeshLab's "Laplacian
/// Smooth" with cotangent weighting is close to `lambda = 0.9`, 3 steps): `iterations`
/// simultaneous steps `p_i <- p_i + lambda * (sum_j w_ij p_j / sum_j w_ij - p_i)`, with
/// `w_ij = cot(alpha_ij) + cot(beta_ij)` of the angles opposite edge ij, recomputed from the
/// current geometry before every step. Such a step moves vertices mostly along the normal (a
/// mean-curvature flow), where the uniform step also slides them. A border vertex moves along
/// the outline, by `lambda / 2` towards the mean of its border neighbours (VCG's Laplacian
/// smoothing moves the border half as far as the inside); a vertex whose weights do not sum
/// to a positive value uses uniform weights.
/// \tparam TriangleMesh a model of `FaceListGraph`
/// \param tm the triangle mesh, changed in place
/// \param lambda the step
/// \param iterations the number of steps
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `tm` is a triangle mesh and `0 <= lambda <= 1`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void cotangent_smooth(TriangleMesh& tm, double lambda, unsigned iterations,
                      const NamedParameters& np = CGAL::parameters::default_values())
{
  internal::require_parameter(lambda >= 0. && lambda <= 1., "cotangent_smooth() takes lambda in [0, 1]");
  const auto vpm = internal::attack_point_map(tm, np);
  const std::vector<internal::Face_indices> faces = internal::read_faces(tm, internal::make_vertex_indices(tm));
  const std::vector<internal::Vec3> p0 = internal::vertex_coordinates(tm, vpm);
  internal::Vertex_adjacency adj = internal::vertex_adjacency(p0.size(), faces);
  std::vector<double> x, tmp;
  for (const auto& q : p0) x.insert(x.end(), q.begin(), q.end());
  for (unsigned it = 0; it < iterations; ++it) {
    adj.cotangent = internal::weighted_rows(adj, faces, &x, internal::cotangent_border_scale);
    internal::weighted_step(adj, adj.cotangent, lambda, x, 3, false, tmp);
  }
  std::vector<internal::Vec3> p(p0.size());
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = {{x[3 * i], x[3 * i + 1], x[3 * i + 2]}};
  internal::put_coordinates(tm, vpm, p);
}

/// \ingroup cgal_wm_attacks
/// The paper's single-resolution filtering and enhancement: `steps` Guskov relaxation sweeps
/// of every vertex (`relax_mesh()` with its defaults) give a smoothed mesh `r`, and every
/// vertex becomes `r + factor * (p - r)`. `factor = 0` is the filtering (Table 1: 15 steps),
/// `factor = 2` the enhancement (the details doubled after 15 steps).
/// \param tm the mesh, changed in place
/// \param steps relaxation sweeps
/// \param factor the detail factor
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `tm` is a triangle mesh and `factor` is finite and in `[0, 10]`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void relaxation_filter(TriangleMesh& tm, unsigned steps, double factor,
                       const NamedParameters& np = CGAL::parameters::default_values())
{
  internal::require_parameter(factor >= 0. && factor <= 10., "relaxation_filter() takes a factor in [0, 10]");
  const auto vpm = internal::attack_point_map(tm, np);
  const std::vector<internal::Vec3> before = internal::vertex_coordinates(tm, vpm);
  relax_mesh(tm, CGAL::parameters::number_of_iterations(steps).vertex_point_map(vpm));
  std::vector<internal::Vec3> p = internal::vertex_coordinates(tm, vpm);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int c = 0; c < 3; ++c) p[i][c] += factor * (before[i][c] - p[i][c]);
  internal::put_coordinates(tm, vpm, p);
}

/// \ingroup cgal_wm_attacks
/// The paper's multiresolution filtering and enhancement, done as an attacker would: a
/// pyramid of the copy itself (`build_pyramid()` with its defaults) down to
/// `coarse_fraction` of its vertices, every detail between that level and the finest
/// multiplied by `factor` (`scale_details()`), and the copy resynthesised. Table 1 works on
/// the details of levels 1269 < n <= 6769 of a 6769-vertex model, i.e. `coarse_fraction =
/// 0.1875`, with `factor = 0` (filtering) and `factor = 2` (enhancement). The pyramid's
/// collapse filters may stop it above the requested level; it then works from the coarsest
/// level reached.
/// \param tm the mesh, changed in place
/// \param coarse_fraction the coarsest level, a fraction of the vertex count
/// \param factor the detail factor
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `0 < coarse_fraction < 1`, `0 <= factor <= 10`, and `tm` is a manifold triangle mesh
///   without isolated vertices (`build_pyramid()`'s preconditions)
/// \throws Error (or `Invalid_mesh_error` from `build_pyramid()`) otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void multiresolution_filter(TriangleMesh& tm, double coarse_fraction, double factor,
                            const NamedParameters& np = CGAL::parameters::default_values())
{
  internal::require_parameter(coarse_fraction > 0. && coarse_fraction < 1.,
                              "multiresolution_filter() takes a coarse fraction in (0, 1)");
  internal::require_parameter(factor >= 0. && factor <= 10., "multiresolution_filter() takes a factor in [0, 10]");
  const auto vpm = internal::attack_point_map(tm, np);
  const std::size_t n = static_cast<std::size_t>(std::distance(vertices(tm).first, vertices(tm).second));
  const std::size_t coarse = std::max<std::size_t>(1, std::size_t(coarse_fraction * double(n)));
  const auto pyr = build_pyramid(tm, coarse, CGAL::parameters::vertex_point_map(vpm));
  const auto out = scale_details(pyr, pyr.original_positions(), factor, pyr.coarse_vertex_count(), n);
  std::vector<internal::Vec3> p;
  for (const auto& q : out) p.push_back(internal::as_vec3(q));
  internal::put_coordinates(tm, vpm, p);
}

} // namespace cgal_wm

#endif // CGAL_WM_ATTACKS_SMOOTHING_H
