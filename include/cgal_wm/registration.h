// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_REGISTRATION_H
#define CGAL_WM_REGISTRATION_H

/// \file registration.h
/// Automatic similarity registration of a suspect onto the original (docs/algorithm.md §8):
/// initial alignments from surface moments and random rotations, screened cheaply against the
/// original's vertices, the best few tried against its surface, and the winner refined by a
/// trimmed point-to-plane ICP. The stages are in internal/registration_stages.h.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/geometry.h>
#include <cgal_wm/internal/geometry_parameters.h>
#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/internal/registration_stages.h>
#include <cgal_wm/similarity.h>

#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_registration Registration

/// \ingroup cgal_wm_registration
/// The defaults of the named parameters of `register_suspect()`, by name
/// (`registration_defaults.trim` …; `iterations` is that of `number_of_iterations`).
inline constexpr internal::Registration_settings registration_defaults{};

/// \ingroup cgal_wm_registration
/// The result of a registration.
struct Registration_result {
  /// Maps suspect coordinates into the original's frame.
  Similarity transform;
  /// RMS distance of the kept (untrimmed) pairs after registration, relative to the
  /// original's bounding-box diagonal.
  double residual = 0.;
  /// ICP iterations run from the best initial alignment.
  unsigned iterations = 0;
};

namespace internal {

template <typename NamedParameters>
Registration_settings registration_settings(const NamedParameters& np)
{
  namespace t = internal_np;
  const Registration_settings d = parameter_or(np, t::all_registration_settings, registration_defaults);
  return {parameter_or(np, t::trim, d.trim), parameter_or(np, t::final_trim, d.final_trim),
          parameter_or(np, t::tolerance, d.tolerance), parameter_or(np, t::trial_iterations, d.trial_iterations),
          parameter_or(np, CGAL::internal_np::number_of_iterations, d.iterations),
          parameter_or(np, t::screening_iterations, d.screening_iterations), parameter_or(np, t::max_points, d.max_points),
          parameter_or(np, t::trial_points, d.trial_points), parameter_or(np, t::random_rotations, d.random_rotations),
          parameter_or(np, t::screening_points, d.screening_points), parameter_or(np, t::candidates, d.candidates),
          parameter_or(np, t::number_of_threads, d.threads)};
}

// Vertex positions (as doubles) and faces of a mesh, in the order of vertices() and faces().
template <typename TriangleMesh, typename VertexPointMap>
void read_soup(const TriangleMesh& tm, const VertexPointMap& vpm, std::vector<Eigen::Vector3d>& points,
               std::vector<Face_indices>& faces_out)
{
  for (auto v : vertices(tm)) points.push_back(to_eigen(get(vpm, v)));
  faces_out = read_faces(tm, make_vertex_indices(tm));
}

// The stages of register_suspect() after the initial alignments `starts`: screening, trials
// and refinement of the suspect points `ps` against `target` (the original); `s0` is the
// scale estimate, `diag` the original's diagonal.
template <typename Target>
Registration_result register_points(const Target& target, const std::vector<Eigen::Vector3d>& ps,
                                    std::vector<Similarity> starts, double s0, double diag, const Registration_settings& o)
{
  const double min_motion = o.tolerance * diag;
  const auto screening_used = strided_subset(ps, std::min(o.screening_points, o.trial_points));
  const auto survivors = screen_alignments(target, starts, screening_used, o, s0, min_motion);

  const auto trial_used = strided_subset(ps, std::min(o.trial_points, o.max_points));
  const Icp_stage trial{&trial_used, Pairing::nearest_point, o.trim, s0, min_motion, o.trial_iterations};
  std::vector<Similarity> tried(survivors.size());
  std::vector<double> tried_e(survivors.size());
  parallel_for(survivors.size(), o.threads, [&](std::size_t i) {
    unsigned ran;
    tried[i] = icp(target, starts[survivors[i]], trial, tried_e[i], ran);
  });
  Similarity best;
  double best_e = std::numeric_limits<double>::infinity(), e;
  for (std::size_t i = 0; i < survivors.size(); ++i)
    if (tried_e[i] < best_e) {
      best_e = tried_e[i];
      best = tried[i];
    }

  // refinement: point-to-plane steps, converged with the ranking trim first, then without the
  // farthest `final_trim` of the pairs
  const auto all_used = strided_subset(ps, o.max_points);
  Icp_stage refine{&all_used, Pairing::nearest_point_and_normal, o.trim, s0, min_motion, o.iterations, o.threads};
  unsigned first = 0;
  best = icp(target, best, refine, e, first);
  refine.trim = o.final_trim;
  Registration_result r;
  r.transform = icp(target, best, refine, e, r.iterations);
  r.iterations += first;
  r.residual = std::sqrt(e) / diag;
  return r;
}

} // namespace internal

