// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INFORMED_DETECTION_H
#define CGAL_WM_INFORMED_DETECTION_H

/// \file informed_detection.h
/// An informed (non-blind) amplitude detector with a provably conservative false-positive
/// probability (docs/algorithm.md §10).
///
/// The mark is approximately `D = sum_k w_k a_k B_k`: `w_k = ±1` the key's bit signs, `a_k` the
/// scale of bit k's coarse offset (the marked vertex's shortest edge) and `B_k` the fine-mesh
/// field bit k's goal produces: zero-detail synthesis of the original's pyramid applied to the
/// coarse offsets the embedding's linear model gives for a unit goal (the closed loop's
/// regularised Gauss-Newton map; a single unit offset for an open-loop record). For a suspect
/// S in the original's connectivity the detector picks a linear filter H from a small family
/// (identity, uniform and cotangent Laplacian, Taubin, bi-Laplacian) and a similarity G that bring G(H(O))
/// closest to S (G undoes what registration did to a shrunk copy). Writing the mark of one
/// coordinate as `sum_i delta_i B_i` (B_i the response to a unit coarse offset of marked vertex i), it
/// estimates the offsets from `G^-1(S) - H(O)` by ridge least squares against the filtered
/// fields `H(B_i)` over present vertices, maps them through the closed loop's response J to
/// estimates `e_k` of the re-analysed offsets the embedding drove to `a_k w_k` (what the sign
/// test reads), and weighs each by `a_k / var(e_k)` (its white-noise variance): `y_k`, and
/// `T = sum_k w_k y_k`. With `Informed_detection_options::adapt_to_noise` (the default) the
/// estimates are first combined into the least-mean-square estimate of the signs at the noise
/// level and mark strength measured from the suspect: the same values where the mark
/// dominates, the matched filter where the noise does (docs/algorithm.md §10, "Weights").
/// Each value, divided by the standard deviation of its noise, is then limited to
/// `Informed_detection_options::outlier_clip` times the median of those ratios (Huber's psi),
/// so that a few bits that an attack disturbs locally cannot decide T alone ("Outliers");
/// before that, each vertex's residual is limited to 3 times the median residual length
/// (`Informed_detection_options::residual_clip`).
/// (`Informed_reference::goal_to_offset()` is the embedding's linear model of the whole mark,
/// `D = sum_k w_k a_k sum_i G_ik B_i`.) H, G and the y_k depend on the original, the record
/// and the suspect only, never on the key's signs, so when S does not carry these signs they
/// are fair coins conditional on y and
/// `P(T >= t | y)` is the tail of a weighted Rademacher sum, bounded by
/// `rademacher_p_value()` (statistics.h) — never by a Gaussian approximation.
///
/// A suspect of other connectivity can also be read from its own points, on the original's
/// surface: observe_on_surface() (the surface reading), which the detector combines with the
/// reading of the resampled positions.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/geometry.h>
#include <cgal_wm/internal/linear_filters.h>
#include <cgal_wm/internal/parallel.h>
#include <cgal_wm/internal/unit_responses.h>
#include <cgal_wm/payload.h>
#include <cgal_wm/pyramid.h>
#include <cgal_wm/random.h>
#include <cgal_wm/record.h>
#include <cgal_wm/similarity.h>
#include <cgal_wm/statistics.h>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/assertions.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_informed Informed detection
/// Amplitude detection against the original with an estimated attack filter.

/// \ingroup cgal_wm_informed
/// The filter family searched and the decision rate. Every field has the documented default.
struct Informed_detection_options {
  /// The default of `laplacian_lambdas`.
  static constexpr double default_laplacian_lambdas[] = {0.03, 0.1, 0.3, 0.5};
  /// Uniform Laplacian factors tried. Default `default_laplacian_lambdas`, {0.03, 0.1, 0.3, 0.5}.
  std::vector<double> laplacian_lambdas =
      std::vector<double>(std::begin(default_laplacian_lambdas), std::end(default_laplacian_lambdas));
  /// Uniform Laplacian factors tried with the border fixed (`Linear_filter::fixed`; OpenMesh's
  /// Jacobi smoother moves by half the umbrella and locks the border). Default {0.5}.
  std::vector<double> fixed_border_lambdas = {0.5};
  /// Also try Taubin smoothing with factors `taubin_lambda`, `taubin_mu`. Default true.
  bool taubin = true;
  double taubin_lambda = 0.5; ///< default 0.5
  double taubin_mu = -0.53;   ///< default -0.53
  /// Also try that Taubin filter with the border moved along the outline
  /// (`Linear_filter::outline`, the rule of VCG's and MeshLab's Taubin smoothing). Default true.
  bool taubin_outline = true;
  /// The default of `cotangent_lambdas`.
  static constexpr double default_cotangent_lambdas[] = {0.5, 0.9};
  /// Cotangent-weighted Laplacian factors tried (MeshLab's and VCG's cotangent smoothing, a
  /// mean-curvature flow, is close to 0.9). Default `default_cotangent_lambdas`, {0.5, 0.9}.
  std::vector<double> cotangent_lambdas =
      std::vector<double>(std::begin(default_cotangent_lambdas), std::end(default_cotangent_lambdas));
  /// Also try the damped bi-Laplacian with the border and its 1-ring fixed
  /// (`Linear_filter::bilaplacian`, OpenMesh's C1 smoothing) with damping
  /// `bilaplacian_lambda`. Default true.
  bool bilaplacian = true;
  double bilaplacian_lambda = 0.25; ///< default 0.25 (OpenMesh's)
  /// The default of `relaxation_details`.
  static constexpr double default_relaxation_details[] = {0., 2.};
  /// Guskov relaxation steps of factor `relaxation_lambda` (`Linear_filter::relaxation`, the
  /// pyramid's own smoother, as `relax_mesh()` and the paper's single-resolution attacks apply
  /// it), tried once with each of these detail factors (`Linear_filter::detail`): 0 the
  /// filtering, 2 the enhancement that doubles what the steps remove. The members share their
  /// steps, so they cost about one family together. Default `default_relaxation_details`,
  /// {0, 2}; empty: none.
  std::vector<double> relaxation_details =
      std::vector<double>(std::begin(default_relaxation_details), std::end(default_relaxation_details));
  double relaxation_lambda = 0.5; ///< default 0.5 (relax_mesh()'s `relaxation_factor`)
  /// Steps tried per family: 1 to `max_steps`. Default 60; 0 keeps the identity only.
  unsigned max_steps = 60;
  /// The default of `search_patience`.
  static constexpr unsigned default_search_patience = 4;
  /// A family's search ends before `max_steps` once the cost of its fit has risen this many
  /// steps in a row (for a family of several detail factors, once that holds for each), since
  /// further smoothing steps usually take the filtered original further from a suspect they
  /// have passed. It is a heuristic (docs/algorithm.md §10): it may change the filter chosen,
  /// never the p-value's exactness, since it reads the suspect and the original only. Default
  /// `default_search_patience`, 4; 0 searches every step.
  unsigned search_patience = default_search_patience;
  /// Fit each filter together with a similarity G (G(H(O)) closest to S), and read the mark
  /// from G^-1(S) - H(O): registration fits a smoothed copy to the original by a similarity
  /// that makes up for the shrinkage, which no filter of the family undoes. Default true.
  bool similarity = true;
  /// observe_on_surface(): a suspect point whose distance to the original exceeds this many
  /// times the median distance is left out (geometry the original does not have). Default 6;
  /// 0 keeps every point.
  double surface_outlier_factor = 6.;
  /// Decision: detected when the p-value is at most this. Default 1e-6.
  double max_false_positive_rate = 1e-6;
  /// Weigh the bits by the noise the suspect shows (docs/algorithm.md §10, "Weights"): the
  /// estimate of the key's signs that is best in mean square at the noise level measured from
  /// the residual, each divided by its error variance, which is the matched filter when the
  /// noise dominates and the decorrelating estimate when the mark does. When false, every
  /// reading uses the decorrelating estimate. Default true.
  bool adapt_to_noise = true;
  /// The default of `outlier_clip`: Huber's constant 1.345 (95 % efficiency for Gaussian
  /// values), in medians of the ratios instead of standard deviations (the median of |x| for
  /// a standard Gaussian x is 0.6745): 1.994.
  static constexpr double default_outlier_clip = 1.345 / 0.6744897501960817;
  /// Limit every value y_k, divided by the standard deviation of its noise, to this many times
  /// the median of those ratios (Huber's psi; docs/algorithm.md §10, "Outliers"), so that a
  /// few bits whose fit the attack disturbs locally, as the chordal error of a strong
  /// decimation does, cannot decide T alone. The limit does not depend on a key's signs, so the
  /// p-value stays exact. Default `default_outlier_clip` (1.345 times the noise for Gaussian
  /// values); 0 keeps the values as they are.
  double outlier_clip = default_outlier_clip;
  /// Limit the length of every vertex's residual `G^-1(S) - H(O)` to this many times the
  /// median length over the present vertices before the mark is read from it (resampled and
  /// vertex readings; docs/algorithm.md §10, "Outliers"): the chordal error a strong
  /// decimation leaves where the surface curves then weighs no more than the median vertex's.
  /// The limit depends on the suspect and the original only, so the p-value stays exact.
  /// Default 3; 0 keeps the residual as it is.
  double residual_clip = 3.;
  /// Threads of the filter search (one family each), of observe_matched()'s nearest points
  /// and of observe_on_surface()'s nearest-point queries. Each item is computed alone and the
  /// results are combined in the serial order: the observation does not depend on it.
  /// Default 1.
  unsigned threads = 1;
};

