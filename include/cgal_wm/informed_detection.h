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
/// (identity, uniform Laplacian, Taubin) and a similarity G that bring G(H(O)) closest to S (G
/// undoes what registration did to a shrunk copy). Writing the mark of one coordinate as
/// `sum_i delta_i B_i` (B_i the response to a unit coarse offset of marked vertex i), it
/// estimates the offsets from `G^-1(S) - H(O)` by ridge least squares against the filtered
/// fields `H(B_i)` over present vertices, maps them through the closed loop's response J to
/// estimates `e_k` of the re-analysed offsets the embedding drove to `a_k w_k` (what the sign
/// test reads), and weighs each by `a_k / var(e_k)` (its white-noise variance): `y_k`, and
/// `T = sum_k w_k y_k`. (`Informed_reference::goal_to_offset()` is the embedding's linear model
/// of the whole mark, `D = sum_k w_k a_k sum_i G_ik B_i`.) H, G and the y_k depend on the original,
/// the record and the suspect only, never on the key's signs, so when S does not
/// carry these signs they are fair coins conditional on y and
/// `P(T >= t | y)` is the tail of a weighted Rademacher sum, bounded by
/// `rademacher_p_value()` (statistics.h) — never by a Gaussian approximation.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/linear_filters.h>
#include <cgal_wm/payload.h>
#include <cgal_wm/pyramid.h>
#include <cgal_wm/random.h>
#include <cgal_wm/record.h>
#include <cgal_wm/similarity.h>
#include <cgal_wm/statistics.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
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
  /// Also try Taubin smoothing with factors `taubin_lambda`, `taubin_mu`. Default true.
  bool taubin = true;
  double taubin_lambda = 0.5; ///< default 0.5
  double taubin_mu = -0.53;   ///< default -0.53
  /// Steps tried per family: 1 to `max_steps`. Default 60; 0 keeps the identity only.
  unsigned max_steps = 60;
  /// Fit each filter together with a similarity G (G(H(O)) closest to S), and read the mark
  /// from G^-1(S) - H(O): registration fits a smoothed copy to the original by a similarity
  /// that makes up for the shrinkage, which no filter of the family undoes. Default true.
  bool similarity = true;
  /// Decision: detected when the p-value is at most this. Default 1e-6.
  double max_false_positive_rate = 1e-6;
};

/// \ingroup cgal_wm_informed
/// The outcome of an informed detection.
struct Informed_detection_result {
  double statistic = 0.;  ///< T = sum_k w_k y_k
  double energy = 0.;     ///< sum_k y_k^2
  /// T / sqrt(energy): information only; the p-value comes from the Rademacher tail.
  double z = 0.;
  /// Conservative P(T >= statistic | y) for a suspect without these signs (exact for at most
  /// 16 non-zero y_k, the Chernoff bound otherwise).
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

/// \ingroup cgal_wm_informed
/// What the informed detector precomputes once per original and record: the sparse fine-mesh
/// responses `B_j` of the marked vertices and the original's 1-rings. Building costs one
/// zero-detail synthesis of all marked vertices at once (the embedder's response columns);
/// memory is the responses' support (a few rings around each marked vertex) plus the rings.
template <typename Kernel = CGAL::Exact_predicates_inexact_constructions_kernel>
class Informed_reference {
public:
  using Point_3 = typename Kernel::Point_3;

  /// \param pyramid the original's pyramid, as the embedding built it
  /// \param record the embedding record made from that original
  /// \throws Record_error if the record does not belong to the pyramid's original or level.
  Informed_reference(const Mesh_pyramid<Kernel>& pyramid, const Watermark_record& record) : record_(record)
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
    original_.reserve(3 * N);
    for (const auto& p : pyramid.original_positions())
      for (int c = 0; c < 3; ++c) original_.push_back(CGAL::to_double(p[c]));
    compute_responses(pyramid);
  }

