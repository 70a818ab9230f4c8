// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_WATERMARK_H
#define CGAL_WM_WATERMARK_H

/// \file watermark.h
/// Key-driven watermark embedding into a coarse level of the pyramid, and its extraction and
/// decision (docs/algorithm.md §4–5).
///
/// Embedding: pick coarse vertices whose shortest edge exceeds a threshold, in an order drawn
/// from the key, never two neighbours; move each by `alpha * min_edge * (w_x, w_y, w_z)`;
/// resynthesise the fine mesh with the original details. The paper stops there ("open loop").
/// Because synthesis followed by analysis does not give the edit back, the default "closed
/// loop" corrects the coarse offsets with a regularised Gauss–Newton iteration until the
/// re-analysed coarse level carries every bit, then scales the result to the distortion of
/// the open-loop embedding (or to a requested RMS), so that both compare at equal distortion.
///
/// Detection: replay the original's pyramid on the suspect (in the original's connectivity),
/// take the sign of each marked coordinate's offset from the original coarse position,
/// correlate with the key's bits (eq. 7) and decide from the exact false-positive probability.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/metrics.h>
#include <cgal_wm/payload.h>
#include <cgal_wm/pyramid.h>
#include <cgal_wm/random.h>
#include <cgal_wm/record.h>
#include <cgal_wm/registration.h>
#include <cgal_wm/resampling.h>
#include <cgal_wm/statistics.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_watermark Watermark
/// Embedding, extraction and decision.

/// \ingroup cgal_wm_watermark
/// Parameters of an embedding. Every field has the documented default.
struct Embedding_options {
  /// Watermark bits requested (random bits drawn from the key). Default 250.
  std::size_t bits = 250;
  /// Strength alpha: an offset is `alpha * min_edge` per coordinate (paper: 0.08). In closed
  /// loop, alpha sets the distortion budget: the RMS of the open-loop embedding at this alpha.
  double strength = 0.08;
  /// When positive, the distortion budget as an RMS vertex displacement relative to the
  /// bounding-box diagonal; replaces the budget implied by `strength`. Default 0 (unused).
  double target_rms = 0.;
  /// T: only coarse vertices whose shortest edge is longer than `threshold` times the largest
  /// bounding-box side carry bits (paper: 0.03).
  double threshold = 0.03;
  /// The watermark level as a vertex count; 0 (default) searches it: the finest level of the
  /// ladder N/4, 0.8·N/4, 0.8²·N/4, … (down to N/64, at least 16 vertices) at which all
  /// requested bits fit for the key; when none fits, the level where most fit.
  std::size_t coarse_vertices = 0;
  /// Closed loop (default) or the paper's open loop.
  bool closed_loop = true;
  /// Gauss–Newton iterations per round of the closed loop (4 rounds, each followed by a
  /// rescale to the distortion budget). Default 4.
  unsigned iterations = 4;
  /// Tikhonov regularisation of the closed loop, relative to the mean diagonal of JᵀJ.
  double regularization = 1e-3;
  /// Closed loop: no coarse offset exceeds this many times its current margin goal, a guard
  /// against runaway steps; the Tikhonov term does the ordinary regularising. Default 1000.
  double max_offset = 1000.;
  /// Pyramid collapse filter (see build_pyramid()).
  double min_triangle_angle = 10.;
  /// Pyramid collapse filter (see build_pyramid()).
  double max_normal_change = 60.;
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
};

/// \ingroup cgal_wm_watermark
/// The outcome of a detection.
struct Detection_result {
  /// Linear correlation (eq. 7) of the extracted and the embedded bits, erasures excluded.
  double correlation = 0.;
  /// Bits compared (embedded bits minus erasures).
  std::size_t bits = 0;
  /// Erased bits (offset exactly zero, or vertex reported missing).
  std::size_t erased = 0;
  /// Exact probability, for an unmarked mesh (extracted bits independent and fair), of a
  /// correlation at least this large.
  double p_value = 1.;
  /// The correlation threshold for the requested false-positive rate.
  double threshold = 1.;
  /// The requested false-positive rate.
  double max_false_positive_rate = 1e-6;
  /// `p_value <= max_false_positive_rate`.
  bool detected = false;
  /// The record carries a text message.
  bool has_message = false;
  /// The message decoded and its CRC matched.
  bool message_valid = false;
  /// The text decoded from the suspect (empty unless `message_valid`); it is read from the
  /// extracted bits alone, never copied from the record.
  std::string message;
  /// The extracted bits (+1, -1, 0 for erased), in record order.
  std::vector<int> extracted;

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
/// What `Watermark_detector::detect_copy()` may do to bring a suspect into the original's
/// frame and connectivity.
struct Copy_detection_options {
  /// Register the suspect onto the original (similarity) unless it is already in the
  /// original's frame: same connectivity and an RMS vertex distance to the original below
  /// `in_frame_distance` of the diagonal. Default true.
  bool registration = true;
  /// See `registration`. Default 0.01.
  double in_frame_distance = 0.01;
  /// Resample a suspect whose connectivity differs from the original's. Default true.
  bool resampling = true;
  /// Fraction of the vertex pairs left out of the similarity fit of a suspect with the
  /// original's connectivity (see `fit_similarity_trimmed()`). Default
  /// `registration_defaults.final_trim`. Registration and resampling run with their defaults.
  double correspondence_trim = registration_defaults.final_trim;
};

template <typename Kernel>
class Watermark_detector;

/// \ingroup cgal_wm_watermark
/// Embeds watermarks into copies of one original. The pyramid is built once, in the
/// constructor; every `embed()` call then costs one level choice (cached per level), the
/// closed-loop iteration and syntheses: a model shop fingerprints each buyer's copy with its
/// own key from one embedder. `embed()` is const but fills a per-level cache: do not call it
/// from several threads at once.
template <typename Kernel = CGAL::Exact_predicates_inexact_constructions_kernel>
class Watermark_embedder {
public:
  using Point_3 = typename Kernel::Point_3;
  using Index = internal::Index;