/// \ingroup cgal_wm_registration
/// Registers `suspect` onto `original` with a similarity (rotation, translation, uniform
/// scale), with no user input.
///
/// Stages: initial alignments (`internal::initial_alignments()`: the identity, then, about the
/// surface centroids with the ratio of the surfaces' RMS radii as scale, the 24 rotations
/// mapping the principal axes onto each other and `random_rotations` random ones); screening
/// (`internal::screen_alignments()`: `screening_iterations` rigid steps against the original's
/// nearest vertices on `screening_points` points); trials (`trial_iterations` point-to-point
/// steps against the surface on `trial_points` points for the identity and the `candidates`
/// best, the lowest energy wins); refinement (point-to-plane steps on `max_points` points,
/// first trimmed by `trim`, then by `final_trim`). An ICP step pairs every used suspect vertex
/// with its partner on the original, leaves out the farthest fraction of the pairs and fits;
/// the energy is the mean squared distance of the kept pairs. The scale stays within a factor
/// 2 of the moment estimate. The result is deterministic.
///
/// \tparam TriangleMesh a model of `FaceListGraph` (both meshes)
/// \param original the reference mesh
/// \param suspect the mesh to bring into the original's frame
/// \param np_original optional named parameters of the original and of the algorithm:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the original's points}
///     \cgalParamDefault{`get_const_property_map(CGAL::vertex_point\, original)`}
///   \cgalParamNEnd
///   \cgalParamNBegin{trim}
///     \cgalParamDescription{fraction of pairs left out while the alignments are ranked and in the first refinement\, so that cropped or added parts do not bias them}
///     \cgalParamDefault{0.1}
///   \cgalParamNEnd
///   \cgalParamNBegin{final_trim}
///     \cgalParamDescription{the same for the last refinement (on a marked copy the farthest pairs are the marks)}
///     \cgalParamDefault{0.5}
///   \cgalParamNEnd
///   \cgalParamNBegin{screening_iterations\, screening_points}
///     \cgalParamDescription{rigid steps and points of the screening}
///     \cgalParamDefault{6\, 100}
///   \cgalParamNEnd
///   \cgalParamNBegin{candidates}
///     \cgalParamDescription{alignments that go on to the trials (the identity among them)}
///     \cgalParamDefault{8}
///   \cgalParamNEnd
///   \cgalParamNBegin{trial_iterations\, trial_points}
///     \cgalParamDescription{steps and points of the trials}
///     \cgalParamDefault{8\, 1500}
///   \cgalParamNEnd
///   \cgalParamNBegin{random_rotations}
///     \cgalParamDescription{rotations drawn from a fixed seed besides the 24 axis alignments (for cropped copies\, whose axes moved)}
///     \cgalParamDefault{512}
///   \cgalParamNEnd
///   \cgalParamNBegin{number_of_iterations}
///     \cgalParamDescription{steps of each refinement at most}
///     \cgalParamDefault{100}
///   \cgalParamNEnd
///   \cgalParamNBegin{max_points}
///     \cgalParamDescription{suspect vertices used at most (an evenly strided subset)}
///     \cgalParamDefault{20000}
///   \cgalParamNEnd
///   \cgalParamNBegin{number_of_threads}
///     \cgalParamDescription{threads of the screening\, the trials and the refinement's searches; the result does not depend on it}
///     \cgalParamDefault{1}
///   \cgalParamNEnd
///   \cgalParamNBegin{tolerance}
///     \cgalParamDescription{a step moving the kept points by less than this fraction of the original's bounding-box diagonal (RMS) ends a stage}
///     \cgalParamDefault{1e-10}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \param np_suspect optional named parameters of the suspect:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the suspect's points}
///     \cgalParamDefault{`get_const_property_map(CGAL::vertex_point\, suspect)`}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \pre `0 <= trim < 1`, `0 <= final_trim < 1`
/// \throws Invalid_mesh_error for empty or zero-area meshes and non-finite coordinates
template <typename TriangleMesh, typename NamedParametersOriginal = CGAL::parameters::Default_named_parameters,
          typename NamedParametersSuspect = CGAL::parameters::Default_named_parameters>