  /// The record.
  const Watermark_record& record() const { return record_; }
  /// Fine vertex count of the original.
  std::size_t vertex_count() const { return adjacency_.size(); }
  /// The original's 1-rings (internal representation).
  const internal::Vertex_adjacency& adjacency() const { return adjacency_; }
  /// The original's positions, x y z per vertex.
  const std::vector<double>& original() const { return original_; }
  /// Sparse fine response (vertex, value) to a unit coarse offset of marked vertex j (record order).
  const std::vector<std::pair<internal::Index, double>>& response(std::size_t j) const { return responses_[j]; }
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
  void compute_responses(const Mesh_pyramid<Kernel>& pyramid)
  {
    const std::size_t N = vertex_count(), M = record_.marked.size();
    const std::size_t block = std::max<std::size_t>(1, std::min<std::size_t>(M, (std::size_t(1) << 24) / N));
    responses_.resize(M);
    Eigen::MatrixXd J(M, M);
    std::vector<double> values;
    for (std::size_t j0 = 0; j0 < M; j0 += block) {
      const std::size_t B = std::min(block, M - j0);
      values.assign(N * B, 0.);
      for (std::size_t b = 0; b < B; ++b) values[std::size_t(record_.marked[j0 + b].vertex) * B + b] = 1.;
      pyramid.subdivide_channels(values, B, record_.level);
      for (std::size_t i = 0; i < N; ++i)
        for (std::size_t b = 0; b < B; ++b)
          if (values[i * B + b] != 0.) responses_[j0 + b].emplace_back(internal::Index(i), values[i * B + b]);
      pyramid.replay_channels(values, B, record_.level);
      for (std::size_t i = 0; i < M; ++i)
        for (std::size_t b = 0; b < B; ++b)
          J(Eigen::Index(i), Eigen::Index(j0 + b)) = values[std::size_t(record_.marked[i].vertex) * B + b];
    }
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
  std::vector<double> original_;
  std::vector<std::vector<std::pair<internal::Index, double>>> responses_;
  Eigen::MatrixXd goal_to_offset_, coarse_response_;
};

namespace internal {

// The filters of the family searched (without the identity, which is always tried).
inline std::vector<Linear_filter> filter_family(const Informed_detection_options& o)
{
  std::vector<Linear_filter> families;
  for (double l : o.laplacian_lambdas) families.push_back({Linear_filter::laplacian, l, 0., 1});
  if (o.taubin) families.push_back({Linear_filter::taubin, o.taubin_lambda, o.taubin_mu, 1});
  return families;
}

} // namespace internal

namespace internal {

// (H B)^T diag(present) (H B) for the responses B_i of the marked vertices (M x M).
template <typename Kernel>
Eigen::MatrixXd filtered_gram(const Informed_reference<Kernel>& ref, const Linear_filter& H,
                              const std::vector<char>& present)
{
  const std::size_t N = ref.vertex_count(), M = ref.record().marked.size();
  std::vector<double> x(N * M, 0.);
  for (std::size_t i = 0; i < M; ++i)
    for (const auto& [v, b] : ref.response(i)) x[std::size_t(v) * M + i] = b;
  apply_linear_filter(ref.adjacency(), H, x, M);
  for (std::size_t v = 0; v < N; ++v)
    if (!present[v]) std::fill(x.begin() + std::ptrdiff_t(v * M), x.begin() + std::ptrdiff_t((v + 1) * M), 0.);
  const Eigen::Map<const Eigen::MatrixXd> X(x.data(), Eigen::Index(M), Eigen::Index(N));
  return X * X.transpose();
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
};

/// \ingroup cgal_wm_informed
/// Reads the observation of the file documentation from positions in the original's
/// connectivity and vertex order (registered and resampled if need be). A vertex flagged in
/// `missing` (one flag per vertex, optional), or with a non-finite coordinate, is absent: it is
/// left out of the filter fit and of every y_k, and the bits of a missing marked vertex are
/// erased (y_k = 0), as in the sign test.
///
/// Cost: the filter search, (families x `max_steps`) uniform Laplacian steps on 3 channels
/// (5 x 60 sweeps over the 1-rings by default) and as many O(N) similarity fits; the chosen filter applied to the M marked
/// vertices' responses (M channels) and its transpose to the residual (3); an M x M Gram
/// matrix (M^2 N) and its factorisation; nothing is synthesised.
/// \throws Mismatch_error if `suspect` (or `missing`) does not have one entry per vertex.
template <typename Kernel>
Informed_observation observe_informed(const Informed_reference<Kernel>& ref,
                                      const std::vector<typename Kernel::Point_3>& suspect,
                                      const std::vector<char>* missing = nullptr,
                                      const Informed_detection_options& o = Informed_detection_options())
{
  const std::size_t N = ref.vertex_count();
  const Watermark_record& rec = ref.record();
  if (suspect.size() != N || (missing && missing->size() != N))
    throw Mismatch_error("cgal_wm: the suspect has " + std::to_string(suspect.size()) + " positions (and " +
                         std::to_string(missing ? missing->size() : N) + " missing flags) for " + std::to_string(N) +
                         " original vertices; resample it onto the original first");
  std::vector<double> S(3 * N);
  std::vector<char> present(N, 1);
  for (std::size_t i = 0; i < N; ++i) {
    for (int c = 0; c < 3; ++c) S[3 * i + c] = CGAL::to_double(suspect[i][c]);
    if ((missing && (*missing)[i]) || !std::isfinite(S[3 * i] + S[3 * i + 1] + S[3 * i + 2])) present[i] = 0;
  }
  Informed_observation out;
  const internal::Filter_fit fit = internal::choose_filter(ref.adjacency(), ref.original(), S, present,
                                                           internal::filter_family(o), o.max_steps, o.similarity);
  const Linear_filter& H = fit.filter;
  out.filter = H;
  out.similarity = fit.similarity;
  const auto kept = std::size_t(std::count(present.begin(), present.end(), char(1)));
  out.residual_rms = std::sqrt(fit.cost / double(std::max<std::size_t>(1, kept))) / fit.similarity.scale / rec.diagonal;
  // <m (G^-1(S) - H(O)), H(B_i)> = <H^T (m (G^-1(S) - H(O))), B_i>
  const Similarity back = fit.similarity.inverse();
  std::vector<double> res = ref.original();
  internal::apply_linear_filter(ref.adjacency(), H, res, 3);
  for (std::size_t i = 0; i < N; ++i) {
    const Eigen::Vector3d s = present[i] ? back(Eigen::Vector3d(S[3 * i], S[3 * i + 1], S[3 * i + 2])) : Eigen::Vector3d::Zero();
    for (int c = 0; c < 3; ++c) res[3 * i + c] = present[i] ? s[c] - res[3 * i + c] : 0.;
  }
  internal::apply_linear_filter(ref.adjacency(), H, res, 3, true);
  // the mark of coordinate c is sum_i delta_ic B_i: least squares (ridge) estimates of the
  // coarse offsets from the filtered fields, then of the re-analysed offsets e = J delta that
  // the embedding drove to a_k w_k; each weighted by a_k / var(e_k) (white-noise variance)
  const std::size_t M = rec.marked.size();
  Eigen::MatrixXd corr(Eigen::Index(M), 3);
  for (std::size_t i = 0; i < M; ++i)
    for (int c = 0; c < 3; ++c) {
      double s = 0.;
      for (const auto& [v, b] : ref.response(i)) s += b * res[3 * std::size_t(v) + c];
      corr(Eigen::Index(i), c) = s;
    }
  Eigen::MatrixXd gram = internal::filtered_gram(ref, H, present);
  if (M > 0) gram.diagonal().array() += 1e-3 * gram.diagonal().mean() + std::numeric_limits<double>::min();
  const Eigen::LDLT<Eigen::MatrixXd> solver(gram);
  const Eigen::MatrixXd& J = ref.coarse_response();
  const Eigen::MatrixXd e = J * solver.solve(corr), var = J * solver.solve(J.transpose());
  out.y.reserve(rec.bits);
  for (std::size_t j = 0; j < M; ++j) {
    const double v = var(Eigen::Index(j), Eigen::Index(j));
    for (unsigned c = 0; c < rec.marked[j].bits; ++c)
      out.y.push_back(present[rec.marked[j].vertex] && v > 0. ? rec.marked[j].min_edge * e(Eigen::Index(j), c) / v : 0.);
  }
  return out;
}

/// \ingroup cgal_wm_informed
/// The decision on an observation for `key`: T, its conservative p-value, the soft values and,
/// when `record` carries a text, the message decoded from them. Costs O(bits) (plus the
/// Viterbi decoder for a message), so one observation serves any number of keys.
/// \pre `obs` was observed with an `Informed_reference` of `record`; else `Mismatch_error`.
inline Informed_detection_result decide_informed(const Watermark_record& record, const Informed_observation& obs,
                                                 const std::string& key,
                                                 double max_false_positive_rate = 1e-6)
{
  if (obs.y.size() != record.bits)
    throw Mismatch_error("cgal_wm: the observation has " + std::to_string(obs.y.size()) + " values for " +
                         std::to_string(record.bits) + " watermark bits");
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
  r.p_value = rademacher_p_value(obs.y, r.statistic);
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
