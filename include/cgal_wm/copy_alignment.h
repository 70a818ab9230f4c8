// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_COPY_ALIGNMENT_H
#define CGAL_WM_COPY_ALIGNMENT_H

/// \file copy_alignment.h
/// Bringing any copy into the original's frame and connectivity before extraction
/// (docs/algorithm.md §5): a copy with the original's connectivity is registered from its
/// vertex correspondences (trimmed correspondence fit), any other one by
/// register_suspect() and then resampled onto the original (resample_onto_original()).

#include <cgal_wm/defaults.h>
#include <cgal_wm/exceptions.h>
#include <cgal_wm/pyramid.h>
#include <cgal_wm/registration.h>
#include <cgal_wm/resampling.h>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// What copy detection may do to bring a suspect into the original's frame and connectivity
/// (a plain struct; detect_watermark() builds it from named parameters).
struct Copy_detection_options {
  /// Register the suspect onto the original (similarity) unless it is already in the
  /// original's frame: same connectivity and an RMS vertex distance to the original below
  /// `in_frame_distance` of the diagonal. Default true.
  bool registration = true;
  /// See `registration`. Default `defaults::in_frame_distance` (0.01).
  double in_frame_distance = defaults::in_frame_distance;
  /// Resample a suspect whose connectivity differs from the original's. Default true.
  bool resampling = true;
  /// Options of register_suspect(); `final_trim` also trims the correspondence fit.
  Registration_options registration_options;
  /// Options of resample_onto_original().
  Resampling_options resampling_options;
};

/// \ingroup cgal_wm_watermark
/// A similarity fitted to corresponding points and its residual.
struct Correspondence_fit {
  /// Maps `xs[i]` close to `ys[i]`.
  Similarity transform;
  /// RMS distance over the kept pairs after the fit (model units of `ys`).
  double residual = 0.;
};

/// \ingroup cgal_wm_watermark
/// Fits the similarity taking `xs[i]` to `ys[i]`, trimmed: after a fit to all pairs, the
/// farthest fraction `trim` (clamped to [0, 0.9]; at least 3 pairs kept) is left out and the
/// fit repeated, `rounds` times, so that local edits (the marks themselves) do not pull it.
/// \pre `xs.size() == ys.size() >= 3`
inline Correspondence_fit fit_corresponding_similarity(const std::vector<Eigen::Vector3d>& xs,
                                                       const std::vector<Eigen::Vector3d>& ys, double trim,
                                                       int rounds = defaults::correspondence_trim_rounds)
{
  Correspondence_fit fit;
  fit.transform = internal::fit_similarity(xs, ys);
  const std::size_t keep =
      std::max<std::size_t>(3, std::size_t(double(xs.size()) * (1. - std::clamp(trim, 0., 0.9))));
  std::vector<std::pair<double, std::size_t>> order(xs.size());
  std::vector<Eigen::Vector3d> kx, ky;
  double sum = 0.;
  for (int round = 0; round <= rounds; ++round) {
    for (std::size_t i = 0; i < xs.size(); ++i) order[i] = {(fit.transform(xs[i]) - ys[i]).squaredNorm(), i};
    std::nth_element(order.begin(), order.begin() + std::ptrdiff_t(keep - 1), order.end());
    sum = 0.;
    for (std::size_t k = 0; k < keep; ++k) sum += order[k].first;
    if (round == rounds) break;
    kx.clear();
    ky.clear();
    for (std::size_t k = 0; k < keep; ++k) {
      kx.push_back(xs[order[k].second]);
      ky.push_back(ys[order[k].second]);
    }
    fit.transform = internal::fit_similarity(kx, ky);
  }
  fit.residual = std::sqrt(sum / double(keep));
  return fit;
}

/// \ingroup cgal_wm_watermark
/// A suspect in the original's frame and connectivity, and how it got there.
template <typename Point>
struct Copy_alignment {
  std::vector<Point> positions;   ///< one per original vertex
  std::vector<char> missing;      ///< one flag per original vertex when resampled, else empty
  bool registered = false;        ///< a similarity was applied
  Similarity transform;           ///< suspect -> original frame (identity if not registered)
  double registration_residual = 0.; ///< RMS residual / diagonal of the registration
  bool resampled = false;         ///< resampled onto the original's connectivity
  std::size_t matched = 0, projected = 0, missing_count = 0; ///< resampling counts (vertices)
  double registration_seconds = 0., resampling_seconds = 0.; ///< time per stage
};

namespace internal {

template <typename Range>
std::vector<Eigen::Vector3d> to_eigen(const Range& points)
{
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : points) out.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
  return out;
}

template <typename Point, typename Range>
std::vector<Point> to_points(const Range& points)
{
  std::vector<Point> out;
  for (const auto& p : points) out.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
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
    const auto fit = fit_corresponding_similarity(to_eigen(get_positions(work)), to_eigen(pyramid.original_positions()),
                                                  o.registration_options.final_trim);
    a.transform = fit.transform;
    a.registration_residual = fit.residual / diagonal;
  } else {
    const auto reg = register_suspect(original, work, o.registration_options);
    a.transform = reg.transform;
    a.registration_residual = reg.residual;
  }
  apply_similarity(work, a.transform);
  a.registered = true;
}

} // namespace internal

/// \ingroup cgal_wm_watermark
/// Brings `suspect` into the frame and connectivity of `original` (the mesh `pyramid` was
/// built from): registration unless it is already in the frame, and resampling when its
/// connectivity (vertex count, order or faces) differs from the original's.
/// \param diagonal the original's bounding-box diagonal (the record's)
/// \throws Mismatch_error if the connectivity differs and `o.resampling` is false.
template <typename Kernel, typename TriangleMesh>
Copy_alignment<typename Kernel::Point_3> align_copy(const Mesh_pyramid<Kernel>& pyramid, const TriangleMesh& original,
                                                    const TriangleMesh& suspect, double diagonal,
                                                    const Copy_detection_options& o = Copy_detection_options())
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
  t0 = Clock::now();
  if (same) {
    a.positions = internal::to_points<typename Kernel::Point_3>(get_positions(work));
  } else {
    const auto rs = resample_onto_original(original, work, o.resampling_options);
    a.positions = internal::to_points<typename Kernel::Point_3>(rs.positions);
    a.missing = rs.missing;
    a.matched = rs.matched;
    a.projected = rs.projected;
    a.missing_count = rs.missing_count;
    a.resampled = true;
  }
  a.resampling_seconds = since(t0);
  return a;
}

} // namespace cgal_wm

#endif // CGAL_WM_COPY_ALIGNMENT_H