  /// Builds the pyramid of `original`.
  /// \tparam TriangleMesh a model of `FaceListGraph`
  /// \param np optional named parameters: `vertex_point_map` (default: internal point map).
  /// \throws Invalid_mesh_error for input the pyramid cannot take (see build_pyramid()).
  template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
  explicit Watermark_embedder(const TriangleMesh& original, const Embedding_options& options = Embedding_options(),
                              const NamedParameters& np = CGAL::parameters::default_values())
      : options_(options)
  {
    if (!(options.strength > 0.) || !(options.threshold >= 0.) || options.target_rms < 0.)
      throw Error("cgal_wm: strength must be positive, threshold and target RMS non-negative");
    internal::check_input_mesh(original);
    const std::size_t n = static_cast<std::size_t>(std::distance(vertices(original).first, vertices(original).second));
    if (n < 64) throw Invalid_mesh_error("cgal_wm: a mesh of fewer than 64 vertices cannot carry a watermark");
    std::size_t bottom;
    if (options.coarse_vertices) {
      if (options.coarse_vertices >= n || options.coarse_vertices < 4)
        throw Invalid_mesh_error("cgal_wm: the watermark level must have between 4 and " + std::to_string(n - 1) +
                                 " vertices");
      bottom = options.coarse_vertices;
      ladder_.push_back(bottom);
    } else {
      bottom = std::max<std::size_t>(16, n / 64);
      for (double r = double(n) / 4.; r >= double(bottom); r *= 0.8) ladder_.push_back(std::size_t(r));
      if (ladder_.empty()) ladder_.push_back(bottom);
    }
    pyramid_ = std::make_shared<const Mesh_pyramid<Kernel>>(build_pyramid_impl<Kernel>(
        original, bottom,
        parameters::min_triangle_angle(options.min_triangle_angle,
                                       parameters::max_normal_change(options.max_normal_change, np))));
    const auto& pos = pyramid_->original_positions();
    CGAL::Bbox_3 bb;
    for (const auto& p : pos) bb += p.bbox();
    largest_side_ = std::max({bb.xmax() - bb.xmin(), bb.ymax() - bb.ymin(), bb.zmax() - bb.zmin()});
    diagonal_ = std::sqrt(CGAL::square(bb.xmax() - bb.xmin()) + CGAL::square(bb.ymax() - bb.ymin()) +
                          CGAL::square(bb.zmax() - bb.zmin()));
    digest_ = mesh_digest(pos, pyramid_->fine_faces());
    ladder_.erase(std::remove_if(ladder_.begin(), ladder_.end(),
                                 [&](std::size_t l) { return l < pyramid_->coarse_vertex_count(); }),
                  ladder_.end());
    if (ladder_.empty()) ladder_.push_back(pyramid_->coarse_vertex_count());
  }

  /// The pyramid of the original.
  const Mesh_pyramid<Kernel>& pyramid() const { return *pyramid_; }
  /// The options in force.
  const Embedding_options& options() const { return options_; }

  /// Embeds `options().bits` random bits drawn from `key`.
  Embedding_result<Kernel> embed(const std::string& key) const
  {
    auto choice = choose_level(key, options_.bits);
    double budget = 0.;
    if (options_.closed_loop) {
      // the budget is the paper's embedding of the paper's selection, before any replacement
      if (options_.target_rms <= 0.) budget = open_loop_rms(choice, watermark_bits(key, choice.fitting_bits));
      prefer_responsive(choice, key, options_.bits);
    }
    return embed_bits(key, watermark_bits(key, choice.fitting_bits), choice, options_.bits, std::string(), budget);
  }