/// \ingroup cgal_wm_informed
/// The outcome of an informed detection.
struct Informed_detection_result {
  double statistic = 0.;  ///< T = sum_k w_k y_k
  double energy = 0.;     ///< sum_k y_k^2
  /// T / sqrt(energy): information only; the p-value comes from the Rademacher tail.
  double z = 0.;
  /// Conservative P(T >= statistic | y) for a suspect without these signs
  /// (`Rademacher_tail::p_value()`: exact for at most 16 non-zero y_k, else the smaller of
  /// the Chernoff and lattice bounds).
  double p_value = 1.;
  double max_false_positive_rate = 1e-6; ///< the decision rate
  bool detected = false;                 ///< `p_value <= max_false_positive_rate`
  std::size_t bits = 0;                  ///< y_k that are not zero
  std::size_t erased = 0;                ///< y_k that are zero (their marked vertex is missing)
  /// y_k / max |y_k|, in record order: the soft values fed to the message decoder.
  std::vector<double> soft;
  Linear_filter filter;                  ///< the chosen H
  /// RMS of |G^-1(S) - H(O)| over present vertices, relative to the record's diagonal.
  double residual_rms = 0.;
  bool has_message = false;              ///< the record carries a text
  bool message_valid = false;            ///< it was decoded from `soft` and its CRC matched
  std::string message;                   ///< the text when `message_valid`, else empty
};

namespace internal {

// The reference bits of `record` under `key` (as the sign test uses them).
inline std::vector<int> informed_reference_bits(const Watermark_record& record, const std::string& key)
{
  return record.message_bytes > 0 ? encode_message(record.message, key, record.bits) : watermark_bits(key, record.bits);
}

} // namespace internal

namespace internal {

// Unit responses of a record's marked vertices known before (an embedder's closed-loop
// columns): the fine column of each, in record order (N values each), and J (see
// Informed_reference::coarse_response()).
struct Known_responses {
  std::vector<const double*> fine;
  Eigen::MatrixXd J;
};

} // namespace internal

/// \ingroup cgal_wm_informed
/// What the informed detector precomputes once per original and record: the fine-mesh
/// responses `B_j` of the marked vertices and the original's 1-rings (with their cotangent
/// weights) and faces. Building costs
/// one zero-detail synthesis and replay of all marked vertices at once (the embedder's
/// response columns). A response reaches every fine vertex (it decays with the distance, but
/// not to zero), so memory is `8 N M` bytes for N fine and M marked vertices (62 MB at
/// N = 100k, M = 80) plus the rings and faces.
template <typename Kernel = CGAL::Exact_predicates_inexact_constructions_kernel>
class Informed_reference {
public:
  using Point_3 = typename Kernel::Point_3;

  /// \param pyramid the original's pyramid, as the embedding built it
  /// \param record the embedding record made from that original
  /// \param threads threads of the responses' synthesis and replay (each computes its own
  ///   marked vertices; the reference does not depend on it). Default 1.
  /// \throws Record_error if the record does not belong to the pyramid's original or level.
  Informed_reference(const Mesh_pyramid<Kernel>& pyramid, const Watermark_record& record, unsigned threads = 1)
      : Informed_reference(pyramid, record, threads, nullptr)
  {
  }

  /// \cond SKIP_IN_MANUAL
  // The same, with the marked vertices' responses taken from `known` when it is not null (the
  // embedder's closed-loop columns, which are the same numbers) instead of computed.
  Informed_reference(const Mesh_pyramid<Kernel>& pyramid, const Watermark_record& record, unsigned threads,
                     const internal::Known_responses* known)
      : record_(record)
  {
    const std::size_t N = pyramid.fine_vertex_count();
    if (record.vertices != N || record.faces != pyramid.fine_faces().size() ||
        mesh_digest(pyramid.original_positions(), pyramid.fine_faces()) != record.original_digest)
      throw Record_error("cgal_wm: this record was not made from this pyramid's original");
    if (record.level < pyramid.coarse_vertex_count() || record.level > N)
      throw Record_error("cgal_wm: the original's pyramid does not reach the record's level");
    std::size_t bits = 0;
    for (const auto& m : record.marked) {
      if (m.vertex >= N || !pyramid.is_present(m.vertex, record.level) || m.bits > 3)
        throw Record_error("cgal_wm: a marked vertex of the record is not on its watermark level");
      bits += m.bits;
    }
    if (bits != record.bits) throw Record_error("cgal_wm: the record's marked vertices do not carry its bits");
    adjacency_ = internal::vertex_adjacency(N, pyramid.fine_faces());
    faces_ = pyramid.fine_faces();
    original_.reserve(3 * N);
    for (const auto& p : pyramid.original_positions())
      for (int c = 0; c < 3; ++c) original_.push_back(CGAL::to_double(p[c]));
    internal::set_weighted_rows(adjacency_, faces_, original_);
    if (known && known->fine.size() == record.marked.size() && std::size_t(known->J.rows()) == record.marked.size() &&
        std::size_t(known->J.cols()) == record.marked.size()) {
      const std::size_t M = record.marked.size();
      responses_.resize(N * M);
      for (std::size_t i = 0; i < N; ++i)
        for (std::size_t j = 0; j < M; ++j) responses_[i * M + j] = known->fine[j][i];
      set_linear_model(known->J);
    } else {
      compute_responses(pyramid, std::max(1u, threads));
    }
  }
  /// \endcond

