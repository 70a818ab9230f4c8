// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_RESAMPLING_H
#define CGAL_WM_RESAMPLING_H

/// \file resampling.h
/// Resampling of a registered suspect onto the original's connectivity (docs/algorithm.md §9):
/// matched vertices keep the suspect's positions, the others are projected onto the suspect's
/// surface and relaxed with springs of the original's edge vectors, and vertices too far from
/// the suspect (cropped away) are reported missing, so that their bits count as erasures. The
/// stages are in internal/resampling_stages.h.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/geometry.h>
#include <cgal_wm/internal/geometry_parameters.h>
#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/internal/resampling_stages.h>

#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <algorithm>
#include <type_traits>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_resampling Resampling

/// \ingroup cgal_wm_resampling
/// The defaults of the named parameters of `resample_onto_original()`, by name
/// (`resampling_defaults.match_fraction` …).
inline constexpr internal::Resampling_settings resampling_defaults{};

namespace internal {

template <typename NamedParameters>
Resampling_settings resampling_settings(const NamedParameters& np)
{
  namespace t = internal_np;
  const Resampling_settings d = parameter_or(np, t::all_resampling_settings, resampling_defaults);
  return {parameter_or(np, t::match_fraction, d.match_fraction),
          parameter_or(np, t::neighborhood_match_fraction, d.neighborhood_match_fraction),
          parameter_or(np, t::missing_edges, d.missing_edges), parameter_or(np, t::deformation_weight, d.deformation_weight),
          parameter_or(np, t::tangential_weight, d.tangential_weight),
          parameter_or(np, t::projection_rounds, d.projection_rounds), parameter_or(np, t::cg_iterations, d.cg_iterations),
          parameter_or(np, t::number_of_threads, d.threads)};
}

} // namespace internal

/// \ingroup cgal_wm_resampling
/// One position per original vertex, and what happened to each.
template <typename Point>
struct Resampling_result {
  /// Positions in the original's vertex order.
  std::vector<Point> positions;
  /// 1 for a vertex with no counterpart on the suspect (it keeps the original position).
  std::vector<char> missing;
  std::size_t matched = 0;   ///< vertices taken from the suspect unchanged
  std::size_t projected = 0; ///< vertices projected onto the suspect and relaxed
  std::size_t missing_count = 0; ///< vertices with no counterpart (`missing`)
};

/// \ingroup cgal_wm_resampling
/// Resamples `suspect` (already registered into the original's frame) onto the connectivity
/// of `original`: one position per original vertex, in the order of `vertices(original)`.
///
/// Stages: matching (`internal::match_nearest_vertices()`: each original vertex claims its
/// nearest suspect vertex, found by index in a k-d tree, within `neighborhood_match_fraction`
/// of its mean edge length; a suspect vertex claimed twice goes to the closer claim);
/// confirmation (`internal::confirm_loose_matches()`: a claim beyond `match_fraction` stands
/// only when the neighbourhoods agree: same degree, three quarters of the suspect vertex's
/// neighbours claimed by the original vertex's neighbours; this keeps noisy copies of a vertex
/// and rejects the relocated vertex of a full-edge collapse); projection
/// (`internal::project_unmatched()`: the rest go to their nearest point on the suspect, or are
/// missing beyond `missing_edges` mean edge lengths); relaxation
/// (`internal::relax_projected()`: the projected vertices minimise
/// Σ |N_i (x_i − c_i)|² + c_d Σ_edges |(x_i − x_j) − (o_i − o_j)|², with
/// N = n nᵀ + t (I − n nᵀ), c_d = `deformation_weight`, t = `tangential_weight`).
///
/// \tparam TriangleMesh a model of `FaceListGraph` (both meshes)
/// \param original the mesh whose connectivity the result has
/// \param suspect the registered copy
/// \param np_original optional named parameters of the original and of the algorithm:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the original's points}
///     \cgalParamDefault{`get_const_property_map(CGAL::vertex_point\, original)`}
///   \cgalParamNEnd
///   \cgalParamNBegin{match_fraction}
///     \cgalParamDescription{a claim closer than this fraction of the original vertex's mean edge length is matched outright}
///     \cgalParamDefault{0.1}
///   \cgalParamNEnd
///   \cgalParamNBegin{neighborhood_match_fraction}
///     \cgalParamDescription{a claim up to this fraction is matched when the neighbourhoods agree}
///     \cgalParamDefault{0.5}
///   \cgalParamNEnd
///   \cgalParamNBegin{missing_edges}
///     \cgalParamDescription{an unmatched vertex farther than this many mean edge lengths from the suspect is missing}
///     \cgalParamDefault{2}
///   \cgalParamNEnd
///   \cgalParamNBegin{deformation_weight}
///     \cgalParamDescription{c_d\, the spring weight against the data term (the paper's 1e-3 pins vertices to their projections\, which lack the tangential part of the mark)}
///     \cgalParamDefault{100}
///   \cgalParamNEnd
///   \cgalParamNBegin{tangential_weight}
///     \cgalParamDescription{t\, the weight of the tangential offset from the nearest point relative to the normal one}
///     \cgalParamDefault{0.01}
///   \cgalParamNEnd
///   \cgalParamNBegin{projection_rounds}
///     \cgalParamDescription{rounds of nearest points and solve}
///     \cgalParamDefault{1}
///   \cgalParamNEnd
///   \cgalParamNBegin{cg_iterations}
///     \cgalParamDescription{conjugate-gradient iterations at most per round}
///     \cgalParamDefault{500}
///   \cgalParamNEnd
///   \cgalParamNBegin{number_of_threads}
///     \cgalParamDescription{threads of the nearest-vertex and nearest-point searches; the result does not depend on it}
///     \cgalParamDefault{1}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \param np_suspect optional named parameters of the suspect:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the suspect's points (same point type as the original's)}
///     \cgalParamDefault{`get_const_property_map(CGAL::vertex_point\, suspect)`}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \throws Invalid_mesh_error for an original the library cannot take (see
///   `internal::check_input_mesh()`), a suspect with no faces, or non-finite coordinates
template <typename TriangleMesh, typename NamedParametersOriginal = CGAL::parameters::Default_named_parameters,
          typename NamedParametersSuspect = CGAL::parameters::Default_named_parameters>
