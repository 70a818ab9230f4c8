// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_COPY_ALIGNMENT_H
#define CGAL_WM_COPY_ALIGNMENT_H

/// \file copy_alignment.h
/// Bringing any copy into the original's frame and connectivity before extraction
/// (docs/algorithm.md §5): a copy with the original's connectivity is registered from its
/// vertex correspondences (`fit_similarity_trimmed()`), any other one by
/// register_suspect() and then resampled onto the original (resample_onto_original()).

#include <cgal_wm/defaults.h>
#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/geometry.h>
#include <cgal_wm/pyramid.h>
#include <cgal_wm/registration.h>
#include <cgal_wm/resampling.h>
#include <cgal_wm/similarity.h>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// What copy detection may do to bring a suspect into the original's frame and connectivity,
/// and the parameters of the stages it runs. A plain struct: `Watermark_detector::detect_copy()`
/// and `align_copy()` take it, detect_watermark() fills it from its named parameters.
struct Copy_detection_options {
  /// Register the suspect onto the original (similarity) unless it is already in the
  /// original's frame: same connectivity and an RMS vertex distance to the original below
  /// `in_frame_distance` of the diagonal. Default true.
  bool registration = true;
  /// See `registration`. Default `defaults::in_frame_distance` (0.01).
  double in_frame_distance = defaults::in_frame_distance;
  /// Resample a suspect whose connectivity differs from the original's. Default true.
  bool resampling = true;
  /// Fraction of the vertex pairs left out of the similarity fit of a suspect with the
  /// original's connectivity (see `fit_similarity_trimmed()`). Default
  /// `registration_defaults.final_trim`.
  double correspondence_trim = registration_defaults.final_trim;
  /// The named parameters register_suspect() runs with on a suspect of another connectivity,
  /// field by field (`registration_parameters.trim`, ...; `iterations` is
  /// `number_of_iterations`, `threads` is `number_of_threads`). Default `registration_defaults`.
  internal::Registration_settings registration_parameters = registration_defaults;
  /// The named parameters resample_onto_original() runs with, field by field (`threads` is
  /// `number_of_threads`). Default `resampling_defaults`.
  internal::Resampling_settings resampling_parameters = resampling_defaults;
};

/// \ingroup cgal_wm_watermark
/// A suspect in the original's frame and connectivity, and how it got there.
template <typename Point>
struct Copy_alignment {
  std::vector<Point> positions;   ///< one per original vertex
  std::vector<char> missing;      ///< one flag per original vertex when resampled, else empty
  /// The suspect's own vertices in the original's frame when resampled (else empty): what
  /// observe_on_surface() reads.
  std::vector<Point> suspect_points;
  bool registered = false;        ///< a similarity was applied
  Similarity transform;           ///< suspect -> original frame (identity if not registered)
  double registration_residual = 0.; ///< RMS residual / diagonal of the registration
  bool resampled = false;         ///< resampled onto the original's connectivity
  std::size_t matched = 0;        ///< vertices taken from the suspect when resampled
  std::size_t projected = 0;      ///< vertices projected onto the suspect when resampled
  std::size_t missing_count = 0;  ///< vertices the suspect lacks
  double registration_seconds = 0.; ///< time of the registration stage
  double resampling_seconds = 0.;   ///< time of the resampling stage
};

namespace internal {

// The named parameter that carries all the settings `s` of a stage at once.
inline auto with_all_settings(const Registration_settings& s)
{
  return CGAL::Named_function_parameters<Registration_settings, internal_np::all_registration_settings_t>(s);
}
inline auto with_all_settings(const Resampling_settings& s)
{
  return CGAL::Named_function_parameters<Resampling_settings, internal_np::all_resampling_settings_t>(s);
}

template <typename Point, typename Range>
std::vector<Point> to_points(const Range& points)
{
  std::vector<Point> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(to_double_point<Point>(p));
  return out;
}

// Registers `work` onto the original in place (unless it is in the original's frame).
template <typename Kernel, typename TriangleMesh, typename Point>
void register_copy(const Mesh_pyramid<Kernel>& pyramid, const TriangleMesh& original, TriangleMesh& work, bool same,
                   double diagonal, const Copy_detection_options& o, Copy_alignment<Point>& a)
{
  bool in_frame = false;
  if (same) {
    const auto sp = get_positions(work);
    const auto& op = pyramid.original_positions();
    double sum = 0.;
    for (std::size_t i = 0; i < op.size(); ++i) sum += CGAL::to_double(CGAL::squared_distance(sp[i], op[i]));
    in_frame = std::sqrt(sum / double(op.size())) < o.in_frame_distance * diagonal;
  }
  if (!o.registration || in_frame) return;
  if (same) {
    // Vertex i of the suspect is vertex i of the original: fit the similarity to those pairs
    // rather than to nearest points, which noise biases near sharp edges.
    const auto fit = fit_similarity_trimmed(to_eigen(get_positions(work)), to_eigen(pyramid.original_positions()),
                                            std::clamp(o.correspondence_trim, 0., 0.9));
    a.transform = fit.transform;
    a.registration_residual = fit.rms / diagonal;
  } else {
    const auto reg = register_suspect(original, work, with_all_settings(o.registration_parameters));
    a.transform = reg.transform;
    a.registration_residual = reg.residual;
  }
  apply_similarity(work, a.transform);
  a.registered = true;
}

// align_copy(), calling `between()` once registration is done when a resampling follows (the
// detector starts there what does not depend on the suspect, while resampling leaves cores
// idle); a copy of the original's connectivity is not resampled and `between()` is not called.
template <typename Kernel, typename TriangleMesh, typename Between>
Copy_alignment<typename Kernel::Point_3> align_copy_staged(const Mesh_pyramid<Kernel>& pyramid, const TriangleMesh& original,
                                                           const TriangleMesh& suspect, double diagonal,
                                                           const Copy_detection_options& o, const Between& between)
{
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  bool same = true;
  try {
    check_same_connectivity(pyramid, suspect);
  } catch (const Mismatch_error&) {
    same = false;
  }
  if (!same && !o.resampling)
    throw Mismatch_error("cgal_wm: the suspect does not have the original's connectivity and resampling is off");
  Copy_alignment<typename Kernel::Point_3> a;
  TriangleMesh work = suspect;
  auto t0 = Clock::now();
  internal::register_copy(pyramid, original, work, same, diagonal, o, a);
  a.registration_seconds = since(t0);
  if (!same) between();
  t0 = Clock::now();
  if (same) {
    a.positions = internal::to_points<typename Kernel::Point_3>(get_positions(work));
  } else {
    const auto rs = resample_onto_original(original, work, internal::with_all_settings(o.resampling_parameters));
    a.positions = internal::to_points<typename Kernel::Point_3>(rs.positions);
    a.missing = rs.missing;
    a.matched = rs.matched;
    a.projected = rs.projected;
    a.missing_count = rs.missing_count;
    a.suspect_points = internal::to_points<typename Kernel::Point_3>(get_positions(work));
    a.resampled = true;
  }
  a.resampling_seconds = since(t0);
  return a;
}

} // namespace internal