  /// The record.
  const Watermark_record& record() const { return record_; }
  /// Fine vertex count of the original.
  std::size_t vertex_count() const { return adjacency_.size(); }
  /// The original's 1-rings (internal representation).
  const internal::Vertex_adjacency& adjacency() const { return adjacency_; }
  /// The original's positions, x y z per vertex.
  const std::vector<double>& original() const { return original_; }
  /// The original's faces (vertex indices).
  const std::vector<internal::Face_indices>& faces() const { return faces_; }
  /// The fine responses to unit coarse offsets of the marked vertices, N x M, vertex-major:
  /// the response of fine vertex `v` to marked vertex `j` (record order) is at `v * M + j`.
  const std::vector<double>& responses() const { return responses_; }
  /// The embedding's linear model (M x M, record order): coarse offsets = this x the goals
  /// `a_k w_k` of one coordinate; the identity for an open-loop record.
  const Eigen::MatrixXd& goal_to_offset() const { return goal_to_offset_; }
  /// J (M x M): re-analysed coarse offset of marked vertex i for a unit offset of marked vertex
  /// j, through zero-detail synthesis and replay (the embedder's closed-loop response).
  const Eigen::MatrixXd& coarse_response() const { return coarse_response_; }

private:
  // B_j by zero-detail synthesis of unit offsets, and the closed loop's linear model: J, the
  // re-analysed response at the marked vertices (replay of B_j), and the regularised
  // Gauss-Newton map (J^T J + l I)^-1 J^T from goals to coarse offsets (watermark.h).
  // Blocks of marked vertices go to `threads` threads, the blocks holding at most 2^24 values
  // together (internal::unit_responses()); the responses do not depend on the blocks.
  void compute_responses(const Mesh_pyramid<Kernel>& pyramid, unsigned threads)
  {
    const std::size_t N = vertex_count(), M = record_.marked.size();
    std::vector<internal::Index> marked(M);
    for (std::size_t j = 0; j < M; ++j) marked[j] = record_.marked[j].vertex;
    responses_.assign(N * M, 0.);
    Eigen::MatrixXd J(M, M);
    internal::unit_responses(
        pyramid, record_.level, marked, threads, std::size_t(1) << 24,
        [&](std::size_t j0, std::size_t B, const std::vector<double>& values) {
          for (std::size_t i = 0; i < N; ++i)
            std::copy_n(values.begin() + std::ptrdiff_t(i * B), B, responses_.begin() + std::ptrdiff_t(i * M + j0));
        },
        [&](std::size_t j0, std::size_t B, const std::vector<double>& values) {
          for (std::size_t i = 0; i < M; ++i)
            for (std::size_t b = 0; b < B; ++b)
              J(Eigen::Index(i), Eigen::Index(j0 + b)) = values[std::size_t(marked[i]) * B + b];
        });
    set_linear_model(J);
  }

  // J and the map from goals to offsets it gives.
  void set_linear_model(const Eigen::MatrixXd& J)
  {
    const std::size_t M = record_.marked.size();
    coarse_response_ = J;
    if (record_.closed_loop && M > 0) {
      Eigen::MatrixXd Nm = J.transpose() * J;
      Nm.diagonal().array() += 1e-3 * Nm.diagonal().mean();
      goal_to_offset_ = Nm.ldlt().solve(J.transpose());
    } else {
      goal_to_offset_ = Eigen::MatrixXd::Identity(Eigen::Index(M), Eigen::Index(M));
    }
  }

  Watermark_record record_;
  internal::Vertex_adjacency adjacency_;
  std::vector<internal::Face_indices> faces_;
  std::vector<double> original_;
  std::vector<double> responses_; // N x M, vertex-major
  Eigen::MatrixXd goal_to_offset_, coarse_response_;
};

namespace internal {

// The filters of the family searched (without the identity, which is always tried). On a
// mesh without border (`has_border` false) a member with another border rule is a ring
// member exactly; it is left out when that ring member is in the family.
inline std::vector<Linear_filter> filter_family(const Informed_detection_options& o, bool has_border = true)
{
  std::vector<Linear_filter> families;
  for (double l : o.laplacian_lambdas) families.push_back({Linear_filter::laplacian, l, 0., 1});
  for (double l : o.fixed_border_lambdas)
    if (has_border || std::find(o.laplacian_lambdas.begin(), o.laplacian_lambdas.end(), l) == o.laplacian_lambdas.end())
      families.push_back({Linear_filter::laplacian, l, 0., 1, Linear_filter::fixed});
  if (o.taubin) families.push_back({Linear_filter::taubin, o.taubin_lambda, o.taubin_mu, 1});
  if (has_border && o.taubin && o.taubin_outline)
    families.push_back({Linear_filter::taubin, o.taubin_lambda, o.taubin_mu, 1, Linear_filter::outline});
  for (double l : o.cotangent_lambdas) families.push_back({Linear_filter::cotangent, l, 0., 1});
  if (o.bilaplacian) families.push_back({Linear_filter::bilaplacian, o.bilaplacian_lambda, 0., 1});
  for (double d : o.relaxation_details)
    families.push_back({Linear_filter::relaxation, o.relaxation_lambda, 0., 1, Linear_filter::ring, d});
  return families;
}

} // namespace internal

