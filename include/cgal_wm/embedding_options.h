// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_EMBEDDING_OPTIONS_H
#define CGAL_WM_EMBEDDING_OPTIONS_H

/// \file embedding_options.h
/// What an embedding is asked (Embedding_options, filled from named parameters by
/// embed_watermark()) and what it gives back (Embedding_result); the embedding itself is in
/// embedding.h.

#include <cgal_wm/defaults.h>
#include <cgal_wm/internal/named_parameters.h>
#include <cgal_wm/metrics.h>
#include <cgal_wm/watermark_record.h>

#include <CGAL/Named_function_parameters.h>

#include <cstddef>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// Parameters of an embedding: a plain struct, every field with its documented default. The
/// free function embed_watermark() builds it from named parameters.
struct Embedding_options {
  /// Watermark bits requested (random bits drawn from the key). Default `defaults::bits` (250).
  std::size_t bits = defaults::bits;
  /// Strength alpha: an offset is `alpha * min_edge` per coordinate (paper: 0.08). In closed
  /// loop, alpha sets the distortion budget: the RMS of the open-loop embedding at this alpha.
  double strength = defaults::strength;
  /// When positive, the distortion budget as an RMS vertex displacement relative to the
  /// bounding-box diagonal; replaces the budget implied by `strength`. Default 0 (unused).
  double target_rms = 0.;
  /// When positive, the distortion budget as the larger of the two one-sided surface RMS
  /// distances between the original and the copy, relative to the bounding-box diagonal
  /// (`Surface_distance::larger_rms()`, what a viewer and the peers' benchmarks measure): the
  /// embedder searches the vertex-RMS target that meets it, at most
  /// `defaults::surface_rms_rounds` embeddings from one pyramid (docs/algorithm.md §4).
  /// Excludes `target_rms`. Default 0 (unused).
  double target_surface_rms = 0.;
  /// T: only coarse vertices whose shortest edge is longer than `threshold` times the largest
  /// bounding-box side carry bits (paper: 0.03).
  double threshold = defaults::threshold;
  /// The watermark level as a vertex count; 0 (default) searches the ladder of
  /// watermark_level_ladder() for the finest level at which all requested bits fit for the
  /// key; when none fits, the level where most fit.
  std::size_t coarse_vertices = 0;
  /// Closed loop (default) or the paper's open loop.
  bool closed_loop = true;
  /// Gauss–Newton iterations per round of the closed loop (`defaults::closed_loop_rounds`
  /// rounds, each followed by a rescale to the distortion budget). Default 4.
  unsigned iterations = defaults::iterations;
  /// Tikhonov regularisation of the closed loop, relative to the mean diagonal of JᵀJ.
  double regularization = defaults::regularization;
  /// Closed loop: no coarse offset exceeds this many times its current margin goal, a guard
  /// against runaway steps; the Tikhonov term does the ordinary regularising. Default 1000.
  double max_offset = defaults::max_offset;
  /// Pyramid collapse filter (see build_pyramid()). Default 10 degrees.
  double min_triangle_angle = defaults::min_triangle_angle;
  /// Pyramid collapse filter (see build_pyramid()). Default 60 degrees.
  double max_normal_change = defaults::max_normal_change;
};

/// \ingroup cgal_wm_watermark
/// A marked copy and what was done to make it.
template <typename Kernel>
struct Embedding_result {
  /// The marked positions, in the order of the original's vertices; its faces are the
  /// original's.
  std::vector<typename Kernel::Point_3> positions;
  /// The record detection needs (with the key).
  Watermark_record record;
  /// The ±1 bits embedded.
  std::vector<int> watermark;
  /// Correlation obtained by extracting the unattacked copy (a self-check).
  double unattacked_correlation = 0.;
  /// Fraction of embedded bits whose sign the unattacked copy does not carry.
  double unattacked_bit_errors = 0.;
  /// With `Embedding_options::target_surface_rms`: the copy's measured distance to the
  /// original (its `larger_rms()` is within the budget); otherwise all zero (not measured).
  Surface_distance surface_distance;
  /// Embeddings made for this copy: 1, or the rounds of the surface-RMS search.
  int embedding_rounds = 1;
};

namespace internal {

// The one place where the embedding's named parameters become Embedding_options.
template <typename NamedParameters>
Embedding_options embedding_options(const NamedParameters& np)
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  Embedding_options o;
  o.bits = choose_parameter(get_parameter(np, internal_np::number_of_bits), o.bits);
  o.strength = choose_parameter(get_parameter(np, internal_np::strength), o.strength);
  o.target_rms = choose_parameter(get_parameter(np, internal_np::target_rms), o.target_rms);
  o.target_surface_rms = choose_parameter(get_parameter(np, internal_np::target_surface_rms), o.target_surface_rms);
  o.threshold = choose_parameter(get_parameter(np, internal_np::threshold), o.threshold);
  o.coarse_vertices = choose_parameter(get_parameter(np, internal_np::coarse_vertices), o.coarse_vertices);
  o.closed_loop = choose_parameter(get_parameter(np, internal_np::closed_loop), o.closed_loop);
  o.iterations = choose_parameter(get_parameter(np, CGAL::internal_np::number_of_iterations), o.iterations);
  o.min_triangle_angle = choose_parameter(get_parameter(np, internal_np::min_triangle_angle), o.min_triangle_angle);
  o.max_normal_change = choose_parameter(get_parameter(np, internal_np::max_normal_change), o.max_normal_change);
  return o;
}

} // namespace internal

} // namespace cgal_wm

#endif // CGAL_WM_EMBEDDING_OPTIONS_H