/// \ingroup cgal_wm_watermark
/// Brings `suspect` into the frame and connectivity of `original` (the mesh `pyramid` was
/// built from): registration unless it is already in the frame, and resampling when its
/// connectivity (vertex count, order or faces) differs from the original's. Both meshes are
/// read through their internal point maps; the stages run with the parameters of `o`.
/// \param pyramid the pyramid of `original`
/// \param original the original mesh
/// \param suspect the copy
/// \param diagonal the original's bounding-box diagonal (the record's)
/// \param o what may run, and the parameters of the stages
/// \throws Mismatch_error if the connectivity differs and `o.resampling` is false.
template <typename Kernel, typename TriangleMesh>
Copy_alignment<typename Kernel::Point_3> align_copy(const Mesh_pyramid<Kernel>& pyramid, const TriangleMesh& original,
                                                    const TriangleMesh& suspect, double diagonal,
                                                    const Copy_detection_options& o = Copy_detection_options())
{
  return internal::align_copy_staged(pyramid, original, suspect, diagonal, o, [] {});
}

namespace internal {

// align_points(), calling `between()` once registration is done and before the matching.
template <typename Kernel, typename TriangleMesh, typename PointRange, typename Between>
Copy_alignment<typename Kernel::Point_3> align_points_staged(const TriangleMesh& original, const PointRange& points,
                                                             const Copy_detection_options& o, const Between& between)
{
  using Point_3 = typename Kernel::Point_3;
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  if (!o.resampling)
    throw Mismatch_error("cgal_wm: the suspect is a point set, which can only be read resampled, and resampling is off");
  Copy_alignment<Point_3> a;
  a.suspect_points = internal::to_points<Point_3>(points);
  if (a.suspect_points.empty()) throw Invalid_mesh_error("cgal_wm: the suspect point set is empty");
  auto t0 = Clock::now();
  if (o.registration) {
    const auto reg = register_suspect_points(original, a.suspect_points, internal::with_all_settings(o.registration_parameters));
    a.transform = reg.transform;
    a.registration_residual = reg.residual;
    a.registered = true;
    for (auto& p : a.suspect_points) p = internal::to_point<Point_3>(a.transform(internal::to_eigen(p)));
  }
  a.registration_seconds = since(t0);
  between();
  t0 = Clock::now();
  const auto rs = match_points_onto_original(original, a.suspect_points, internal::with_all_settings(o.resampling_parameters));
  a.positions = internal::to_points<Point_3>(rs.positions);
  a.missing = rs.missing;
  a.matched = rs.matched;
  a.missing_count = rs.missing_count;
  a.resampled = true;
  a.resampling_seconds = since(t0);
  return a;
}

} // namespace internal

/// \ingroup cgal_wm_watermark
/// Brings a suspect that is only a point set into the frame and connectivity of `original`:
/// register_suspect_points() (unless `o.registration` is false: the points are then taken to
/// be in the original's frame), then match_points_onto_original(); the original vertices no
/// point stands for are missing. `suspect_points` holds the registered points.
/// \param pyramid the pyramid of `original` (it gives the kernel of the result)
/// \param original the original mesh
/// \param points the suspect's points (CGAL points of any kernel)
/// \param o what may run, and the parameters of the stages
/// \throws Mismatch_error if `o.resampling` is false (a point set has no connectivity to keep);
///   Invalid_mesh_error for an empty point set or non-finite coordinates.
template <typename Kernel, typename TriangleMesh, typename PointRange>
Copy_alignment<typename Kernel::Point_3> align_points(const Mesh_pyramid<Kernel>& /* pyramid */,
                                                      const TriangleMesh& original, const PointRange& points,
                                                      const Copy_detection_options& o = Copy_detection_options())
{
  return internal::align_points_staged<Kernel>(original, points, o, [] {});
}

} // namespace cgal_wm

#endif // CGAL_WM_COPY_ALIGNMENT_H