namespace internal {

// X X^T, from the products of its lower half (a symmetric rank update: half the work).
inline Eigen::MatrixXd outer_gram(const Eigen::Ref<const Eigen::MatrixXd>& X)
{
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(X.rows(), X.rows());
  G.selfadjointView<Eigen::Lower>().rankUpdate(X);
  G.triangularView<Eigen::StrictlyUpper>() = G.transpose();
  return G;
}

// (H B)^T diag(present) (H B) for the responses B_i of the marked vertices (M x M). With the
// identity and every vertex present it reads the reference's own matrix; otherwise it takes a
// copy, and filters it a block of channels at a time, so that the filter's scratch is a
// block's and not another N x M (every channel is filtered alone: the values are those of
// one pass over all M).
template <typename Kernel>
Eigen::MatrixXd filtered_gram(const Informed_reference<Kernel>& ref, const Linear_filter& H,
                              const std::vector<char>& present)
{
  const std::size_t N = ref.vertex_count(), M = ref.record().marked.size();
  const bool identity = H.is_identity();
  if (identity && std::find(present.begin(), present.end(), char(0)) == present.end()) {
    const Eigen::Map<const Eigen::MatrixXd> X(ref.responses().data(), Eigen::Index(M), Eigen::Index(N));
    return outer_gram(X);
  }
  std::vector<double> x = ref.responses();
  if (!identity) {
    constexpr std::size_t block = 16;
    std::vector<double> channels;
    Filter_workspace work;
    for (std::size_t j0 = 0; j0 < M; j0 += block) {
      const std::size_t b = std::min(block, M - j0);
      channels.resize(N * b);
      for (std::size_t v = 0; v < N; ++v)
        std::copy_n(x.begin() + std::ptrdiff_t(v * M + j0), b, channels.begin() + std::ptrdiff_t(v * b));
      apply_linear_filter(ref.adjacency(), H, channels, b, false, work);
      for (std::size_t v = 0; v < N; ++v)
        std::copy_n(channels.begin() + std::ptrdiff_t(v * b), b, x.begin() + std::ptrdiff_t(v * M + j0));
    }
  }
  for (std::size_t v = 0; v < N; ++v)
    if (!present[v]) std::fill(x.begin() + std::ptrdiff_t(v * M), x.begin() + std::ptrdiff_t((v + 1) * M), 0.);
  const Eigen::Map<const Eigen::MatrixXd> X(x.data(), Eigen::Index(M), Eigen::Index(N));
  return outer_gram(X);
}

// The noise-adaptive values y (docs/algorithm.md §10, "Weights"). `e` holds estimates of
// the re-analysed offsets the embedding drove to `t a_k s_k` (s_k = +-1 the key's signs, t the
// strength left in the copy), with error covariance `noise V` under white noise of variance
// `noise` per coordinate. With Q = A V^-1 A and q = A V^-1 e (A = diag(a)), the strength t^2 is
// estimated from e^T V^-1 e beyond the noise it holds, and with l = noise / t^2,
// u = (Q + l I)^-1 q is the linear estimate of s best in mean square and `l P_kk`
// (P = (Q + l I)^-1) its error variance, so y_k = u_k / P_kk weighs each estimate by its
// precision: a_k e_k / V_kk when the mark dominates (l -> 0), the matched filter q when the
// noise does (q itself when no strength is left). Nothing here depends on the signs. With
// `spread`, also the standard deviation of each y_k's noise, up to the common factor
// sqrt(noise): sqrt((P Q P)_kk) / P_kk, or sqrt(Q_kk) for q (clip_outliers()).
inline Eigen::VectorXd noise_adaptive_values(const Eigen::MatrixXd& V, const Eigen::VectorXd& e,
                                             const Eigen::VectorXd& a, double noise,
                                             Eigen::VectorXd* spread = nullptr)
{
  const Eigen::Index n = e.size();
  if (spread) spread->resize(n);
  if (n == 0) return Eigen::VectorXd();
  Eigen::MatrixXd W = V;
  W.diagonal().array() += 1e-12 * std::abs(V.diagonal().mean()) + std::numeric_limits<double>::min();
  const Eigen::LDLT<Eigen::MatrixXd> solver(W);
  const Eigen::VectorXd Wie = solver.solve(e);
  const Eigen::MatrixXd Q = a.asDiagonal() * solver.solve(Eigen::MatrixXd(a.asDiagonal()));
  const Eigen::VectorXd q = a.cwiseProduct(Wie);
  const double trace = Q.trace(), mean = trace / double(n);
  const double strength = trace > 0. ? std::max(0., e.dot(Wie) - double(n) * std::max(noise, 0.)) / trace : 0.;
  const double ratio = std::max(noise, 0.) / strength;
  if (!(mean > 0.) || !(ratio <= 1e12 * mean)) {
    if (spread) *spread = Q.diagonal().cwiseMax(0.).cwiseSqrt();
    return q;
  }
  Eigen::MatrixXd R = Q;
  R.diagonal().array() += std::max(ratio, 1e-12 * mean);
  const Eigen::MatrixXd P = R.ldlt().solve(Eigen::MatrixXd::Identity(n, n));
  const Eigen::VectorXd u = P * q;
  Eigen::VectorXd y(n);
  for (Eigen::Index k = 0; k < n; ++k) y[k] = P(k, k) > 0. ? u[k] / P(k, k) : 0.;
  if (spread) {
    const Eigen::VectorXd pqp = ((P * Q).cwiseProduct(P)).rowwise().sum(); // P is symmetric
    for (Eigen::Index k = 0; k < n; ++k) (*spread)[k] = P(k, k) > 0. ? std::sqrt(std::max(0., pqp[k])) / P(k, k) : 0.;
  }
  return y;
}

// A bit of the record: its marked vertex (index into `marked`) and its coordinate.
using Bit_slot = std::pair<std::size_t, unsigned>;

// noise_adaptive_values() of the bits `slots`, in their order: e_k = estimate(j, c), a_k the
// min_edge of marked vertex j, V(k, l) = covariance(slot k, slot l).
template <typename Estimate, typename Covariance>
Eigen::VectorXd bit_values(const Watermark_record& rec, const std::vector<Bit_slot>& slots, const Estimate& estimate,
                           const Covariance& covariance, double noise, Eigen::VectorXd* spread = nullptr)
{
  const auto n = Eigen::Index(slots.size());
  Eigen::MatrixXd V(n, n);
  Eigen::VectorXd e(n), a(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto [j, c] = slots[std::size_t(k)];
    e[k] = estimate(j, c);
    a[k] = rec.marked[j].min_edge;
    for (Eigen::Index l = 0; l < n; ++l) V(k, l) = covariance(slots[std::size_t(k)], slots[std::size_t(l)]);
  }
  return noise_adaptive_values(V, e, a, noise, spread);
}

// Limits the length of every present vertex's residual (x y z per vertex in `res`) to c times
// the median length over the present vertices, for c > 0 (Informed_detection_options::
// residual_clip); a function of the residual alone.
inline void clip_residual(std::vector<double>& res, const std::vector<char>& present, double c)
{
  CGAL_precondition(res.size() == 3 * present.size());
  if (!(c > 0.)) return;
  const std::size_t N = present.size();
  std::vector<double> length(N, 0.), lengths;
  for (std::size_t i = 0; i < N; ++i) {
    if (!present[i]) continue;
    length[i] = std::sqrt(res[3 * i] * res[3 * i] + res[3 * i + 1] * res[3 * i + 1] + res[3 * i + 2] * res[3 * i + 2]);
    lengths.push_back(length[i]);
  }
  const double limit = c * median_of(std::move(lengths));
  for (std::size_t i = 0; i < N; ++i)
    if (present[i] && length[i] > limit)
      for (int k = 0; k < 3; ++k) res[3 * i + std::size_t(k)] *= limit / length[i];
}

// Limits the values y_k, each standardised by `spread[k]` (the standard deviation of its
// noise up to a common factor; `spread` holds y.size() values), to c times the median of the
// non-zero standardised magnitudes (Informed_detection_options::outlier_clip), for c > 0:
// y_k becomes spread_k clamp(y_k / spread_k, -L, L). The limit depends on |y| and the spreads
// alone, never on a key's signs.
inline void clip_outliers(std::vector<double>& y, const double* spread, double c)
{
  if (!(c > 0.)) return;
  std::vector<double> magnitude;
  magnitude.reserve(y.size());
  for (std::size_t k = 0; k < y.size(); ++k)
    if (y[k] != 0. && spread[k] > 0.) magnitude.push_back(std::abs(y[k]) / spread[k]);
  if (magnitude.empty()) return;
  const double limit = c * median_of(std::move(magnitude));
  for (std::size_t k = 0; k < y.size(); ++k)
    if (spread[k] > 0.) y[k] = spread[k] * std::clamp(y[k] / spread[k], -limit, limit);
}

inline void clip_outliers(std::vector<double>& y, const std::vector<double>& spread, double c)
{
  CGAL_precondition(spread.size() == y.size());
  clip_outliers(y, spread.data(), c);
}

} // namespace internal

/// \ingroup cgal_wm_informed
/// What the informed detector reads from a suspect before any key's signs are used: the
/// chosen filter and the values y_k. Conditional on it, a key the suspect does not carry has
/// fair independent signs (file documentation).
struct Informed_observation {
  std::vector<double> y;      ///< y_k (file documentation), record order; 0 when its vertex is missing
  Linear_filter filter;       ///< the chosen H
  Similarity similarity;      ///< the G fitted with it (identity unless `similarity` is on)
  double residual_rms = 0.;   ///< RMS of |G^-1(S) - H(O)| over present vertices / the record's diagonal
  std::size_t present = 0;    ///< vertices (or points) read
};

