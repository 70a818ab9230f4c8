// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_DETECTION_H
#define CGAL_WM_DETECTION_H

/// \file detection.h
/// Detection and the decision (docs/algorithm.md §5): replay the original's pyramid on the
/// suspect (in the original's connectivity, after copy_alignment.h for any other copy),
/// extract the bits (extraction.h), correlate with the key's bits (eq. 7) and decide from the
/// exact false-positive probability (statistics.h).

#include <cgal_wm/copy_alignment.h>
#include <cgal_wm/defaults.h>
#include <cgal_wm/embedding.h>
#include <cgal_wm/exceptions.h>
#include <cgal_wm/extraction.h>
#include <cgal_wm/informed_detection.h>
#include <cgal_wm/internal/watermark_original.h>
#include <cgal_wm/payload.h>
#include <cgal_wm/random.h>
#include <cgal_wm/record.h>
#include <cgal_wm/statistics.h>

#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <memory>
#include <optional>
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
  double informed_p_value = 1.; ///< the informed detector's p-value (1 when it did not run)
  double informed_z = 0.;       ///< its T / sqrt(sum y^2), information only
  std::string informed_filter;  ///< the attack filter it estimated (empty when it did not run)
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
/// so today it decides on hard values (±1, 0 for an erasure).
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

/// \ingroup cgal_wm_watermark
/// Detects watermarks of one original: built from the original mesh and a record, it rebuilds
/// the original's pyramid exactly as the embedding did (or shares an embedder's) and then
/// tests suspects.
///
/// Thread safety: everything the sign test needs is computed in the constructors; the informed
/// detector's reference is built on its first use under `std::call_once`. The `detect`
/// functions are const and may run in several threads at once. `set_extractor()` and
/// `set_statistic()` are not synchronised: call them before sharing the detector.
template <typename Kernel = CGAL::Exact_predicates_inexact_constructions_kernel>
class Watermark_detector {
public:
  using Point_3 = typename Kernel::Point_3;

  /// \param np optional named parameters: `vertex_point_map` of `original` (default: internal
  ///   point map).
  /// \throws Record_error if `record` was not made from `original`; Invalid_mesh_error for a
  ///   mesh the pyramid cannot take.
  template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
  Watermark_detector(const TriangleMesh& original, const Watermark_record& record,
                     const NamedParameters& np = CGAL::parameters::default_values())
      : record_(record)
  {
    internal::check_input_mesh(original, internal::point_map_of(original, np));
    if (!internal::is_original_of<Kernel>(original, record, np))
      throw Record_error("cgal_wm: this record was not made from this original mesh (vertex count, faces or "
                         "coordinates differ)");
    original_ = std::make_shared<const internal::Watermark_original<Kernel>>(
        original, record.pyramid_coarse_vertices, record.min_triangle_angle, record.max_normal_change, np);
    if (original_->pyramid().coarse_vertex_count() > record.level)
      throw Record_error("cgal_wm: the original's pyramid does not reach the record's level");
    level_ = &original_->level(record.level);
  }

  /// Shares the pyramid and analysed levels of `embedder` (which marked the copies of
  /// `record`): no rebuild, so a model shop can test a leaked copy against every buyer's
  /// record cheaply.
  /// \throws Record_error if `record` was not made from the embedder's original and options.
  Watermark_detector(const Watermark_embedder<Kernel>& embedder, const Watermark_record& record)
      : record_(record), original_(embedder.shared_original())
  {
    const auto& o = *original_;
    if (record.original_digest != o.digest() || record.vertices != o.pyramid().fine_vertex_count() ||
        record.min_triangle_angle != o.min_triangle_angle() || record.max_normal_change != o.max_normal_change() ||
        record.level < o.pyramid().coarse_vertex_count())
      throw Record_error("cgal_wm: this record was not made with this embedder's original and pyramid");
    level_ = &original_->level(record.level);
  }

  /// The original's pyramid.
  const Mesh_pyramid<Kernel>& pyramid() const { return original_->pyramid(); }
  /// The record.
  const Watermark_record& record() const { return record_; }
  /// The extractor in use: the one set with set_extractor(), else the record's.
  Extractor extractor() const { return extractor_ ? *extractor_ : extractor_from_name(record_.extractor); }
  /// Uses `e` instead of the record's extractor.
  void set_extractor(Extractor e) { extractor_ = e; }
  /// Goes back to the record's extractor.
  void reset_extractor() { extractor_.reset(); }
  /// The statistic decided on. Default `defaults::statistic` (Detection_statistic::combined).
  Detection_statistic statistic() const { return statistic_; }
  /// Decides on `s` instead (not synchronised, like set_extractor()).
  void set_statistic(Detection_statistic s) { statistic_ = s; }

