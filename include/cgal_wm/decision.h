// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_DECISION_H
#define CGAL_WM_DECISION_H

/// \file decision.h
/// The decision on extracted bits (docs/algorithm.md §5): their linear correlation with the
/// key's bits (eq. 7), its exact false-positive probability (statistics.h) and the verdict;
/// the union bound that combines the sign test with the informed detector; the outcome a
/// detection reports (Detection_result).

#include <cgal_wm/defaults.h>
#include <cgal_wm/exceptions.h>
#include <cgal_wm/payload.h>
#include <cgal_wm/random.h>
#include <cgal_wm/similarity.h>
#include <cgal_wm/statistics.h>
#include <cgal_wm/watermark_record.h>

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// The p-value of Detection_statistic::combined: `min(1, 2 min(p_sign, p_informed))`. When
/// both arguments are valid p-values (P(p <= a) <= a under the null) so is the result, by the
/// union bound, whatever their dependence.
inline double combined_p_value(double p_sign, double p_informed)
{
  return std::min(1., 2. * std::min(p_sign, p_informed));
}

/// \ingroup cgal_wm_watermark
/// The name of `s` ("sign", "informed", "combined").
inline const char* statistic_name(Detection_statistic s)
{
  return s == Detection_statistic::sign ? "sign" : (s == Detection_statistic::informed ? "informed" : "combined");
}

/// \ingroup cgal_wm_watermark
/// The statistic named `name`.
/// \throws Error for any other name.
inline Detection_statistic statistic_from_name(const std::string& name)
{
  for (auto s : {Detection_statistic::sign, Detection_statistic::informed, Detection_statistic::combined})
    if (name == statistic_name(s)) return s;
  throw Error("cgal_wm: unknown detection statistic '" + name + "' (sign, informed or combined)");
}

/// \ingroup cgal_wm_watermark
/// The outcome of a detection.
struct Detection_result {
  /// The verdict: `p_value <= max_false_positive_rate`.
  bool detected = false;
  /// Exact probability, for an unmarked mesh (extracted bits independent and fair), of a
  /// correlation at least this large.
  double p_value = 1.;
  /// The requested false-positive rate.
  double max_false_positive_rate = defaults::max_false_positive_rate;
  /// Linear correlation (eq. 7) of the extracted and the embedded bits, erasures excluded.
  double correlation = 0.;
  /// The correlation threshold for the requested false-positive rate.
  double threshold = 1.;
  /// Bits compared (embedded bits minus erasures).
  std::size_t bits = 0;
  /// Erased bits (offset exactly zero, or vertex reported missing).
  std::size_t erased = 0;
  /// The record carries a text message.
  bool has_message = false;
  /// The message decoded and its CRC matched.
  bool message_valid = false;
  /// The text decoded from the suspect (empty unless `message_valid`); it is read from the
  /// extracted bits alone, never copied from the record.
  std::string message;
  /// The extracted bits (+1, -1, 0 for erased), in record order.
  std::vector<int> extracted;

  /// \name The statistic (see Detection_statistic)
  /// @{
  Detection_statistic statistic = Detection_statistic::sign; ///< the statistic `p_value` comes from
  double sign_p_value = 1.;     ///< the sign test's p-value (always computed)
  /// The informed detector's p-value (1 when it did not run). For a resampled suspect it is
  /// `min(1, 2 min(p_resampled, surface_p_value))`: the reading of the resampled positions
  /// and the surface reading of the suspect's own points (observe_on_surface()).
  double informed_p_value = 1.;
  double informed_z = 0.;       ///< T / sqrt(sum y^2) of the reading with the smaller p-value, information only
  /// The attack filter the resampled reading estimated, or "surface" when the surface reading
  /// had the smaller p-value (empty when the informed detector did not run).
  std::string informed_filter;
  double surface_p_value = 1.;  ///< the surface reading's p-value (1 when it did not run)
  double surface_z = 0.;        ///< its T / sqrt(sum y^2), information only
  /// @}

  /// \name Filled by `Watermark_detector::detect_copy()`
  /// @{
  bool registered = false;            ///< the suspect was registered onto the original
  Similarity transform;               ///< suspect -> original frame (identity if not registered)
  /// RMS distance after registration / diagonal, over the kept pairs: ICP pairs, or vertex
  /// pairs when the suspect has the original's connectivity (the fit then uses those)
  double registration_residual = 0.;
  bool resampled = false;             ///< the suspect was resampled onto the original's connectivity
  std::size_t matched = 0, projected = 0, missing = 0; ///< resampling counts (vertices)
  double registration_seconds = 0., resampling_seconds = 0., extraction_seconds = 0.;
  /// @}
};

/// \ingroup cgal_wm_watermark
/// The decision on extracted bits: their correlation with the bits of `key` (and of the
/// record's message), its exact p-value among the bits not erased, and the message read
/// from the extracted bits. The message decoder gets the extracted bits as its soft values,
/// so it decides on hard values (±1, 0 for an erasure); Watermark_detector falls back on the
/// informed detector's soft values when these fail the CRC.
inline Detection_result decide_watermark(const std::vector<int>& extracted, const Watermark_record& record,
                                         const std::string& key,
                                         double max_false_positive_rate = defaults::max_false_positive_rate)
{
  Detection_result d;
  d.max_false_positive_rate = max_false_positive_rate;
  d.extracted = extracted;
  // The reference bits come from the key (and, for a message, the text kept in the record);
  // the message is read from the extracted bits independently, so an unreadable message
  // does not prevent a decision on the correlation.
  std::vector<int> w;
  if (record.message_bytes > 0) {
    d.has_message = true;
    const std::vector<double> soft(extracted.begin(), extracted.end());
    const auto msg = decode_message(soft, record.message_bytes, key);
    d.message_valid = msg.valid;
    if (msg.valid) d.message = msg.text;
    w = encode_message(record.message, key, record.bits);
  } else {
    w = watermark_bits(key, record.bits);
  }
  const auto c = linear_correlation(extracted, w);
  d.correlation = c.value;
  d.bits = c.bits;
  d.erased = c.erased;
  std::vector<int> kept;
  for (std::size_t k = 0; k < w.size(); ++k)
    if (extracted[k] != 0) kept.push_back(w[k]);
  const auto plus = std::size_t(std::count(kept.begin(), kept.end(), 1));
  const Correlation_null_distribution null(kept.size(), plus);
  d.p_value = null.tail(d.correlation);
  d.threshold = null.threshold(max_false_positive_rate);
  d.detected = d.p_value <= max_false_positive_rate;
  return d;
}

} // namespace cgal_wm

#endif // CGAL_WM_DECISION_H