namespace internal {

// The observation of the positions S (x y z per original vertex) over the present vertices,
// for the filter and similarity `fit` (observe_informed(), from "Cost" on).
template <typename Kernel>
Informed_observation observe_fitted(const Informed_reference<Kernel>& ref, const std::vector<double>& S,
                                    const std::vector<char>& present, const Filter_fit& fit,
                                    const Informed_detection_options& o)
{
  const std::size_t N = ref.vertex_count();
  const Watermark_record& rec = ref.record();
  Informed_observation out;
  const Linear_filter& H = fit.filter;
  out.filter = H;
  out.similarity = fit.similarity;
  out.present = std::size_t(std::count(present.begin(), present.end(), char(1)));
  out.residual_rms =
      std::sqrt(fit.cost / double(std::max<std::size_t>(1, out.present))) / fit.similarity.scale / rec.diagonal;
  // <m (G^-1(S) - H(O)), H(B_i)> = <H^T (m (G^-1(S) - H(O))), B_i>
  const Similarity back = fit.similarity.inverse();
  std::vector<double> res = ref.original();
  apply_linear_filter(ref.adjacency(), H, res, 3);
  for (std::size_t i = 0; i < N; ++i) {
    const Eigen::Vector3d s = present[i] ? back(Eigen::Vector3d(S[3 * i], S[3 * i + 1], S[3 * i + 2])) : Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c) res[3 * i + c] = present[i] ? s[c] - res[3 * i + c] : 0.;
  }
  clip_residual(res, present, o.residual_clip);
  double rr = 0.;
  for (double r : res) rr += r * r;
  apply_linear_filter(ref.adjacency(), H, res, 3, true);
  // the mark of coordinate c is sum_i delta_ic B_i: least squares (ridge) estimates of the
  // coarse offsets from the filtered fields; then either the noise-adaptive estimates of the
  // signs, or those of the re-analysed offsets e = J delta that the embedding drove to a_k w_k,
  // each weighted by a_k / var(e_k) (white-noise variance)
  const std::size_t M = rec.marked.size();
  // one pass over the vertices; every sum still adds its terms in vertex order
  const std::vector<double>& R = ref.responses();
  std::vector<double> sums(3 * M, 0.);
  for (std::size_t v = 0; v < N; ++v) {
    const double* r = R.data() + v * M;
    const double rx = res[3 * v], ry = res[3 * v + 1], rz = res[3 * v + 2];
    for (std::size_t i = 0; i < M; ++i) {
      sums[3 * i] += r[i] * rx;
      sums[3 * i + 1] += r[i] * ry;
      sums[3 * i + 2] += r[i] * rz;
    }
  }
  Eigen::MatrixXd corr(Eigen::Index(M), 3);
  for (std::size_t i = 0; i < M; ++i)
    for (int c = 0; c < 3; ++c) corr(Eigen::Index(i), c) = sums[3 * i + std::size_t(c)];
  const Eigen::MatrixXd raw = filtered_gram(ref, H, present);
  Eigen::MatrixXd gram = raw;
  if (M > 0) gram.diagonal().array() += 1e-3 * gram.diagonal().mean() + std::numeric_limits<double>::min();
  const Eigen::LDLT<Eigen::MatrixXd> solver(gram);
  const Eigen::MatrixXd& J = ref.coarse_response();
  const Eigen::MatrixXd fitted = solver.solve(corr);
  const Eigen::MatrixXd e = J * fitted, var = J * solver.solve(J.transpose());
  if (o.adapt_to_noise && M > 0) {
    // per coordinate, the bits' estimates e with covariance noise J K J^T (K the inverse
    // normal matrix); the noise from what the fit of the 3M offsets leaves
    const double rss = std::max(0., rr - 2. * (fitted.array() * corr.array()).sum() +
                                        (fitted.array() * (raw * fitted).array()).sum());
    const double dof = 3. * double(out.present) - 3. * double(M);
    const double noise = dof > 0. ? rss / dof : 0.;
    std::vector<std::vector<double>> y(M, std::vector<double>(3, 0.)), sd(M, std::vector<double>(3, 0.));
    for (unsigned c = 0; c < 3; ++c) { // the coordinates are fitted apart
      std::vector<Bit_slot> slots;
      for (std::size_t j = 0; j < M; ++j)
        if (rec.marked[j].bits > c) slots.emplace_back(j, c);
      Eigen::VectorXd spread;
      const Eigen::VectorXd v = bit_values(
          rec, slots, [&](std::size_t j, unsigned k) { return e(Eigen::Index(j), Eigen::Index(k)); },
          [&](const Bit_slot& p, const Bit_slot& q) { return var(Eigen::Index(p.first), Eigen::Index(q.first)); },
          noise, &spread);
      for (std::size_t k = 0; k < slots.size(); ++k) {
        y[slots[k].first][c] = v[Eigen::Index(k)];
        sd[slots[k].first][c] = spread[Eigen::Index(k)];
      }
    }
    std::vector<double> spreads;
    out.y.reserve(rec.bits);
    spreads.reserve(rec.bits);
    for (std::size_t j = 0; j < M; ++j)
      for (unsigned c = 0; c < rec.marked[j].bits; ++c) {
        out.y.push_back(present[rec.marked[j].vertex] ? y[j][c] : 0.);
        spreads.push_back(sd[j][c]);
      }
    clip_outliers(out.y, spreads, o.outlier_clip);
    return out;
  }
  std::vector<double> spreads; // of a_k e_k / v_k: a_k / sqrt(v_k)
  out.y.reserve(rec.bits);
  spreads.reserve(rec.bits);
  for (std::size_t j = 0; j < M; ++j) {
    const double v = var(Eigen::Index(j), Eigen::Index(j));
    for (unsigned c = 0; c < rec.marked[j].bits; ++c) {
      out.y.push_back(present[rec.marked[j].vertex] && v > 0. ? rec.marked[j].min_edge * e(Eigen::Index(j), c) / v : 0.);
      spreads.push_back(v > 0. ? rec.marked[j].min_edge / std::sqrt(v) : 0.);
    }
  }
  clip_outliers(out.y, spreads, o.outlier_clip);
  return out;
}

} // namespace internal

namespace internal {

// Positions in the original's vertex order as x y z per vertex, and which vertices are
// present: not flagged in `missing` (optional, one flag per vertex) and finite.
struct Suspect_channels {
  std::vector<double> S;
  std::vector<char> present;
};

template <typename Kernel>
Suspect_channels suspect_channels(const Informed_reference<Kernel>& ref, const std::vector<typename Kernel::Point_3>& suspect,
                                  const std::vector<char>* missing)
{
  const std::size_t N = ref.vertex_count();
  if (suspect.size() != N || (missing && missing->size() != N))
    throw Mismatch_error("cgal_wm: the suspect has " + std::to_string(suspect.size()) + " positions (and " +
                         std::to_string(missing ? missing->size() : N) + " missing flags) for " + std::to_string(N) +
                         " original vertices; resample it onto the original first");
  Suspect_channels in{std::vector<double>(3 * N), std::vector<char>(N, 1)};
  for (std::size_t i = 0; i < N; ++i) {
    for (int c = 0; c < 3; ++c) in.S[3 * i + c] = CGAL::to_double(suspect[i][c]);
    if ((missing && (*missing)[i]) || !std::isfinite(in.S[3 * i] + in.S[3 * i + 1] + in.S[3 * i + 2])) in.present[i] = 0;
  }
  return in;
}

} // namespace internal

/// \ingroup cgal_wm_informed
/// Reads the observation of the file documentation from positions in the original's
/// connectivity and vertex order (registered and resampled if need be). A vertex flagged in
/// `missing` (one flag per vertex, optional), or with a non-finite coordinate, is absent: it is
/// left out of the filter fit and of every y_k, and the bits of a missing marked vertex are
/// erased (y_k = 0), as in the sign test.
///
/// Cost: the filter search, at most (families x `max_steps`) Laplacian steps on 3 channels
/// (10 x 60 steps by default, 8 x 60 on a mesh without border; a bi-Laplacian step is two
/// sweeps over the 1-rings; a family's search ends `search_patience` steps after its cost
/// starts to rise, on a copy that was not smoothed typically after 5 steps) and as many
/// O(N) similarity fits; the chosen filter applied to the M marked
/// vertices' responses (M channels) and its transpose to the residual (3); an M x M Gram
/// matrix (M^2 N) and its factorisation; nothing is synthesised.
/// \throws Mismatch_error if `suspect` (or `missing`) does not have one entry per vertex.
template <typename Kernel>
Informed_observation observe_informed(const Informed_reference<Kernel>& ref,
                                      const std::vector<typename Kernel::Point_3>& suspect,
                                      const std::vector<char>* missing = nullptr,
                                      const Informed_detection_options& o = Informed_detection_options())
{
  const auto in = internal::suspect_channels(ref, suspect, missing);
  const internal::Filter_fit fit = internal::choose_filter(ref.adjacency(), ref.original(), in.S, in.present,
                                                           internal::filter_family(o, ref.adjacency().has_border), o.max_steps,
                                                           o.similarity, o.threads, o.search_patience);
  return internal::observe_fitted(ref, in.S, in.present, fit, o);
}

