// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_DETECTION_H
#define CGAL_WM_DETECTION_H

/// \file detection.h
/// Detection (docs/algorithm.md §5): replay the original's pyramid on the suspect (in the
/// original's connectivity, after copy_alignment.h for any other copy), extract the bits
/// (extraction.h) and decide on them (decision.h), with the sign test, the informed detector
/// (informed_detection.h) or both.

#include <cgal_wm/copy_alignment.h>
#include <cgal_wm/decision.h>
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
#include <atomic>
#include <chrono>
#include <mutex>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// Detects watermarks of one original: built from the original mesh and a record, it rebuilds
/// the original's pyramid exactly as the embedding did (or shares an embedder's) and then
/// tests suspects.
///
/// Thread safety: everything the sign test needs is computed in the constructors; the informed
/// detector's reference is built on its first use under `std::call_once`. The `detect`
/// functions are const and may run in several threads at once. `set_extractor()`,
/// `set_statistic()`, `set_extraction_threads()` and `set_noise_adaptive_weights()` are not
/// synchronised: call them before sharing the detector.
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

  /// Same as above with the original's pyramid given instead of built, e.g. one read with
  /// `read_pyramid_file()` (pyramid_io.h) that a previous run saved: the detector then costs
  /// no pyramid build. `pyramid` must be the pyramid of `original` (same positions, bit for
  /// bit, in the same vertex order, and the same faces) built with the settings the record
  /// names: down to `Watermark_record::pyramid_coarse_vertices` (or asked for fewer and
  /// stopped there), with its angles and the default weights. Every record made from one
  /// original by one version of the library names the same pyramid, so one saved pyramid
  /// serves them all.
  /// The false-positive promise does not rest on the pyramid: whatever pyramid is used, the
  /// key's bits are fair coins for a suspect that does not carry them.
  /// \param np optional named parameters: `vertex_point_map` of `original` (default: internal
  ///   point map).
  /// \throws Record_error if `record` was not made from `original`, or `pyramid` is not the
  ///   pyramid of `original` with the record's settings; Invalid_mesh_error for a mesh the
  ///   pyramid cannot take.
  template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
  Watermark_detector(const TriangleMesh& original, const Watermark_record& record, Mesh_pyramid<Kernel> pyramid,
                     const NamedParameters& np = CGAL::parameters::default_values())
      : record_(record)
  {
    internal::check_input_mesh(original, internal::point_map_of(original, np));
    if (!internal::is_original_of<Kernel>(original, record, np))
      throw Record_error("cgal_wm: this record was not made from this original mesh (vertex count, faces or "
                         "coordinates differ)");
    try {
      internal::check_pyramid_of(pyramid, original, record.min_triangle_angle, record.max_normal_change, np);
    } catch (const Mismatch_error& e) {
      throw Record_error(e.what());
    }
    // The record names the level the pyramid reached; one asked for a lower level that
    // stopped there made the same collapses.
    if (pyramid.coarse_vertex_count() != record.pyramid_coarse_vertices ||
        pyramid.settings().coarse_vertices > record.pyramid_coarse_vertices)
      throw Record_error("cgal_wm: the pyramid given reaches level " + std::to_string(pyramid.coarse_vertex_count()) +
                         ", the record's " + std::to_string(record.pyramid_coarse_vertices));
    original_ = std::make_shared<const internal::Watermark_original<Kernel>>(std::move(pyramid));
    if (original_->pyramid().coarse_vertex_count() > record.level)
      throw Record_error("cgal_wm: the original's pyramid does not reach the record's level");
    level_ = &original_->level(record.level);
  }

  /// Shares the pyramid and analysed levels of `embedder` (which marked the copies of
  /// `record`): no rebuild, so a model shop can test a leaked copy against every buyer's
  /// record cheaply. The informed detector's reference takes the marked vertices' responses
  /// from the embedder's closed loop when it computed them (the same numbers).
  /// \throws Record_error if `record` was not made from the embedder's original and options.
  Watermark_detector(const Watermark_embedder<Kernel>& embedder, const Watermark_record& record)
      : record_(record), original_(embedder.shared_original()), embedder_responses_(embedder.shared_responses())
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
  /// Threads of the informed detector's reference (built on its first use), filter search and
  /// surface reading (`Informed_detection_options::threads`). Default 1.
  unsigned extraction_threads() const { return extraction_threads_; }
  /// Runs them on `n` threads (at least 1); the result does not depend on it (not
  /// synchronised, like set_extractor()). Registration and resampling take theirs from
  /// `Copy_detection_options`.
  void set_extraction_threads(unsigned n) { extraction_threads_ = std::max(1u, n); }
  /// Whether the informed detector weighs the bits by the noise the suspect shows
  /// (`Informed_detection_options::adapt_to_noise`). Default true.
  bool noise_adaptive_weights() const { return noise_adaptive_weights_; }
  /// With `false`, every informed reading uses the decorrelating estimate (not synchronised,
  /// like set_extractor()).
  void set_noise_adaptive_weights(bool on) { noise_adaptive_weights_ = on; }
  /// The informed detector's limit on outlying values, in medians of the standardised values
  /// (`Informed_detection_options::outlier_clip`). Default
  /// `Informed_detection_options::default_outlier_clip` (1.994).
  double outlier_clip() const { return outlier_clip_; }
  /// Limits them at `c` instead; 0 (or any value that is not positive) keeps them as they are
  /// (not synchronised, like set_extractor()).
  void set_outlier_clip(double c) { outlier_clip_ = c; }
  /// The informed detector's limit on each vertex's residual, in medians of the residual
  /// lengths (`Informed_detection_options::residual_clip`). Default 3.
  double residual_clip() const { return residual_clip_; }
  /// Limits them at `c` instead; 0 (or any value that is not positive) keeps the residual as
  /// it is (not synchronised, like set_extractor()).
  void set_residual_clip(double c) { residual_clip_ = c; }

  /// Tests positions in the original's connectivity and vertex order for the watermark of
  /// `key`, at false-positive rate `max_false_positive_rate`. Vertices flagged in `missing`
  /// (one flag per vertex, optional) count as erasures. When `suspect` was resampled from a
  /// copy of other connectivity, `surface_points` (optional) are that copy's own vertices in
  /// the original's frame (Copy_alignment::suspect_points): the informed detector then also
  /// reads them (observe_on_surface()) and its p-value is the union bound of both readings.
  /// \throws Mismatch_error if `suspect` does not have one position per original vertex.
  Detection_result detect(const std::vector<Point_3>& suspect, const std::string& key,
                          double max_false_positive_rate = defaults::max_false_positive_rate,
                          const std::vector<char>* missing = nullptr,
                          const std::vector<Point_3>* surface_points = nullptr) const
  {
    if (suspect.size() != record_.vertices)
      throw Mismatch_error("cgal_wm: the suspect has " + std::to_string(suspect.size()) + " vertices, the original " +
                           std::to_string(record_.vertices) +
                           "; use detect_copy() for a copy with other connectivity");
    Detection_result d = decide_watermark(extract_watermark_bits(*level_, suspect, record_, extractor(), missing),
                                          record_, key, max_false_positive_rate);
    d.sign_p_value = d.p_value;
    d.statistic = statistic_;
    if (statistic_ != Detection_statistic::sign)
      add_informed(d, suspect, key, max_false_positive_rate, missing, surface_points);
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
    return detect_staged(
        [&](const auto& started) {
          return internal::align_copy_staged(pyramid(), original, suspect, record_.diagonal, o, started);
        },
        key, max_false_positive_rate);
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
    return detect_staged(
        [&](const auto& started) {
          return internal::align_copy_staged(pyramid(), original, suspect, record_.diagonal, o, started);
        },
        key, max_false_positive_rate);
  }

  /// Tests a suspect that is only a point set: a point cloud, or a file whose faces could not
  /// be used (read_suspect() with a point-set output). The points are registered onto the
  /// original and matched to its vertices (align_points()); the vertices no point stands for
  /// are erasures. The sign test and the informed detector read the matched positions, and the
  /// informed detector also reads the points themselves, on the original's surface and at the
  /// original's vertices, as for a resampled mesh (detect()); the p-value is the union bound
  /// of the readings. A cloud of the marked copy's vertices is read as the copy itself; a cloud
  /// sampled anywhere on the marked surface is read by the surface reading.
  /// \tparam PointRange a range of CGAL points of any kernel
  /// \throws Mismatch_error if resampling is switched off; Invalid_mesh_error for an empty
  ///   point set or non-finite coordinates.
  template <typename PointRange>
  Detection_result detect_point_set(const PointRange& points, const std::string& key,
                                    double max_false_positive_rate = defaults::max_false_positive_rate,
                                    const Copy_detection_options& o = Copy_detection_options()) const
  {
    const auto original = internal::original_mesh<CGAL::Surface_mesh<Point_3>>(pyramid());
    return detect_staged(
        [&](const auto& started) { return internal::align_points_staged<Kernel>(original, points, o, started); }, key,
        max_false_positive_rate);
  }