  /// Tests positions in the original's connectivity and vertex order for the watermark of
  /// `key`, at false-positive rate `max_false_positive_rate`. Vertices flagged in `missing`
  /// (one flag per vertex, optional) count as erasures.
  /// \throws Mismatch_error if `suspect` does not have one position per original vertex.
  Detection_result detect(const std::vector<Point_3>& suspect, const std::string& key,
                          double max_false_positive_rate = defaults::max_false_positive_rate,
                          const std::vector<char>* missing = nullptr) const
  {
    if (suspect.size() != record_.vertices)
      throw Mismatch_error("cgal_wm: the suspect has " + std::to_string(suspect.size()) + " vertices, the original " +
                           std::to_string(record_.vertices) +
                           "; use detect_copy() for a copy with other connectivity");
    Detection_result d = decide_watermark(extract_watermark_bits(*level_, suspect, record_, extractor(), missing),
                                          record_, key, max_false_positive_rate);
    d.sign_p_value = d.p_value;
    d.statistic = statistic_;
    if (statistic_ != Detection_statistic::sign) add_informed(d, suspect, key, max_false_positive_rate, missing);
    return d;
  }

  /// Same as above for a mesh; it must have the original's connectivity and vertex order.
  /// \throws Mismatch_error otherwise.
  template <typename TriangleMesh>
  Detection_result detect(const TriangleMesh& suspect, const std::string& key,
                          double max_false_positive_rate = defaults::max_false_positive_rate) const
  {
    check_same_connectivity(pyramid(), suspect);
    return detect(internal::to_points<Point_3>(get_positions(suspect)), key, max_false_positive_rate);
  }

  /// Tests any copy: `suspect` is registered onto the original and, when it does not have the
  /// original's connectivity (other vertex count, order or faces), resampled onto it
  /// (align_copy()); vertices the suspect lacks count as erasures. The original is the
  /// pyramid's own (its positions and faces). The result reports the transform, the residual
  /// and the time per stage.
  /// \throws Mismatch_error if the connectivity differs and resampling is switched off.
  template <typename TriangleMesh>
  Detection_result detect_copy(const TriangleMesh& suspect, const std::string& key,
                               double max_false_positive_rate = defaults::max_false_positive_rate,
                               const Copy_detection_options& o = Copy_detection_options()) const
  {
    const auto original = internal::original_mesh<TriangleMesh>(pyramid());
    return detect_aligned(align_copy(pyramid(), original, suspect, record_.diagonal, o), key, max_false_positive_rate);
  }

  /// The same, registering and resampling onto `original` as given.
  /// \throws Record_error if `original` is not the mesh of the record; as above otherwise.
  template <typename TriangleMesh>
  Detection_result detect_copy(const TriangleMesh& original, const TriangleMesh& suspect, const std::string& key,
                               double max_false_positive_rate = defaults::max_false_positive_rate,
                               const Copy_detection_options& o = Copy_detection_options()) const
  {
    if (!internal::is_original_of<Kernel>(original, record_, CGAL::parameters::default_values()))
      throw Record_error("cgal_wm: detect_copy() was given another original than the record's");
    return detect_aligned(align_copy(pyramid(), original, suspect, record_.diagonal, o), key, max_false_positive_rate);
  }

private:
  // The informed detector's reference, built on first use (std::call_once: detect() may run in
  // several threads at once); shared by copies of the detector.
  struct Informed_cache {
    std::once_flag once;
    std::unique_ptr<const Informed_reference<Kernel>> reference;
  };

  const Informed_reference<Kernel>& informed_reference() const
  {
    std::call_once(informed_->once, [&] {
      informed_->reference = std::make_unique<const Informed_reference<Kernel>>(pyramid(), record_);
    });
    return *informed_->reference;
  }

  // Runs the informed detector on `suspect` and decides on the statistic in force.
  void add_informed(Detection_result& d, const std::vector<Point_3>& suspect, const std::string& key, double pfa,
                    const std::vector<char>* missing) const
  {
    Informed_detection_options o;
    o.max_false_positive_rate = pfa;
    const auto inf = detect_informed(informed_reference(), suspect, key, missing, o);
    d.informed_p_value = inf.p_value;
    d.informed_z = inf.z;
    d.informed_filter = inf.filter.description();
    d.p_value = statistic_ == Detection_statistic::informed ? inf.p_value : combined_p_value(d.sign_p_value, inf.p_value);
    d.detected = d.p_value <= pfa;
    if (d.has_message && !d.message_valid && inf.message_valid) {
      d.message_valid = true;
      d.message = inf.message;
    }
  }