namespace internal {

// Where a point meets the original: the nearest face, the barycentric coordinates of the
// nearest point in it and the signed distance along the face's unit normal.
struct Surface_foot {
  std::size_t face = 0;
  std::array<double, 3> beta{};
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double distance = 0.;
};

// Barycentric coordinates of `q` (a point of the triangle a b c) by least squares, clamped
// to the triangle.
inline std::array<double, 3> barycentric(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                         const Eigen::Vector3d& c)
{
  const Eigen::Vector3d u = b - a, v = c - a, w = q - a;
  const double uu = u.dot(u), uv = u.dot(v), vv = v.dot(v), wu = w.dot(u), wv = w.dot(v);
  const double det = uu * vv - uv * uv;
  if (!(det > 0.)) return {1., 0., 0.};
  double s = std::clamp((vv * wu - uv * wv) / det, 0., 1.), t = std::clamp((uu * wv - uv * wu) / det, 0., 1.);
  if (s + t > 1.) {
    const double sum = s + t;
    s /= sum;
    t /= sum;
  }
  return {1. - s - t, s, t};
}

// The feet of `points` on the original of `ref` (an AABB tree over its non-degenerate faces),
// found on `threads` threads; a point with a non-finite coordinate gets no foot (std::nullopt).
template <typename Kernel>
std::vector<std::optional<Surface_foot>> surface_feet(const Informed_reference<Kernel>& ref,
                                                      const std::vector<typename Kernel::Point_3>& points,
                                                      unsigned threads = 1)
{
  using Point = typename Kernel::Point_3;
  using Triangle = typename Kernel::Triangle_3;
  using Primitive = CGAL::AABB_triangle_primitive<Kernel, typename std::vector<Triangle>::const_iterator>;
  const auto& x = ref.original();
  auto at = [&](Index v) { return Eigen::Vector3d(x[3 * v], x[3 * v + 1], x[3 * v + 2]); };
  std::vector<Triangle> triangles;
  std::vector<std::size_t> face_of;
  std::vector<Eigen::Vector3d> normals;
  for (std::size_t f = 0; f < ref.faces().size(); ++f) {
    const auto& t = ref.faces()[f];
    const Eigen::Vector3d n = (at(t[1]) - at(t[0])).cross(at(t[2]) - at(t[0]));
    if (!(n.norm() > 0.)) continue;
    auto p = [&](Index v) { return Point(x[3 * v], x[3 * v + 1], x[3 * v + 2]); };
    triangles.emplace_back(p(t[0]), p(t[1]), p(t[2]));
    face_of.push_back(f);
    normals.push_back(n.normalized());
  }
  std::vector<std::optional<Surface_foot>> feet(points.size());
  if (triangles.empty()) return feet;
  CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>> tree(triangles.cbegin(), triangles.cend());
  finish_distance_tree(tree);
  parallel_for(points.size(), threads, [&](std::size_t j) {
    const Eigen::Vector3d q(CGAL::to_double(points[j].x()), CGAL::to_double(points[j].y()),
                            CGAL::to_double(points[j].z()));
    if (!q.allFinite()) return;
    const auto hit = internal::closest_point_and_primitive(tree, points[j]);
    const auto k = std::size_t(hit.second - triangles.cbegin());
    const auto& t = ref.faces()[face_of[k]];
    const Eigen::Vector3d foot(CGAL::to_double(hit.first.x()), CGAL::to_double(hit.first.y()),
                               CGAL::to_double(hit.first.z()));
    feet[j] = Surface_foot{face_of[k], barycentric(foot, at(t[0]), at(t[1]), at(t[2])), normals[k],
                           normals[k].dot(q - foot)};
  });
  return feet;
}

} // namespace internal