  /// Embeds the text `message` (UTF-8, 1 to 255 bytes) protected by a CRC-32 and a
  /// convolutional code (see payload.h); uses `max(options().bits, message_coded_bits())`
  /// watermark bits when they fit, repeating the code to fill them.
  /// \throws Message_error if the message does not fit into the bits this mesh can carry.
  Embedding_result<Kernel> embed_message(const std::string& key, const std::string& message) const
  {
    if (message.empty() || message.size() > 255) throw Message_error("cgal_wm: a message must have 1 to 255 bytes");
    const std::size_t need = message_coded_bits(message.size());
    const std::size_t requested = std::max(options_.bits, need);
    auto choice = choose_level(key, requested);
    double budget = 0.;
    if (options_.closed_loop && choice.fitting_bits >= need) {
      if (options_.target_rms <= 0.) budget = open_loop_rms(choice, encode_message(message, key, choice.fitting_bits));
      prefer_responsive(choice, key, requested);
    }
    if (choice.fitting_bits < need)
      throw Message_error("cgal_wm: the message needs " + std::to_string(need) + " watermark bits but this mesh carries " +
                          std::to_string(choice.fitting_bits) + " at threshold " + std::to_string(options_.threshold) +
                          " (at most " + std::to_string(message_capacity(choice.fitting_bits)) +
                          " bytes); shorten it or lower the threshold");
    return embed_bits(key, encode_message(message, key, choice.fitting_bits), choice, requested, message, budget);
  }

  /// Extracts the bits of `record` from positions in the original's connectivity (no
  /// registration); a vertex flagged in `missing` (if given, one flag per vertex) is erased.
  std::vector<int> extract(const std::vector<Point_3>& suspect, const Watermark_record& record,
                           const std::vector<char>* missing = nullptr) const
  {
    return extract_impl(*pyramid_, level_positions(record.level), suspect, record, missing);
  }

private:
  struct Level {
    std::size_t n = 0;
    std::vector<Point_3> coarse;              // analysed original positions at this level
    std::vector<std::vector<Index>> ring;      // 1-ring at this level, for present vertices
    std::vector<double> min_edge;              // per vertex, 0 when absent
    std::vector<Index> present;
    std::unique_ptr<Pyramid_analysis<Kernel>> analysis; // with details, filled on first embedding
    std::vector<std::ptrdiff_t> row_of;                 // vertex -> index in `present`, lazily
  };

  // The original's analysis down to `L`, with details, computed once per level.
  const Pyramid_analysis<Kernel>& analysis_at(const Level& L) const
  {
    if (!L.analysis)
      const_cast<Level&>(L).analysis =
          std::make_unique<Pyramid_analysis<Kernel>>(pyramid_->analyze(pyramid_->original_positions(), L.n));
    return *L.analysis;
  }
  struct Choice {
    const Level* level = nullptr;
    std::vector<Marked_vertex> marked;
    std::size_t fitting_bits = 0;
    Eigen::MatrixXd response; // closed loop: coarse_response() of `marked`
  };