private:
  // The informed detector's reference, built on first use (std::call_once: detect() may run in
  // several threads at once); shared by copies of the detector.
  struct Informed_cache {
    std::once_flag once;
    std::unique_ptr<const Informed_reference<Kernel>> reference;
    std::atomic<bool> built{false}; // set once `reference` is there
  };

  // Built on `threads` threads (the result does not depend on them).
  const Informed_reference<Kernel>& informed_reference(unsigned threads) const
  {
    std::call_once(informed_->once, [&] {
      // a closed-loop embedder that made the record holds its marked vertices' responses
      std::optional<internal::Known_responses> known;
      const auto* level = embedder_responses_ ? embedder_responses_->find(*level_) : nullptr;
      std::vector<const typename internal::Level_response<Kernel>::Column*> cols;
      if (level) cols = level->known_columns(record_.marked);
      if (!record_.marked.empty() && cols.size() == record_.marked.size()) {
        known.emplace();
        for (const auto* c : cols) known->fine.push_back(c->fine.data());
        known->J = internal::coarse_response(*level, record_.marked, cols);
      }
      informed_->reference = std::make_unique<const Informed_reference<Kernel>>(
          pyramid(), record_, threads, known ? &*known : nullptr);
      informed_->built.store(true, std::memory_order_release);
    });
    return *informed_->reference;
  }

  // With two extraction threads or more, a statistic that uses the informed detector and no
  // reference built yet, start() builds the informed reference, which does not depend on the
  // suspect, on a thread of its own (the detector calls it once the copy is registered and only
  // when a resampling follows, which leaves cores idle); the destructor joins it. An error there
  // is left to the later call of informed_reference(), which meets it again (std::call_once
  // runs the construction anew after an exception).
  class Reference_ahead {
  public:
    explicit Reference_ahead(const Watermark_detector& detector) : detector_(detector) {}
    Reference_ahead(const Reference_ahead&) = delete;
    Reference_ahead& operator=(const Reference_ahead&) = delete;
    ~Reference_ahead()
    {
      if (thread_.joinable()) thread_.join();
    }
    void start()
    {
      if (detector_.statistic_ == Detection_statistic::sign || detector_.extraction_threads_ < 2 || thread_.joinable() ||
          detector_.informed_->built.load(std::memory_order_acquire))
        return;
      try {
        thread_ = std::thread([this] {
          try {
            detector_.informed_reference(1);
          } catch (...) {
          }
        });
      } catch (...) { // no thread to be had: the reference is built when first used
      }
    }

  private:
    const Watermark_detector& detector_;
    std::thread thread_;
  };

  // Runs the informed detector on `suspect` (and, for a resampled suspect, the vertex and
  // surface readings of its own points `surface`) and decides on the statistic in force.
  void add_informed(Detection_result& d, const std::vector<Point_3>& suspect, const std::string& key, double pfa,
                    const std::vector<char>* missing, const std::vector<Point_3>* surface = nullptr) const
  {
    Informed_detection_options o;
    o.max_false_positive_rate = pfa;
    o.threads = extraction_threads_;
    o.adapt_to_noise = noise_adaptive_weights_;
    o.outlier_clip = outlier_clip_;
    o.residual_clip = residual_clip_;
    const Informed_reference<Kernel>& ref = informed_reference(extraction_threads_);
    // The readings are independent and none depends on its thread count: their tasks share
    // the threads (internal::observe_readings()).
    Informed_observation obs, matched, on_surface;
    if (surface) {
      auto r = internal::observe_readings(ref, suspect, missing, *surface, o);
      obs = std::move(r.resampled);
      matched = std::move(r.matched);
      on_surface = std::move(r.on_surface);
    } else {
      obs = observe_informed(ref, suspect, missing, o);
    }
    // the vertex reading replaces the resampled one when it explains the copy better
    if (surface && 10 * matched.present >= 9 * ref.vertex_count() && matched.residual_rms < obs.residual_rms)
      obs = std::move(matched);
    auto inf = decide_informed(record_, obs, key, pfa);
    d.informed_p_value = inf.p_value;
    d.informed_z = inf.z;
    d.informed_filter = inf.filter.description();
    if (surface) {
      const auto on = decide_informed(record_, on_surface, key, pfa);
      d.surface_p_value = on.p_value;
      d.surface_z = on.z;
      d.informed_p_value = std::min(1., 2. * std::min(inf.p_value, on.p_value));
      if (on.p_value < inf.p_value) {
        d.informed_z = on.z;
        d.informed_filter = "surface";
      }
      if (!inf.message_valid && on.message_valid) inf = on;
    }
    d.p_value = statistic_ == Detection_statistic::informed ? d.informed_p_value
                                                            : combined_p_value(d.sign_p_value, d.informed_p_value);
    d.detected = d.p_value <= pfa;
    if (d.has_message && !d.message_valid && inf.message_valid) {
      d.message_valid = true;
      d.message = inf.message;
    }
  }

  // Detects on what `align(started)` returns, a Copy_alignment that calls `started()` once the
  // copy is registered, when the resampling begins: the informed reference may be built from
  // there on (Reference_ahead).
  template <typename Align>
  Detection_result detect_staged(const Align& align, const std::string& key, double pfa) const
  {
    Reference_ahead ahead(*this);
    const auto started = [&ahead] { ahead.start(); };
    return detect_aligned(align(started), key, pfa);
  }

  Detection_result detect_aligned(const Copy_alignment<Point_3>& a, const std::string& key, double pfa) const
  {
    const auto t0 = std::chrono::steady_clock::now();
    Detection_result r = detect(a.positions, key, pfa, a.missing.empty() ? nullptr : &a.missing,
                                a.suspect_points.empty() ? nullptr : &a.suspect_points);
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
  std::shared_ptr<const internal::Response_store<Kernel>> embedder_responses_; // null unless made from an embedder
  const Watermark_level<Kernel>* level_ = nullptr;
  std::optional<Extractor> extractor_;
  Detection_statistic statistic_ = defaults::statistic;
  unsigned extraction_threads_ = 1;
  bool noise_adaptive_weights_ = true;
  double outlier_clip_ = Informed_detection_options().outlier_clip;
  double residual_clip_ = Informed_detection_options().residual_clip;
  std::shared_ptr<Informed_cache> informed_ = std::make_shared<Informed_cache>();
};