/// \ingroup cgal_wm_informed
/// The surface reading: the observation of the file documentation read from the suspect's own
/// points instead of positions in the original's connectivity, for a suspect whose
/// connectivity differs (docs/algorithm.md §10). Remeshing, subdivision and decimation leave
/// points on or near the marked surface, while resampling onto the original reads between
/// them, where the suspect's flat faces miss the curved surface by more than the mark.
///
/// Each point p of `points` (already in the original's frame) meets the original at its
/// nearest point f, with the face's unit normal n: `d = n . (p - f)`. The model of d is the
/// normal component at f of the mark's fine field, `n . sum_i delta_i B_i(f)` (B_i interpolated
/// in the face), linear in the 3M coarse offsets delta; the tangential part of the mark is not
/// seen. Points farther than `o.surface_outlier_factor` times the median |d| are left out
/// (none when that median is 0: most of the copy lies exactly on the original).
/// The ridge least-squares estimate of delta is mapped through the closed loop's response J to
/// the re-analysed offsets e, and y_k is `a_k e_k / var(e_k)` as in observe_informed(). All of
/// this depends on the original, the record and the points, never on a key's signs, so
/// decide_informed() gives a conservative p-value for it too.
///
/// Cost: an AABB tree over the original's faces and one nearest-point query per point; a
/// (points x 3M) design matrix in blocks, its 3M x 3M Gram matrix and factorisation; with
/// `o.adapt_to_noise`, the bits' covariance (nine M x M products) and its factorisation.
/// \return the observation; its filter is the identity, its similarity the identity, its
///   residual RMS that of d after the fit over the points kept, relative to the diagonal.
template <typename Kernel>
Informed_observation observe_on_surface(const Informed_reference<Kernel>& ref,
                                        const std::vector<typename Kernel::Point_3>& points,
                                        const Informed_detection_options& o = Informed_detection_options())
{
  const Watermark_record& rec = ref.record();
  const std::size_t M = rec.marked.size(), U = 3 * M;
  Informed_observation out;
  out.y.assign(rec.bits, 0.);
  const auto feet = internal::surface_feet(ref, points, o.threads);
  std::vector<double> distances;
  for (const auto& f : feet)
    if (f) distances.push_back(std::abs(f->distance));
  if (M == 0 || distances.empty()) return out;
  // no cut when most points lie exactly on the original (part of the copy is unmarked)
  const double median = internal::median_of(std::move(distances));
  const double cut = o.surface_outlier_factor > 0. && median > 0. ? o.surface_outlier_factor * median
                                                                  : std::numeric_limits<double>::infinity();
  // responses, M per fine vertex
  const std::vector<double>& R = ref.responses();
  // A^T A and A^T d over the kept points, rows of A = n (x) sum_c beta_c R(v_c), in blocks
  constexpr std::size_t block = 2048;
  const auto u = Eigen::Index(U), m = Eigen::Index(M), b = Eigen::Index(block);
  Eigen::MatrixXd AtA = Eigen::MatrixXd::Zero(u, u), A(u, b);
  Eigen::VectorXd Atd = Eigen::VectorXd::Zero(u), d(b);
  double dd = 0.;
  std::size_t rows = 0, kept = 0;
  auto flush = [&] {
    if (rows == 0) return;
    const auto a = A.leftCols(Eigen::Index(rows));
    AtA.selfadjointView<Eigen::Lower>().rankUpdate(a); // the lower half: half the products
    Atd.noalias() += a * d.head(Eigen::Index(rows));
    rows = 0;
  };
  for (const auto& f : feet) {
    if (!f || !(std::abs(f->distance) <= cut)) continue;
    auto col = A.col(Eigen::Index(rows));
    col.setZero();
    for (int c = 0; c < 3; ++c) {
      const double* r = &R[std::size_t(ref.faces()[f->face][std::size_t(c)]) * M];
      for (std::size_t i = 0; i < M; ++i)
        for (int k = 0; k < 3; ++k) col[Eigen::Index(3 * i + std::size_t(k))] += f->beta[std::size_t(c)] * r[i] * f->normal[k];
    }
    d[Eigen::Index(rows)] = f->distance;
    dd += f->distance * f->distance;
    ++kept;
    if (++rows == block) flush();
  }
  flush();
  AtA.triangularView<Eigen::StrictlyUpper>() = AtA.transpose();
  Eigen::MatrixXd gram = AtA;
  gram.diagonal().array() += 1e-3 * gram.diagonal().mean() + std::numeric_limits<double>::min();
  const Eigen::LDLT<Eigen::MatrixXd> solver(gram);
  const Eigen::VectorXd delta = solver.solve(Atd);
  const Eigen::MatrixXd inverse = solver.solve(Eigen::MatrixXd::Identity(u, u));
  const double rss = std::max(0., dd - 2. * delta.dot(Atd) + delta.dot(AtA * delta));
  out.residual_rms = std::sqrt(rss / double(std::max<std::size_t>(1, kept))) / rec.diagonal;
  out.present = kept;
  // e = J delta per coordinate; K_cc' (M x M) is the block of the inverse between coordinates
  // c and c'
  const Eigen::MatrixXd& J = ref.coarse_response();
  Eigen::MatrixXd e(m, 3);
  for (int c = 0; c < 3; ++c) {
    Eigen::VectorXd dc(m);
    for (std::size_t i = 0; i < M; ++i) dc[Eigen::Index(i)] = delta[Eigen::Index(3 * i + std::size_t(c))];
    e.col(c) = J * dc;
  }
  auto inverse_block = [&](int c, int c2) {
    Eigen::MatrixXd K(m, m);
    for (std::size_t i = 0; i < M; ++i)
      for (std::size_t l = 0; l < M; ++l)
        K(Eigen::Index(i), Eigen::Index(l)) = inverse(Eigen::Index(3 * i + std::size_t(c)), Eigen::Index(3 * l + std::size_t(c2)));
    return K;
  };
  if (o.adapt_to_noise) {
    // the bits' estimates e_jc and their covariance, noise J K_cc' J^T between coordinates c
    // and c'; the noise from what the fit of the 3M offsets leaves
    std::vector<internal::Bit_slot> slots;
    for (std::size_t j = 0; j < M; ++j)
      for (unsigned c = 0; c < rec.marked[j].bits; ++c) slots.emplace_back(j, c);
    std::array<std::array<Eigen::MatrixXd, 3>, 3> cov;
    for (int c = 0; c < 3; ++c)
      for (int c2 = 0; c2 < 3; ++c2) cov[std::size_t(c)][std::size_t(c2)] = J * inverse_block(c, c2) * J.transpose();
    const double dof = double(kept) - double(U);
    Eigen::VectorXd spread;
    const Eigen::VectorXd v = internal::bit_values(
        rec, slots, [&](std::size_t j, unsigned c) { return e(Eigen::Index(j), Eigen::Index(c)); },
        [&](const internal::Bit_slot& p, const internal::Bit_slot& q) {
          return cov[p.second][q.second](Eigen::Index(p.first), Eigen::Index(q.first));
        },
        dof > 0. ? rss / dof : 0., &spread);
    for (std::size_t k = 0; k < slots.size(); ++k) out.y[k] = v[Eigen::Index(k)];
    CGAL_assertion(std::size_t(spread.size()) == out.y.size());
    internal::clip_outliers(out.y, spread.data(), o.outlier_clip);
    return out;
  }
  // white-noise weights: var(e_jc) = J_j K_cc J_j^T
  Eigen::MatrixXd var(m, 3);
  for (int c = 0; c < 3; ++c) var.col(c) = (J * inverse_block(c, c)).cwiseProduct(J).rowwise().sum();
  std::vector<double> spreads(out.y.size(), 0.); // of a_k e_k / v_k: a_k / sqrt(v_k)
  for (std::size_t j = 0, k = 0; j < M; ++j)
    for (unsigned c = 0; c < rec.marked[j].bits; ++c, ++k) {
      const double v = var(Eigen::Index(j), Eigen::Index(c));
      out.y[k] = v > 0. ? rec.marked[j].min_edge * e(Eigen::Index(j), Eigen::Index(c)) / v : 0.;
      spreads[k] = v > 0. ? rec.marked[j].min_edge / std::sqrt(v) : 0.;
    }
  internal::clip_outliers(out.y, spreads, o.outlier_clip);
  return out;
}

/// \ingroup cgal_wm_informed
/// The vertex reading: the observation of observe_informed() from a suspect's own points, each
/// original vertex i standing for the point nearest `L(O)_i`, L the mask of Loop
/// subdivision's old vertices (`Linear_filter::loop`). One Loop step of the marked mesh M puts
/// a point exactly at `L(M)_i`, at the mark's distance from `L(O)_i`, and the filter L then
/// reads the mark as exactly as if the connectivity had been kept; resampling reads between
/// the points, where the subdivided surface lies off the original by more than the mark. A
/// vertex whose point is farther from `L(O)_i` than half its mean edge length is left out (the
/// copy lacks it). The similarity is fitted as for observe_informed()
/// (`o.similarity`). The matching depends on the points, never on a key's signs, so
/// decide_informed() gives a conservative p-value for it too. The detector uses it instead of
/// the resampled positions when it keeps 90 % of the vertices and leaves a smaller residual
/// (Watermark_detector, docs/algorithm.md §10).
///
/// Cost: a k-d tree over the points and one nearest-point query per original vertex; then as
/// observe_informed() for one filter.
/// \param points the suspect's points, in the original's frame (at least one)
/// \return the observation; its filter is `Linear_filter::loop`
template <typename Kernel>
Informed_observation observe_matched(const Informed_reference<Kernel>& ref,
                                     const std::vector<typename Kernel::Point_3>& points,
                                     const Informed_detection_options& o = Informed_detection_options())
{
  using Point_3 = typename Kernel::Point_3;
  const std::size_t N = ref.vertex_count();
  Informed_observation out;
  out.y.assign(ref.record().bits, 0.);
  out.filter = Linear_filter{Linear_filter::loop, 1., 0., 1};
  if (points.empty() || N == 0) return out;
  std::vector<double> LO = ref.original();
  internal::apply_linear_filter(ref.adjacency(), out.filter, LO, 3);
  const internal::Indexed_point_tree<Point_3> tree(points);
  std::vector<double> S(3 * N), distances(N);
  internal::parallel_for(N, o.threads, [&](std::size_t i) {
    const Point_3 q(LO[3 * i], LO[3 * i + 1], LO[3 * i + 2]);
    const Point_3& p = points[tree.nearest(q)];
    for (int c = 0; c < 3; ++c) S[3 * i + std::size_t(c)] = CGAL::to_double(p[c]);
    distances[i] = std::sqrt(CGAL::to_double(CGAL::squared_distance(p, q)));
  });
  // a point farther than half the vertex's mean edge is not its image (the copy lacks it)
  const internal::Vertex_adjacency& adj = ref.adjacency();
  const std::vector<double>& O = ref.original();
  std::vector<char> present(N, 0);
  for (std::size_t i = 0; i < N; ++i) {
    double sum = 0.;
    for (std::size_t e = adj.begin[i]; e < adj.begin[i + 1]; ++e) {
      const std::size_t j = adj.nbr[e];
      sum += std::sqrt((O[3 * i] - O[3 * j]) * (O[3 * i] - O[3 * j]) + (O[3 * i + 1] - O[3 * j + 1]) * (O[3 * i + 1] - O[3 * j + 1]) +
                       (O[3 * i + 2] - O[3 * j + 2]) * (O[3 * i + 2] - O[3 * j + 2]));
    }
    const std::size_t d = adj.degree(i);
    present[i] = d > 0 && distances[i] <= 0.5 * sum / double(d) && std::isfinite(S[3 * i] + S[3 * i + 1] + S[3 * i + 2]);
  }
  auto [g, cost] = internal::fit_frame(LO, S, present, o.similarity);
  return internal::observe_fitted(ref, S, present, internal::Filter_fit{out.filter, g, cost}, o);
}