Registration_result register_suspect(const TriangleMesh& original, const TriangleMesh& suspect,
                                     const NamedParametersOriginal& np_original = CGAL::parameters::default_values(),
                                     const NamedParametersSuspect& np_suspect = CGAL::parameters::default_values())
{
  using namespace internal;
  const Registration_settings o = registration_settings(np_original);
  const auto [vpm_original, vpm_suspect] =
      checked_point_maps(original, np_original, "the original", suspect, np_suspect, "the suspect");
  std::vector<Eigen::Vector3d> po, ps;
  std::vector<Face_indices> fo, fs;
  read_soup(original, vpm_original, po, fo);
  read_soup(suspect, vpm_suspect, ps, fs);
  if (po.empty() || ps.empty()) throw Invalid_mesh_error("cgal_wm: cannot register an empty mesh");
  const Surface_moments mo = surface_moments(po, fo), ms = surface_moments(ps, fs);
  const double diag = diagonal_of(bbox_of(original, vpm_original));
  // scale estimate from the RMS radii of the surfaces; ICP may move it by a factor 2 at most
  const double s0 = std::sqrt(mo.covariance.trace() / std::max(ms.covariance.trace(), std::numeric_limits<double>::min()));
  const Registration_target<TriangleMesh, std::remove_const_t<decltype(vpm_original)>> target(original, vpm_original);

  return register_points(target, ps, initial_alignments(mo, ms, s0, o.random_rotations), s0, diag, o);
}

/// \ingroup cgal_wm_registration
/// Registers a suspect that is only a point set (a point cloud, or a file whose faces could
/// not be used) onto `original`, as register_suspect() registers a mesh. With no faces, the
/// suspect's moments are those of its points, each weighing the same; since a point set may
/// sample the surface evenly or as the original's vertices do, the initial alignments are made
/// twice, against the original's surface moments and against the moments of its vertices.
/// The stages after them are register_suspect()'s.
///
/// \tparam TriangleMesh a model of `FaceListGraph`
/// \tparam PointRange a range of CGAL points of any kernel
/// \param original the reference mesh
/// \param points the suspect's points
/// \param np_original optional named parameters of the original and of the algorithm: those of
///   register_suspect(), with the same defaults
/// \pre the parameters' preconditions of register_suspect()
/// \throws Invalid_mesh_error for an empty point set, non-finite coordinates or an original of
///   zero area
template <typename TriangleMesh, typename PointRange,
          typename NamedParametersOriginal = CGAL::parameters::Default_named_parameters>
Registration_result register_suspect_points(const TriangleMesh& original, const PointRange& points,
                                            const NamedParametersOriginal& np_original = CGAL::parameters::default_values())
{
  using namespace internal;
  const Registration_settings o = registration_settings(np_original);
  const auto vpm_original = point_map_of(original, np_original);
  check_finite_coordinates(original, vpm_original, "the original");
  std::vector<Eigen::Vector3d> po, ps;
  std::vector<Face_indices> fo;
  read_soup(original, vpm_original, po, fo);
  for (const auto& p : points) {
    ps.push_back(to_eigen(p));
    if (!ps.back().allFinite())
      throw Invalid_mesh_error("cgal_wm: the suspect has a point with a non-finite coordinate");
  }
  if (po.empty() || ps.empty()) throw Invalid_mesh_error("cgal_wm: cannot register an empty mesh or point set");
  const Surface_moments mo = surface_moments(po, fo), mv = point_moments(po), ms = point_moments(ps);
  const double diag = diagonal_of(bbox_of(original, vpm_original));
  auto scale = [&](const Surface_moments& m) {
    return std::sqrt(m.covariance.trace() / std::max(ms.covariance.trace(), std::numeric_limits<double>::min()));
  };
  const double s0 = scale(mo);
  std::vector<Similarity> starts = initial_alignments(mo, ms, s0, o.random_rotations);
  const std::vector<Similarity> by_vertices = initial_alignments(mv, ms, scale(mv), o.random_rotations);
  starts.insert(starts.end(), by_vertices.begin() + 1, by_vertices.end()); // one identity is enough
  const Registration_target<TriangleMesh, std::remove_const_t<decltype(vpm_original)>> target(original, vpm_original);
  return register_points(target, ps, std::move(starts), s0, diag, o);
}

} // namespace cgal_wm

#endif // CGAL_WM_REGISTRATION_H