  // Closed loop: a vertex's presmoothing replaces its value by a combination of its
  // neighbours, so a coarse edit reaches the re-analysed level only through the neighbours'
  // synthesised positions; for a few vertices that response is close to zero or even
  // negative, and carrying a bit there would take huge offsets. Such vertices (own response
  // below a quarter of the median) are replaced by the next candidates in key order.
  void prefer_responsive(Choice& c, const std::string& key, std::size_t bits) const
  {
    std::vector<char> banned(pyramid_->fine_vertex_count(), 0);
    Response_columns columns;
    for (int round = 0; round < 4 && !c.marked.empty(); ++round) {
      c.response = coarse_response(c, columns);
      std::vector<double> diag(c.marked.size());
      for (std::size_t j = 0; j < diag.size(); ++j) diag[j] = c.response(Eigen::Index(j), Eigen::Index(j));
      std::vector<double> sorted = diag;
      std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2), sorted.end());
      const double limit = 0.25 * sorted[sorted.size() / 2];
      bool weak = false;
      for (std::size_t j = 0; j < diag.size(); ++j)
        if (diag[j] < limit) {
          banned[c.marked[j].vertex] = 1;
          weak = true;
        }
      if (!weak) return;
      c = select(*c.level, key, bits, &banned);
    }
    if (!c.marked.empty()) c.response = coarse_response(c, columns);
  }

  const std::vector<Point_3>& level_positions(std::size_t n) const { return level(n).coarse; }

  const Level& level(std::size_t n) const
  {
    auto it = levels_.find(n);
    if (it != levels_.end()) return *it->second;
    auto L = std::make_unique<Level>();
    L->n = n;
    L->coarse = pyramid_->replay(pyramid_->original_positions(), n);
    Pyramid_analysis<Kernel> a;
    a.level = n;
    a.positions = L->coarse;
    CGAL::Surface_mesh<Point_3> m;
    const auto ids = extract_level_mesh(*pyramid_, a, m);
    L->present = ids;
    L->ring.assign(pyramid_->fine_vertex_count(), {});
    L->min_edge.assign(pyramid_->fine_vertex_count(), 0.);
    for (auto v : vertices(m)) {
      const Index id = ids[v.idx()];
      double lm = std::numeric_limits<double>::infinity();
      for (auto u : CGAL::vertices_around_target(v, m)) {
        L->ring[id].push_back(ids[u.idx()]);
        lm = std::min(lm, std::sqrt(CGAL::to_double(CGAL::squared_distance(m.point(v), m.point(u)))));
      }
      L->min_edge[id] = std::isfinite(lm) ? lm : 0.;
    }
    return *(levels_[n] = std::move(L));
  }

  // Candidates in increasing index order, shuffled by the key's "order" stream, picked
  // greedily with their 1-ring excluded (docs/algorithm.md §4).
  Choice select(const Level& L, const std::string& key, std::size_t bits,
                const std::vector<char>* banned = nullptr) const
  {
    Choice c;
    c.level = &L;
    const double T = options_.threshold * largest_side_;
    std::vector<Index> candidates;
    for (Index v : L.present)
      if (L.min_edge[v] > T) candidates.push_back(v);
    Keyed_generator g(key, "order");
    g.shuffle(candidates);
    std::vector<char> blocked(pyramid_->fine_vertex_count(), 0);
    const std::size_t want = (bits + 2) / 3;
    for (Index v : candidates) {
      if (c.marked.size() == want) break;
      if (blocked[v] || (banned && (*banned)[v])) continue;
      blocked[v] = 1;
      for (Index u : L.ring[v]) blocked[u] = 1;
      c.marked.push_back({v, L.min_edge[v], 3});
    }
    c.fitting_bits = std::min(bits, 3 * c.marked.size());
    if (!c.marked.empty()) c.marked.back().bits = unsigned(c.fitting_bits - 3 * (c.marked.size() - 1));
    return c;
  }

  Choice choose_level(const std::string& key, std::size_t bits) const
  {
    Choice best;
    for (std::size_t n : ladder_) {
      Choice c = select(level(n), key, bits);
      if (c.fitting_bits > best.fitting_bits) best = std::move(c);
      if (best.fitting_bits == bits) break;
    }
    if (best.fitting_bits == 0)
      throw Invalid_mesh_error("cgal_wm: no coarse vertex has all its edges longer than the threshold " +
                               std::to_string(options_.threshold) + " x the largest side; lower the threshold");
    return best;
  }

  // Extraction (docs/algorithm.md §5). `rings`, when given, holds for each marked vertex (in
  // record order) its 1-ring on the watermark level: the differential extractor then takes the
  // sign of the marked vertex's coarse offset minus the mean offset of its neighbours (never
  // marked themselves), which cancels any deformation that is smooth at the coarse scale.
  static std::vector<int> extract_impl(const Mesh_pyramid<Kernel>& pyr, const std::vector<Point_3>& reference,
                                       const std::vector<Point_3>& suspect, const Watermark_record& r,
                                       const std::vector<char>* missing,
                                       const std::vector<std::vector<Index>>* rings = nullptr)
  {
    const auto coarse = pyr.replay(suspect, r.level);
    auto offset = [&](Index v, unsigned c) {
      return CGAL::to_double(coarse[v][c]) - CGAL::to_double(reference[v][c]);
    };
    std::vector<int> out;
    out.reserve(r.bits);
    for (std::size_t j = 0; j < r.marked.size(); ++j) {
      const auto& m = r.marked[j];
      for (unsigned c = 0; c < m.bits; ++c) {
        if (missing && (*missing)[m.vertex]) {
          out.push_back(0);
          continue;
        }
        double d = offset(m.vertex, c);
        if (rings && !(*rings)[j].empty()) {
          double mean = 0.;
          std::size_t k = 0;
          for (Index u : (*rings)[j])
            if (!(missing && (*missing)[u])) {
              mean += offset(u, c);
              ++k;
            }
          if (k) d -= mean / double(k);
        }
        out.push_back(d > 0. ? 1 : (d < 0. ? -1 : 0));
      }
    }
    return out;
  }

  // The RMS displacement of the paper's open-loop embedding of `w` with `choice`.
  double open_loop_rms(const Choice& choice, const std::vector<int>& w) const
  {
    Pyramid_analysis<Kernel> a = analysis_at(*choice.level);
    std::size_t k = 0;
    for (const auto& m : choice.marked) {
      const auto v = m.vertex;
      double d[3] = {0., 0., 0.};
      for (unsigned c = 0; c < m.bits; ++c, ++k) d[c] = options_.strength * m.min_edge * w[k];
      const auto& p = a.positions[v];
      a.positions[v] = Point_3(p.x() + d[0], p.y() + d[1], p.z() + d[2]);
    }
    return internal::rms_displacement(pyramid_->synthesize(a), pyramid_->original_positions(), diagonal_);
  }

  // `open_budget`: the distortion budget of the closed loop when no target RMS is set (the
  // paper's open-loop RMS for the same key and level); 0 means that of `choice` itself.
  Embedding_result<Kernel> embed_bits(const std::string& key, const std::vector<int>& w, const Choice& choice,
                                      std::size_t requested, const std::string& message, double open_budget = 0.) const
  {
    const Level& L = *choice.level;
    const std::size_t M = choice.marked.size();
    const double alpha = options_.strength;
    const Pyramid_analysis<Kernel>& base = analysis_at(L);
    const auto& original = pyramid_->original_positions();

    // offsets as 3 x M (coordinate-major); unused coordinates of the last vertex stay 0
    auto synth = [&](const std::vector<double>& delta) {
      Pyramid_analysis<Kernel> a = base;
      for (std::size_t j = 0; j < M; ++j) {
        const auto v = choice.marked[j].vertex;
        const auto& p = a.positions[v];
        a.positions[v] = Point_3(p.x() + delta[j], p.y() + delta[M + j], p.z() + delta[2 * M + j]);
      }
      return pyramid_->synthesize(a);
    };
    auto offsets = [&](const std::vector<Point_3>& fine) {
      const auto coarse = pyramid_->replay(fine, L.n);
      std::vector<double> e(3 * M);
      for (std::size_t j = 0; j < M; ++j)
        for (int c = 0; c < 3; ++c)
          e[c * M + j] = CGAL::to_double(coarse[choice.marked[j].vertex][c]) - CGAL::to_double(L.coarse[choice.marked[j].vertex][c]);
      return e;
    };
    std::vector<double> target(3 * M, 0.), scale(3 * M, 0.);
    for (std::size_t j = 0, k = 0; j < M; ++j)
      for (unsigned c = 0; c < choice.marked[j].bits; ++c, ++k) {
        scale[c * M + j] = alpha * choice.marked[j].min_edge;
        target[c * M + j] = scale[c * M + j] * w[k];
      }

    const std::vector<double> open = target; // the paper's offsets
    std::vector<double> delta = open;
    std::vector<Point_3> fine = synth(delta);
    const double budget =
        options_.target_rms > 0. ? options_.target_rms
                                 : (open_budget > 0. ? open_budget : internal::rms_displacement(fine, original, diagonal_));

    // Scales delta so that the fine displacement spends exactly the budget; returns the
    // factor applied (the map is close to linear, so two or three passes suffice).
    // On return `fine` is the synthesis of `d`.
    auto spend_budget = [&](std::vector<double>& d) {
      double total = 1.;
      for (int pass = 0; pass < 3; ++pass) {
        const double rms = internal::rms_displacement(fine, original, diagonal_);
        if (!(rms > 0.)) break;
        const double f = budget / rms;
        if (std::abs(f - 1.) < 1e-3) break;
        for (auto& x : d) x *= f;
        total *= f;
        fine = synth(d);
      }
      return total;
    };

    if (options_.closed_loop) {
      // Regularised Gauss-Newton towards offsets of `level * alpha * min_edge` with the sign
      // of each bit, alternating with a rescale to the budget which resets `level`: the fixed
      // point carries every bit with the largest common margin the budget allows. Only
      // coordinates short of their margin are pulled (a hinge), so that well-carried bits do
      // not spend the budget. J is the response of zero-detail synthesis plus replay, which
      // matches the full (frame-rotating) response to first order closely in practice.
      const Eigen::MatrixXd& J = choice.response;
      Eigen::MatrixXd Nm = J.transpose() * J;
      Nm.diagonal().array() += options_.regularization * Nm.diagonal().mean();
      const Eigen::LDLT<Eigen::MatrixXd> solver(Nm);
      auto quality = [&](const std::vector<double>& e) {
        // (wrong signs, smallest relative margin)
        std::size_t wrong = 0;
        double worst = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < e.size(); ++k) {
          if (!(scale[k] > 0.)) continue;
          const double m = e[k] * target[k] / (scale[k] * scale[k]);
          wrong += m <= 0.;
          worst = std::min(worst, m);
        }
        return std::make_pair(wrong, -worst);
      };
      double level_scale = 1.;
      std::vector<double> best = delta;
      auto best_q = quality(offsets(fine));
      const unsigned rounds = 4;
      for (unsigned round = 0; round < rounds; ++round) {
        for (unsigned it = 0; it < options_.iterations; ++it) {
          const std::vector<double> e = offsets(fine);
          bool short_of_goal = false;
          for (std::size_t k = 0; k < e.size() && !short_of_goal; ++k)
            short_of_goal = scale[k] > 0. && e[k] * target[k] < 0.999 * level_scale * target[k] * target[k];
          if (!short_of_goal) break; // every coordinate carries its goal: nothing to correct
          for (int c = 0; c < 3; ++c) {
            Eigen::VectorXd r(M);
            for (std::size_t j = 0; j < M; ++j) {
              const std::size_t k = c * M + j;
              const double goal = level_scale * target[k];
              r[Eigen::Index(j)] = (e[k] * goal < goal * goal) ? goal - e[k] : 0.;
            }
            const Eigen::VectorXd step = solver.solve(J.transpose() * r);
            for (std::size_t j = 0; j < M; ++j) {
              const double lim = options_.max_offset * level_scale * alpha * choice.marked[j].min_edge;
              delta[c * M + j] = std::clamp(delta[c * M + j] + step[Eigen::Index(j)], -lim, lim);
            }
          }
          fine = synth(delta);
        }
        const double f = spend_budget(delta);
        level_scale *= f;
        const auto q = quality(offsets(fine));
        if (q < best_q) {
          best_q = q;
          best = delta;
        }
        if (q.first == 0 && std::abs(f - 1.) < 0.02) break; // converged at the budget
      }
      delta = best;
      fine = synth(delta);
    } else if (options_.target_rms > 0.) {
      spend_budget(delta);
    }

    Embedding_result<Kernel> out;
    out.positions = fine;
    out.watermark = w;
    Watermark_record& r = out.record;
    r.vertices = pyramid_->fine_vertex_count();
    r.faces = pyramid_->fine_faces().size();
    r.original_digest = digest_;
    r.largest_side = largest_side_;
    r.diagonal = diagonal_;
    r.pyramid_coarse_vertices = pyramid_->coarse_vertex_count();
    r.min_triangle_angle = options_.min_triangle_angle;
    r.max_normal_change = options_.max_normal_change;
    r.level = L.n;
    r.closed_loop = options_.closed_loop;
    r.strength = alpha;
    r.threshold = options_.threshold;
    r.bits = choice.fitting_bits;
    r.requested_bits = requested;
    r.message_bytes = message.size();
    r.message = message;
    r.marked = choice.marked;
    r.rms = internal::rms_displacement(fine, original, diagonal_, &r.max);
    const auto x = extract_impl(*pyramid_, L.coarse, fine, r, nullptr);
    out.unattacked_correlation = linear_correlation(x, w).value;
    std::size_t wrong = 0;
    for (std::size_t k = 0; k < w.size(); ++k) wrong += (x[k] != w[k]);
    out.unattacked_bit_errors = double(wrong) / double(std::max<std::size_t>(1, w.size()));
    (void)key;
    return out;
  }

  // J (M x M): response of the re-analysed coarse coordinate of marked vertex i to a unit
  // edit of marked vertex j's coarse coordinate, through zero-detail synthesis and replay.
  // It is the same for x, y and z (both operators act per coordinate).
  // Columns of the coarse response, one per edited vertex, each holding the response at every
  // vertex present on the level (in the order of Level::present). The columns do not depend on
  // which other vertices are marked, so the replacement rounds only compute new ones.
  using Response_columns = std::map<Index, std::vector<double>>;

  Eigen::MatrixXd coarse_response(const Choice& choice, Response_columns& columns) const
  {
    const Level& L = *choice.level;
    const std::size_t M = choice.marked.size(), N = pyramid_->fine_vertex_count();
    std::vector<Index> missing;
    for (const auto& m : choice.marked)
      if (!columns.count(m.vertex)) missing.push_back(m.vertex);
    const std::size_t block =
        std::max<std::size_t>(1, std::min<std::size_t>(missing.size(), (std::size_t(1) << 25) / std::max<std::size_t>(1, N)));
    std::vector<double> values;
    for (std::size_t j0 = 0; j0 < missing.size(); j0 += block) {
      const std::size_t B = std::min(block, missing.size() - j0);
      values.assign(N * B, 0.);
      for (std::size_t b = 0; b < B; ++b) values[std::size_t(missing[j0 + b]) * B + b] = 1.;
      pyramid_->subdivide_channels(values, B, L.n);
      pyramid_->replay_channels(values, B, L.n);
      for (std::size_t b = 0; b < B; ++b) {
        std::vector<double>& col = columns[missing[j0 + b]];
        col.resize(L.present.size());
        for (std::size_t i = 0; i < L.present.size(); ++i) col[i] = values[std::size_t(L.present[i]) * B + b];
      }
    }
    if (L.row_of.empty()) {
      auto& row_of = const_cast<Level&>(L).row_of;
      row_of.assign(N, -1);
      for (std::size_t i = 0; i < L.present.size(); ++i) row_of[L.present[i]] = std::ptrdiff_t(i);
    }
    Eigen::MatrixXd J(M, M);
    for (std::size_t j = 0; j < M; ++j) {
      const std::vector<double>& col = columns.at(choice.marked[j].vertex);
      for (std::size_t i = 0; i < M; ++i)
        J(Eigen::Index(i), Eigen::Index(j)) = col[std::size_t(L.row_of[choice.marked[i].vertex])];
    }
    return J;
  }

  Embedding_options options_;
  std::shared_ptr<const Mesh_pyramid<Kernel>> pyramid_;
  std::vector<std::size_t> ladder_;
  double largest_side_ = 0., diagonal_ = 0.;
  std::uint64_t digest_ = 0;
  mutable std::map<std::size_t, std::unique_ptr<Level>> levels_;

  template <typename K>
  friend class Watermark_detector;
};