auto resample_onto_original(const TriangleMesh& original, const TriangleMesh& suspect,
                            const NamedParametersOriginal& np_original = CGAL::parameters::default_values(),
                            const NamedParametersSuspect& np_suspect = CGAL::parameters::default_values())
{
  internal::check_input_mesh(original, internal::point_map_of(original, np_original));
  if (faces(suspect).first == faces(suspect).second) throw Invalid_mesh_error("cgal_wm: the suspect has no faces");
  const internal::Resampling_settings o = internal::resampling_settings(np_original);
  const auto [vpm_original, vpm_suspect] =
      internal::checked_point_maps(original, np_original, "the original", suspect, np_suspect, "the suspect");
  using Vpm_suspect = std::remove_const_t<decltype(vpm_suspect)>;
  using Point = typename boost::property_traits<std::remove_const_t<decltype(vpm_original)>>::value_type;
  const auto vim = internal::make_vertex_indices(original);
  const std::vector<Point> po = internal::point_vector(original, vpm_original);
  const std::vector<Point> ps = internal::point_vector(suspect, vpm_suspect);
  const internal::Edge_lengths L = internal::edge_lengths(original, vim, po);

  internal::Vertex_matches m =
      internal::match_nearest_vertices(po, ps, L, std::max(o.match_fraction, o.neighborhood_match_fraction), o.threads);
  if (o.neighborhood_match_fraction > o.match_fraction)
    internal::confirm_loose_matches(m, internal::one_rings(original, vim),
                                    internal::one_rings(suspect, internal::make_vertex_indices(suspect)), L,
                                    o.match_fraction);

  internal::Face_tree<TriangleMesh, Vpm_suspect> surface(faces(suspect).first, faces(suspect).second, suspect,
                                                         vpm_suspect);
  internal::finish_distance_tree(surface);
  Resampling_result<Point> r;
  std::vector<char> fixed;
  if (internal::project_unmatched(po, ps, m, surface, o.missing_edges * L.mean, r, fixed, o.threads) > 0)
    internal::relax_projected(po, L, fixed, surface, suspect, vpm_suspect, o, r.positions);
  return r;
}

/// \ingroup cgal_wm_resampling
/// The resampling of a suspect that is only a point set (registered into the original's frame):
/// with no surface to project onto, an original vertex either takes a point or is missing.
/// Every original vertex claims its nearest point within `neighborhood_match_fraction` of its
/// mean edge length (the matching stage of resample_onto_original(), without the
/// neighbourhood test a point set cannot take); a point claimed twice goes to the closer claim.
/// The other vertices are missing and keep the original's position. `projected` is 0.
///
/// \tparam TriangleMesh a model of `FaceListGraph`
/// \tparam PointRange a range of points of the original's point type
/// \param original the mesh whose connectivity the result has
/// \param points the registered suspect points
/// \param np_original optional named parameters: `vertex_point_map`,
///   `neighborhood_match_fraction` and `number_of_threads` as for resample_onto_original()
/// \throws Invalid_mesh_error for an original the library cannot take, or non-finite coordinates
template <typename TriangleMesh, typename PointRange,
          typename NamedParametersOriginal = CGAL::parameters::Default_named_parameters>
auto match_points_onto_original(const TriangleMesh& original, const PointRange& points,
                                const NamedParametersOriginal& np_original = CGAL::parameters::default_values())
{
  const auto vpm_original = internal::point_map_of(original, np_original);
  internal::check_input_mesh(original, vpm_original);
  const internal::Resampling_settings o = internal::resampling_settings(np_original);
  using Point = typename boost::property_traits<std::remove_const_t<decltype(vpm_original)>>::value_type;
  const auto vim = internal::make_vertex_indices(original);
  const std::vector<Point> po = internal::point_vector(original, vpm_original);
  std::vector<Point> ps;
  for (const auto& p : points) {
    ps.push_back(Point(p.x(), p.y(), p.z()));
    if (!internal::to_eigen(ps.back()).allFinite())
      throw Invalid_mesh_error("cgal_wm: the suspect has a point with a non-finite coordinate");
  }
  Resampling_result<Point> r;
  r.positions = po;
  r.missing.assign(po.size(), 1);
  r.missing_count = po.size();
  if (ps.empty()) return r;
  const internal::Vertex_matches m =
      internal::match_nearest_vertices(po, ps, internal::edge_lengths(original, vim, po), o.neighborhood_match_fraction,
                                       o.threads);
  for (std::size_t i = 0; i < po.size(); ++i)
    if (m.claim[i] != internal::no_vertex) {
      r.positions[i] = ps[m.claim[i]];
      r.missing[i] = 0;
      ++r.matched;
    }
  r.missing_count = po.size() - r.matched;
  return r;
}

} // namespace cgal_wm

#endif // CGAL_WM_RESAMPLING_H