namespace internal {

// Builds the detector of `original` and `record`, sets its extractor and statistic and the
// stages of copy detection from the named parameters of detect_watermark(), and returns
// `test(detector, false-positive rate, options)`.
template <typename TriangleMesh, typename NamedParameters, typename Test>
Detection_result detect_configured(const TriangleMesh& original, const Watermark_record& record,
                                   const NamedParameters& np, Test test)
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  using VPM = typename CGAL::GetVertexPointMap<TriangleMesh, NamedParameters>::const_type;
  using Kernel = typename CGAL::Kernel_traits<typename boost::property_traits<VPM>::value_type>::Kernel;
  Watermark_detector<Kernel> detector(original, record, np);
  detector.set_extractor(choose_parameter(get_parameter(np, internal_np::extractor), detector.extractor()));
  detector.set_statistic(choose_parameter(get_parameter(np, internal_np::statistic), detector.statistic()));
  detector.set_extraction_threads(
      choose_parameter(get_parameter(np, internal_np::number_of_threads), detector.extraction_threads()));
  Copy_detection_options o;
  o.registration = choose_parameter(get_parameter(np, internal_np::registration), o.registration);
  o.resampling = choose_parameter(get_parameter(np, internal_np::resampling), o.resampling);
  o.registration_parameters = registration_settings(np);
  o.resampling_parameters = resampling_settings(np);
  const double pfa =
      choose_parameter(get_parameter(np, internal_np::max_false_positive_rate), defaults::max_false_positive_rate);
  return test(detector, pfa, o);
}

} // namespace internal