/// \ingroup cgal_wm_watermark
/// Detects watermarks of one original: built from the original mesh and a record, it rebuilds
/// the original's pyramid exactly as the embedding did and then tests suspects.
template <typename Kernel = CGAL::Exact_predicates_inexact_constructions_kernel>
class Watermark_detector {
public:
  using Point_3 = typename Kernel::Point_3;

  /// \throws Record_error if `record` was not made from `original`; Invalid_mesh_error for a
  ///   mesh the pyramid cannot take.
  template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
  Watermark_detector(const TriangleMesh& original, const Watermark_record& record,
                     const NamedParameters& np = CGAL::parameters::default_values())
      : record_(record)
  {
    internal::check_input_mesh(original);
    const auto vpm = CGAL::parameters::choose_parameter(CGAL::parameters::get_parameter(np, CGAL::internal_np::vertex_point),
                                                        get_const_property_map(CGAL::vertex_point, original));
    const auto pos = internal::read_positions<TriangleMesh, decltype(vpm), Point_3>(original, vpm);
    const auto fs = internal::read_faces(original, internal::make_vertex_indices(original));
    if (pos.size() != record.vertices || fs.size() != record.faces || mesh_digest(pos, fs) != record.original_digest)
      throw Record_error("cgal_wm: this record was not made from this original mesh (vertex count, faces or "
                         "coordinates differ)");
    pyramid_ = std::make_shared<const Mesh_pyramid<Kernel>>(build_pyramid_impl<Kernel>(
        original, record.pyramid_coarse_vertices,
        parameters::min_triangle_angle(record.min_triangle_angle,
                                       parameters::max_normal_change(record.max_normal_change, np))));
    if (pyramid_->coarse_vertex_count() > record.level)
      throw Record_error("cgal_wm: the original's pyramid does not reach the record's level");
    reference_ = pyramid_->replay(pyramid_->original_positions(), record.level);
  }