  Detection_result detect_aligned(const Copy_alignment<Point_3>& a, const std::string& key, double pfa) const
  {
    const auto t0 = std::chrono::steady_clock::now();
    Detection_result r = detect(a.positions, key, pfa, a.missing.empty() ? nullptr : &a.missing);
    r.extraction_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.registered = a.registered;
    r.transform = a.transform;
    r.registration_residual = a.registration_residual;
    r.resampled = a.resampled;
    r.matched = a.matched;
    r.projected = a.projected;
    r.missing = a.missing_count;
    r.registration_seconds = a.registration_seconds;
    r.resampling_seconds = a.resampling_seconds;
    return r;
  }

  Watermark_record record_;
  std::shared_ptr<const internal::Watermark_original<Kernel>> original_;
  const Watermark_level<Kernel>* level_ = nullptr;
  std::optional<Extractor> extractor_;
  Detection_statistic statistic_ = defaults::statistic;
  std::shared_ptr<Informed_cache> informed_ = std::make_shared<Informed_cache>();
};

/// \ingroup cgal_wm_watermark
/// Tests `suspect`, any copy, for the watermark of `key` described by `record`, which was made
/// from `original`: rebuilds the original's pyramid, registers and resamples the suspect as
/// `Watermark_detector::detect_copy()` does, extracts and decides. To test many suspects or
/// many records of one original, build a Watermark_detector (or share an embedder's pyramid).
///
/// \tparam TriangleMesh a model of `FaceListGraph` and `HalfedgeGraph`
/// \param original the mesh the record was made from
/// \param suspect the copy to test (its internal point map is read)
/// \param np optional named parameters among those below
///
/// | named parameter | meaning | default |
/// |---|---|---|
/// | `vertex_point_map` | the positions of `original` | internal point map of `original` |
/// | `cgal_wm::parameters::max_false_positive_rate` (`double`) | detected when the p-value is at most this | `defaults::max_false_positive_rate` (1e-6) |
/// | `cgal_wm::parameters::registration` (`bool`) | register a suspect that is not in the original's frame | `true` |
/// | `cgal_wm::parameters::resampling` (`bool`) | resample a suspect whose connectivity differs | `true` |
/// | the parameters of register_suspect() and resample_onto_original() (`trim`, `match_fraction`, ...) | passed to those stages (Copy_detection_options) | `registration_defaults`, `resampling_defaults` |
/// | `cgal_wm::parameters::extractor` (`cgal_wm::Extractor`) | the extractor | the record's |
/// | `cgal_wm::parameters::statistic` (`cgal_wm::Detection_statistic`) | the statistic decided on | `defaults::statistic` (`Detection_statistic::combined`) |
///
/// \throws Record_error if `record` was not made from `original`; Mismatch_error if the
///   connectivity differs and resampling is off.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
Detection_result detect_watermark(const TriangleMesh& original, const TriangleMesh& suspect,
                                  const Watermark_record& record, const std::string& key,
                                  const NamedParameters& np = CGAL::parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  using VPM = typename CGAL::GetVertexPointMap<TriangleMesh, NamedParameters>::const_type;
  using Kernel = typename CGAL::Kernel_traits<typename boost::property_traits<VPM>::value_type>::Kernel;
  Watermark_detector<Kernel> detector(original, record, np);
  detector.set_extractor(choose_parameter(get_parameter(np, internal_np::extractor), detector.extractor()));
  detector.set_statistic(choose_parameter(get_parameter(np, internal_np::statistic), detector.statistic()));
  Copy_detection_options o;
  o.registration = choose_parameter(get_parameter(np, internal_np::registration), o.registration);
  o.resampling = choose_parameter(get_parameter(np, internal_np::resampling), o.resampling);
  o.registration_parameters = internal::registration_settings(np);
  o.resampling_parameters = internal::resampling_settings(np);
  const double pfa =
      choose_parameter(get_parameter(np, internal_np::max_false_positive_rate), defaults::max_false_positive_rate);
  return detector.detect_copy(suspect, key, pfa, o);
}

} // namespace cgal_wm

#endif // CGAL_WM_DETECTION_H