namespace internal {

// The three readings of a resampled suspect: observe_informed() of its positions `suspect`,
// and observe_matched() and observe_on_surface() of its own `points`.
struct Informed_readings {
  Informed_observation resampled, matched, on_surface;
};

// The three readings on `o.threads` threads. Their work is cut into serial tasks, given
// longest first: the surface reading, the filter search's tasks (the costliest, relaxation,
// bi-Laplacian and cotangent, first) and the vertex reading. The thread that ends the last
// family reads the resampled positions with the filter found. The surface reading also takes
// the threads that no task would use. No reading depends on the threads or on the order the
// tasks run in: the observations are those of the three calls one after the other.
template <typename Kernel>
Informed_readings observe_readings(const Informed_reference<Kernel>& ref,
                                   const std::vector<typename Kernel::Point_3>& suspect, const std::vector<char>* missing,
                                   const std::vector<typename Kernel::Point_3>& points, const Informed_detection_options& o)
{
  const Suspect_channels in = suspect_channels(ref, suspect, missing);
  const std::vector<Linear_filter> families = filter_family(o, ref.adjacency().has_border);
  Filter_search search(ref.adjacency(), ref.original(), in.S, in.present, families, o.max_steps, o.similarity,
                       o.search_patience);
  const std::size_t F = search.size(), tasks = F + 2;
  Informed_detection_options one = o, wide = o;
  one.threads = 1;
  wide.threads = o.threads > tasks ? unsigned(o.threads - tasks + 1) : 1u;
  Informed_readings r;
  std::atomic<std::size_t> families_left(F);
  parallel_tasks(tasks, o.threads, [&](std::size_t t) {
    if (t == 0) {
      r.on_surface = observe_on_surface(ref, points, wide);
    } else if (t == tasks - 1) {
      r.matched = observe_matched(ref, points, one);
    } else {
      search.run(F - t);
      if (families_left.fetch_sub(1, std::memory_order_acq_rel) == 1)
        r.resampled = observe_fitted(ref, in.S, in.present, search.result(), o);
    }
  });
  if (F == 0) r.resampled = observe_fitted(ref, in.S, in.present, search.result(), o);
  return r;
}

} // namespace internal

/// \ingroup cgal_wm_informed
/// The decision on an observation for `key`, with the null tail of its values prepared once
/// (`Rademacher_tail(obs.y)`), so that deciding for many keys costs O(bits) each (plus the
/// Viterbi decoder when `record` carries a text): T, its conservative p-value, the soft
/// values and the decoded message.
/// \pre `obs` was observed with an `Informed_reference` of `record` and `null` was built
///   from `obs.y`; else `Mismatch_error`.
inline Informed_detection_result decide_informed(const Watermark_record& record, const Informed_observation& obs,
                                                 const Rademacher_tail& null, const std::string& key,
                                                 double max_false_positive_rate = 1e-6)
{
  if (obs.y.size() != record.bits)
    throw Mismatch_error("cgal_wm: the observation has " + std::to_string(obs.y.size()) + " values for " +
                         std::to_string(record.bits) + " watermark bits");
  const auto nonzero = std::size_t(
      std::count_if(obs.y.begin(), obs.y.end(), [](double v) { return std::isfinite(v) && v != 0.; }));
  if (null.weights() != nonzero)
    throw Mismatch_error("cgal_wm: the null tail has " + std::to_string(null.weights()) +
                         " weights for an observation of " + std::to_string(nonzero) + " non-zero values");
  Informed_detection_result r;
  r.max_false_positive_rate = max_false_positive_rate;
  r.filter = obs.filter;
  r.residual_rms = obs.residual_rms;
  const std::vector<int> w = internal::informed_reference_bits(record, key);
  double scale = 0.;
  for (std::size_t k = 0; k < obs.y.size(); ++k) {
    r.statistic += w[k] * obs.y[k];
    r.energy += obs.y[k] * obs.y[k];
    scale = std::max(scale, std::abs(obs.y[k]));
    (obs.y[k] != 0. ? r.bits : r.erased) += 1;
  }
  r.z = r.energy > 0. ? r.statistic / std::sqrt(r.energy) : 0.;
  r.p_value = null.p_value(r.statistic);
  r.detected = r.p_value <= max_false_positive_rate;
  r.soft = obs.y;
  if (scale > 0.)
    for (double& v : r.soft) v /= scale;
  if (record.message_bytes > 0) {
    r.has_message = true;
    const auto msg = decode_message(r.soft, record.message_bytes, key);
    r.message_valid = msg.valid;
    if (msg.valid) r.message = msg.text;
  }
  return r;
}

/// \ingroup cgal_wm_informed
/// The decision on an observation for `key`: T, its conservative p-value, the soft values and,
/// when `record` carries a text, the message decoded from them. Builds the null tail of the
/// values (`Rademacher_tail`, about 2 ms for 250 bits); for many keys on one observation, build
/// it once and use the overload that takes it.
/// \pre `obs` was observed with an `Informed_reference` of `record`; else `Mismatch_error`.
inline Informed_detection_result decide_informed(const Watermark_record& record, const Informed_observation& obs,
                                                 const std::string& key,
                                                 double max_false_positive_rate = 1e-6)
{
  return decide_informed(record, obs, Rademacher_tail(obs.y), key, max_false_positive_rate);
}

/// \ingroup cgal_wm_informed
/// `observe_informed()` then `decide_informed()` at `o.max_false_positive_rate`.
template <typename Kernel>
Informed_detection_result detect_informed(const Informed_reference<Kernel>& ref,
                                          const std::vector<typename Kernel::Point_3>& suspect, const std::string& key,
                                          const std::vector<char>* missing = nullptr,
                                          const Informed_detection_options& o = Informed_detection_options())
{
  return decide_informed(ref.record(), observe_informed(ref, suspect, missing, o), key, o.max_false_positive_rate);
}

/// \ingroup cgal_wm_informed
/// One-shot form: builds the `Informed_reference` of `pyramid` and `record` (the costly part;
/// keep one to test many suspects or keys) and runs the detection above.
/// \throws Record_error, Mismatch_error as the two steps do.
template <typename Kernel>
Informed_detection_result detect_informed(const Mesh_pyramid<Kernel>& pyramid, const Watermark_record& record,
                                          const std::string& key, const std::vector<typename Kernel::Point_3>& suspect,
                                          const std::vector<char>* missing = nullptr,
                                          const Informed_detection_options& o = Informed_detection_options())
{
  return detect_informed(Informed_reference<Kernel>(pyramid, record), suspect, key, missing, o);
}

} // namespace cgal_wm

#endif // CGAL_WM_INFORMED_DETECTION_H