  /// Shares the pyramid of `embedder` (which marked the copies of `record`): no rebuild, so a
  /// model shop can test a leaked copy against every buyer's record cheaply.
  /// \throws Record_error if `record` was not made from the embedder's original and options.
  Watermark_detector(const Watermark_embedder<Kernel>& embedder, const Watermark_record& record)
      : record_(record), pyramid_(embedder.pyramid_)
  {
    const auto& o = embedder.options();
    if (record.original_digest != embedder.digest_ || record.vertices != pyramid_->fine_vertex_count() ||
        record.min_triangle_angle != o.min_triangle_angle || record.max_normal_change != o.max_normal_change ||
        record.level < pyramid_->coarse_vertex_count())
      throw Record_error("cgal_wm: this record was not made with this embedder's original and pyramid");
    reference_ = pyramid_->replay(pyramid_->original_positions(), record.level);
  }

  /// The original's pyramid.
  const Mesh_pyramid<Kernel>& pyramid() const { return *pyramid_; }
  /// The record.
  const Watermark_record& record() const { return record_; }

  /// Tests positions in the original's connectivity and vertex order for the watermark of
  /// `key`, at false-positive rate `max_false_positive_rate`. Vertices flagged in `missing`
  /// (one flag per vertex, optional) count as erasures.
  Detection_result detect(const std::vector<Point_3>& suspect, const std::string& key,
                          double max_false_positive_rate = 1e-6, const std::vector<char>* missing = nullptr) const
  {
    if (suspect.size() != record_.vertices)
      throw Mismatch_error("cgal_wm: the suspect has " + std::to_string(suspect.size()) + " vertices, the original " +
                           std::to_string(record_.vertices) +
                           "; use detect_copy() for a copy with other connectivity");
    Detection_result d;
    d.max_false_positive_rate = max_false_positive_rate;
    const bool differential = (extractor_override_.empty() ? record_.extractor : extractor_override_) == "differential";
    d.extracted = Watermark_embedder<Kernel>::extract_impl(*pyramid_, reference_, suspect, record_, missing,
                                                           differential ? &rings() : nullptr);
    // The reference bits come from the key (and, for a message, the text kept in the record);
    // the message is read from the extracted bits independently, so an unreadable message
    // does not prevent a decision on the correlation.
    std::vector<int> w;
    if (record_.message_bytes > 0) {
      d.has_message = true;
      std::vector<double> soft(d.extracted.begin(), d.extracted.end());
      const auto msg = decode_message(soft, record_.message_bytes, key);
      d.message_valid = msg.valid;
      if (msg.valid) d.message = msg.text;
      w = encode_message(record_.message, key, record_.bits);
    } else {
      w = watermark_bits(key, record_.bits);
    }
    const auto c = linear_correlation(d.extracted, w);
    d.correlation = c.value;
    d.bits = c.bits;
    d.erased = c.erased;
    std::vector<int> kept;
    for (std::size_t k = 0; k < w.size(); ++k)
      if (d.extracted[k] != 0) kept.push_back(w[k]);
    const auto plus = std::size_t(std::count(kept.begin(), kept.end(), 1));
    const Correlation_null_distribution null(kept.size(), plus);
    d.p_value = null.tail(d.correlation);
    d.threshold = null.threshold(max_false_positive_rate);
    d.detected = d.p_value <= max_false_positive_rate;
    return d;
  }