/// \ingroup cgal_wm_watermark
/// Tests `suspect`, any copy, for the watermark of `key` described by `record`, which was made
/// from `original`: rebuilds the original's pyramid, registers and resamples the suspect as
/// `Watermark_detector::detect_copy()` does, extracts and decides. To test many suspects or
/// many records of one original, build a Watermark_detector (or share an embedder's pyramid).
///
/// \tparam TriangleMesh a model of `FaceListGraph` and `HalfedgeGraph`
/// \param original the mesh the record was made from
/// \param suspect the copy to test (its internal point map is read)
/// \param np optional named parameters among those below (`vertex_point_map` is CGAL's, the
///   others are in `cgal_wm::parameters`)
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the positions of `original`}
///     \cgalParamDefault{internal point map of `original`}
///   \cgalParamNEnd
///   \cgalParamNBegin{max_false_positive_rate}
///     \cgalParamType{`double`}
///     \cgalParamDescription{detected when the p-value is at most this}
///     \cgalParamDefault{`defaults::max_false_positive_rate` (1e-6)}
///   \cgalParamNEnd
///   \cgalParamNBegin{registration}
///     \cgalParamType{`bool`}
///     \cgalParamDescription{register a suspect that is not in the original's frame}
///     \cgalParamDefault{`true`}
///   \cgalParamNEnd
///   \cgalParamNBegin{resampling}
///     \cgalParamType{`bool`}
///     \cgalParamDescription{resample a suspect whose connectivity differs}
///     \cgalParamDefault{`true`}
///   \cgalParamNEnd
///   \cgalParamNBegin{the parameters of register_suspect() and resample_onto_original() (`trim`\, `match_fraction`\, ...)}
///     \cgalParamDescription{passed to those stages (Copy_detection_options)}
///     \cgalParamDefault{`registration_defaults`\, `resampling_defaults`}
///   \cgalParamNEnd
///   \cgalParamNBegin{number_of_threads}
///     \cgalParamDescription{threads of registration\, resampling and the informed detector's filter search and surface reading (`Watermark_detector::set_extraction_threads()`); the result does not depend on it}
///     \cgalParamDefault{1}
///   \cgalParamNEnd
///   \cgalParamNBegin{extractor}
///     \cgalParamType{`cgal_wm::Extractor`}
///     \cgalParamDescription{the extractor}
///     \cgalParamDefault{the record's}
///   \cgalParamNEnd
///   \cgalParamNBegin{statistic}
///     \cgalParamType{`cgal_wm::Detection_statistic`}
///     \cgalParamDescription{the statistic decided on}
///     \cgalParamDefault{`defaults::statistic` (`Detection_statistic::combined`)}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
///
/// \throws Record_error if `record` was not made from `original`; Mismatch_error if the
///   connectivity differs and resampling is off.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
Detection_result detect_watermark(const TriangleMesh& original, const TriangleMesh& suspect,
                                  const Watermark_record& record, const std::string& key,
                                  const NamedParameters& np = CGAL::parameters::default_values())
{
  return internal::detect_configured(original, record, np, [&](const auto& detector, double pfa, const auto& o) {
    return detector.detect_copy(suspect, key, pfa, o);
  });
}

/// \ingroup cgal_wm_watermark
/// Tests `points`, a suspect that is only a point set, for the watermark of `key` described
/// by `record`, which was made from `original`, as `Watermark_detector::detect_point_set()`
/// does.
///
/// \tparam TriangleMesh a model of `FaceListGraph` and `HalfedgeGraph`
/// \tparam PointRange a range of CGAL points of any kernel
/// \param np optional named parameters: those of detect_watermark(), with the same defaults
///   (`resampling` false refuses the point set)
/// \throws Record_error if `record` was not made from `original`; Mismatch_error if resampling
///   is off; Invalid_mesh_error for an empty point set or non-finite coordinates.
template <typename TriangleMesh, typename PointRange,
          typename NamedParameters = CGAL::parameters::Default_named_parameters>
Detection_result detect_watermark_in_point_set(const TriangleMesh& original, const PointRange& points,
                                               const Watermark_record& record, const std::string& key,
                                               const NamedParameters& np = CGAL::parameters::default_values())
{
  return internal::detect_configured(original, record, np, [&](const auto& detector, double pfa, const auto& o) {
    return detector.detect_point_set(points, key, pfa, o);
  });
}

} // namespace cgal_wm

#endif // CGAL_WM_DETECTION_H
