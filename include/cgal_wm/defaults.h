// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_DEFAULTS_H
#define CGAL_WM_DEFAULTS_H

/// \file defaults.h
/// The library's default values, each written once. Options structs, named parameters and
/// the documentation refer to these constants; docs/algorithm.md explains where each comes from.

#include <cstddef>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// The statistic a detector decides on (declared here so that `defaults::statistic` can name
/// it; detection.h decides on it).
enum class Detection_statistic {
  /// The sign test of the paper (eq. 7): the extracted bits' correlation with the key's bits,
  /// with its exact null distribution.
  sign,
  /// The informed amplitude detector of informed_detection.h: amplitudes against the original
  /// with an estimated smoothing filter, p-value from the Rademacher tail (conservative).
  informed,
  /// Both, decided on `min(1, 2 min(p_sign, p_informed))`: a union bound, so the false-positive
  /// promise holds whatever the dependence of the two, and the power is about the better one's
  /// at half the rate. The default (`defaults::statistic`).
  combined
};

/// \ingroup cgal_wm_watermark
/// Default values of the embedding, the level search, the closed loop and the detection.
namespace defaults {

/// \name Pyramid collapse filter (build_pyramid())
/// @{
/// Smallest triangle angle, in degrees, below which a collapse is refused.
constexpr double min_triangle_angle = 10.;
/// Largest turn of a surviving triangle's normal, in degrees, a collapse may cause.
constexpr double max_normal_change = 60.;
/// @}

/// \name Embedding (Embedding_options)
/// @{
/// Watermark bits requested.
constexpr std::size_t bits = 250;
/// Strength alpha: a coarse offset is `alpha * min_edge` per coordinate (the paper's value).
constexpr double strength = 0.08;
/// T: marked coarse vertices have every edge longer than T times the largest bounding-box side.
constexpr double threshold = 0.03;
/// A mesh needs at least this many vertices to carry a watermark.
constexpr std::size_t min_mesh_vertices = 64;
/// @}

/// \name The level ladder (watermark_level_ladder())
/// @{
/// The finest level searched is N / `ladder_top_divisor` vertices.
constexpr std::size_t ladder_top_divisor = 4;
/// The coarsest level searched is N / `ladder_bottom_divisor` vertices ...
constexpr std::size_t ladder_bottom_divisor = 64;
/// ... but at least this many.
constexpr std::size_t ladder_min_vertices = 16;
/// Each rung has this fraction of the vertices of the previous one.
constexpr double ladder_ratio = 0.8;
/// @}

/// \name A text message that does not fit (Watermark_embedder::embed_message())
/// @{
/// The threshold T is halved at most this many times, then set to 0 ...
constexpr int message_threshold_halvings = 3;
/// ... and then levels finer than the ladder's top are tried, up to N / `message_top_divisor`.
constexpr std::size_t message_top_divisor = 2;
/// @}

/// \name Closed loop (docs/algorithm.md §4)
/// @{
/// Vertices whose own coarse response is below this fraction of the median are replaced.
constexpr double weak_response_fraction = 0.25;
/// Replacement rounds of weakly responding vertices.
constexpr int replacement_rounds = 4;
/// Rounds of Gauss-Newton iterations, each followed by a rescale to the distortion budget.
constexpr unsigned closed_loop_rounds = 4;
/// Gauss-Newton iterations per round.
constexpr unsigned iterations = 4;
/// Tikhonov regularisation, relative to the mean diagonal of JᵀJ.
constexpr double regularization = 1e-3;
/// No coarse offset exceeds this many times its current margin goal.
constexpr double max_offset = 1000.;
/// @}

/// \name A surface-RMS budget (`Embedding_options::target_surface_rms`, docs/algorithm.md §4)
/// @{
/// Embeddings tried at most, each at a vertex-RMS target rescaled by the last measurement.
constexpr int surface_rms_rounds = 6;
/// The search stops at the first copy whose larger one-sided surface RMS lies in
/// [`surface_rms_accept` x budget, budget].
constexpr double surface_rms_accept = 0.9;
/// Each rescale aims this fraction of the budget, a little below it.
constexpr double surface_rms_aim = 0.97;
/// @}

/// \name Detection
/// @{
/// The false-positive rate at which a watermark is declared detected.
constexpr double max_false_positive_rate = 1e-6;
/// A suspect with the original's connectivity closer to it than this fraction of the
/// diagonal (RMS over vertices) is taken to be in the original's frame and not registered.
constexpr double in_frame_distance = 0.01;
/// The statistic a detector decides on: both tests under a union bound. The sign test alone
/// loses the low-pass attacks (smoothing, subdivision, quantization) that the informed detector
/// reads, and the combined p-value keeps the false-positive promise (docs/algorithm.md §10).
constexpr Detection_statistic statistic = Detection_statistic::combined;
/// @}

} // namespace defaults
} // namespace cgal_wm

#endif // CGAL_WM_DEFAULTS_H