  /// Same as above for a mesh; it must have the original's connectivity and vertex order.
  /// \throws Mismatch_error otherwise.
  template <typename TriangleMesh>
  Detection_result detect(const TriangleMesh& suspect, const std::string& key, double max_false_positive_rate = 1e-6) const
  {
    check_same_connectivity(*pyramid_, suspect);
    std::vector<Point_3> pos;
    for (const auto& p : get_positions(suspect)) pos.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
    return detect(pos, key, max_false_positive_rate);
  }

  /// Tests any copy: `suspect` is registered onto `original` (which must be the mesh this
  /// detector was built from) and, when it does not have the original's connectivity (other
  /// vertex count, order or faces), resampled onto it; vertices the suspect lacks count as
  /// erasures. The result reports the transform, the residual and the time per stage.
  /// \throws Mismatch_error if the connectivity differs and resampling is switched off.
  template <typename TriangleMesh>
  Detection_result detect_copy(const TriangleMesh& original, const TriangleMesh& suspect, const std::string& key,
                               double max_false_positive_rate = 1e-6,
                               const Copy_detection_options& o = Copy_detection_options()) const
  {
    using Clock = std::chrono::steady_clock;
    auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
    bool same = true;
    try {
      check_same_connectivity(*pyramid_, suspect);
    } catch (const Mismatch_error&) {
      same = false;
    }
    if (!same && !o.resampling)
      throw Mismatch_error("cgal_wm: the suspect does not have the original's connectivity and resampling is off");
    Detection_result d;
    TriangleMesh work = suspect;
    auto t0 = Clock::now();
    bool in_frame = false;
    if (same) {
      const auto sp = get_positions(work);
      const auto& op = pyramid_->original_positions();
      double sum = 0.;
      for (std::size_t i = 0; i < op.size(); ++i) sum += CGAL::to_double(CGAL::squared_distance(sp[i], op[i]));
      in_frame = std::sqrt(sum / double(op.size())) < o.in_frame_distance * record_.diagonal;
    }
    if (o.registration && !in_frame) {
      if (same) {
        // Vertex i of the suspect is vertex i of the original: fit the similarity to those
        // pairs rather than to nearest points, which noise biases near sharp edges. The fit is
        // trimmed like the ICP refinement (the farthest `final_trim` of the pairs left out,
        // five rounds) so that the marks themselves do not pull it.
        std::vector<Eigen::Vector3d> xs, ys;
        for (const auto& p : get_positions(work)) xs.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
        for (const auto& p : pyramid_->original_positions())
          ys.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
        const auto fit = fit_similarity_trimmed(xs, ys, std::clamp(o.correspondence_trim, 0., 0.9));
        d.transform = fit.transform;
        d.registration_residual = fit.rms / record_.diagonal;
      } else {
        const auto reg = register_suspect(original, work);
        d.transform = reg.transform;
        d.registration_residual = reg.residual;
      }
      apply_similarity(work, d.transform);
      d.registered = true;
    }
    d.registration_seconds = since(t0);
    t0 = Clock::now();
    std::vector<Point_3> pos;
    std::vector<char> missing;
    if (same) {
      for (const auto& p : get_positions(work)) pos.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
    } else {
      const auto rs = resample_onto_original(original, work);
      for (const auto& p : rs.positions) pos.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
      missing = rs.missing;
      d.matched = rs.matched;
      d.projected = rs.projected;
      d.missing = rs.missing_count;
      d.resampled = true;
    }
    d.resampling_seconds = since(t0);
    t0 = Clock::now();
    Detection_result r = detect(pos, key, max_false_positive_rate, missing.empty() ? nullptr : &missing);
    r.extraction_seconds = since(t0);
    r.registered = d.registered;
    r.transform = d.transform;
    r.registration_residual = d.registration_residual;
    r.resampled = d.resampled;
    r.matched = d.matched;
    r.projected = d.projected;
    r.missing = d.missing;
    r.registration_seconds = d.registration_seconds;
    r.resampling_seconds = d.resampling_seconds;
    return r;
  }

  /// Uses `extractor` ("sign" or "differential") instead of the record's; empty restores it.
  void set_extractor(const std::string& extractor)
  {
    if (!extractor.empty() && extractor != "sign" && extractor != "differential")
      throw Error("cgal_wm: unknown extractor '" + extractor + "' (sign or differential)");
    extractor_override_ = extractor;
  }

private:
  // 1-rings of the marked vertices on the watermark level, built on first use.
  const std::vector<std::vector<internal::Index>>& rings() const
  {
    if (rings_.empty() && !record_.marked.empty()) {
      Pyramid_analysis<Kernel> a;
      a.level = record_.level;
      a.positions = reference_;
      CGAL::Surface_mesh<Point_3> m;
      const auto ids = extract_level_mesh(*pyramid_, a, m);
      std::vector<std::ptrdiff_t> at(pyramid_->fine_vertex_count(), -1);
      for (std::size_t i = 0; i < ids.size(); ++i) at[ids[i]] = std::ptrdiff_t(i);
      rings_.resize(record_.marked.size());
      for (std::size_t j = 0; j < record_.marked.size(); ++j) {
        const auto v = typename CGAL::Surface_mesh<Point_3>::Vertex_index(
            static_cast<typename CGAL::Surface_mesh<Point_3>::size_type>(at[record_.marked[j].vertex]));
        for (auto u : CGAL::vertices_around_target(v, m)) rings_[j].push_back(ids[u.idx()]);
      }
    }
    return rings_;
  }

  std::string extractor_override_;
  mutable std::vector<std::vector<internal::Index>> rings_;
  Watermark_record record_;
  std::shared_ptr<const Mesh_pyramid<Kernel>> pyramid_;
  std::vector<Point_3> reference_;
};

} // namespace cgal_wm

#endif // CGAL_WM_WATERMARK_H
