// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_EMBEDDING_H
#define CGAL_WM_EMBEDDING_H

/// \file embedding.h
/// Key-driven watermark embedding into a coarse level of the pyramid (docs/algorithm.md §4).
///
/// Pick coarse vertices whose shortest edge exceeds a threshold, in an order drawn from the
/// key, never two neighbours (level_selection.h); move each by
/// `alpha * min_edge * (w_x, w_y, w_z)`; resynthesise the fine mesh with the original details.
/// The paper stops there ("open loop"). Because synthesis followed by analysis does not give
/// the edit back, the default "closed loop" adds the zero-detail synthesis of coarse offsets
/// to the original, chosen by a regularised Gauss–Newton iteration so that the re-analysed
/// coarse level carries every bit, at the distortion the paper's offsets have in that model
/// (or at a requested RMS).

#include <cgal_wm/defaults.h>
#include <cgal_wm/embedding_options.h>
#include <cgal_wm/exceptions.h>
#include <cgal_wm/extraction.h>
#include <cgal_wm/internal/closed_loop.h>
#include <cgal_wm/internal/level_response.h>
#include <cgal_wm/internal/watermark_original.h>
#include <cgal_wm/level_selection.h>
#include <cgal_wm/payload.h>
#include <cgal_wm/random.h>
#include <cgal_wm/record.h>
#include <cgal_wm/statistics.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// Embeds watermarks into copies of one original. The pyramid is built once, in the
/// constructor; the first `embed()` on a level analyses it and computes the closed loop's
/// responses of its candidate vertices, and every later call costs the level choice, a small
/// solve and one sum of responses: a model shop fingerprints each buyer's copy with its own
/// key from one embedder.
///
/// Thread safety: `embed()`, `embed_message()` and `extract()` may be called from several
/// threads at once; the analysed levels and responses they share are built once each under a
/// lock, and a copy does not depend on which thread or copy built them. Copies of an embedder
/// share its pyramid, levels and responses. `set_preparation_threads()` is not synchronised:
/// call it before embedding.
template <typename Kernel = CGAL::Exact_predicates_inexact_constructions_kernel>
class Watermark_embedder {
public:
  using Point_3 = typename Kernel::Point_3;
  using Index = internal::Index;

  /// Builds the pyramid of `original`.
  /// \tparam TriangleMesh a model of `FaceListGraph`
  /// \param np optional named parameters among those below
  /// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `original`}
  ///   \cgalParamDefault{the internal point map of `original`} \cgalParamNEnd \cgalNamedParamsEnd
  /// \throws Error for a non-positive strength, a negative threshold, a negative or
  ///   non-finite target RMS, or both a vertex-RMS and a surface-RMS target;
  ///   Invalid_mesh_error for input the pyramid cannot take (see build_pyramid()), a mesh of
  ///   fewer than `defaults::min_mesh_vertices` vertices or a `coarse_vertices` outside `[4, N)`.
  template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
  explicit Watermark_embedder(const TriangleMesh& original, const Embedding_options& options = Embedding_options(),
                              const NamedParameters& np = CGAL::parameters::default_values())
      : options_(options)
  {
    const Level_ladder ladder =
        watermark_level_ladder(checked_vertex_count(original, options, np), options.coarse_vertices);
    original_ = std::make_shared<const internal::Watermark_original<Kernel>>(
        original, ladder.pyramid_vertices, options.min_triangle_angle, options.max_normal_change, np);
    set_ladder(ladder);
  }

  /// Same as above with the pyramid of `original` given instead of built, e.g. one read with
  /// `read_pyramid_file()` (pyramid_io.h): the embedder then marks exactly as the one above
  /// would, without the build. `pyramid` must be that of `original` (positions bit for bit,
  /// vertex order, faces), with the angles of `options` and the weights of `np`, and reach
  /// the level the build above would reach: built for the level `options` ask (see
  /// `watermark_level_ladder()`), or for another when it stopped above both.
  /// \throws Mismatch_error if it is not; otherwise as above.
  template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
  Watermark_embedder(const TriangleMesh& original, Mesh_pyramid<Kernel> pyramid,
                     const Embedding_options& options = Embedding_options(),
                     const NamedParameters& np = CGAL::parameters::default_values())
      : options_(options)
  {
    const Level_ladder ladder =
        watermark_level_ladder(checked_vertex_count(original, options, np), options.coarse_vertices);
    internal::check_pyramid_of(pyramid, original, options.min_triangle_angle, options.max_normal_change, np);
    // A build asked for `q` makes a prefix of one collapse sequence and stops at `q` or where
    // no collapse is left: the pyramid given (asked for c, reaching r) is the one a build for
    // `q` makes when it stopped at q, or stopped early above both.
    const std::size_t q = ladder.pyramid_vertices, r = pyramid.coarse_vertex_count(),
                      c = pyramid.settings().coarse_vertices;
    if (!(r == q || (r > q && r > c)))
      throw Mismatch_error("cgal_wm: the pyramid given reaches level " + std::to_string(r) + ", these options build to " +
                           std::to_string(q));
    original_ = std::make_shared<const internal::Watermark_original<Kernel>>(std::move(pyramid));
    set_ladder(ladder);
  }

  /// The pyramid of the original.
  const Mesh_pyramid<Kernel>& pyramid() const { return original_->pyramid(); }
  /// The options in force.
  const Embedding_options& options() const { return options_; }
  /// The levels searched, finest first (those of the ladder the pyramid reaches).
  const std::vector<std::size_t>& levels() const { return ladder_; }
  /// Threads that compute a level's closed-loop responses, on the first copy that uses the
  /// level. Default 1.
  unsigned preparation_threads() const { return preparation_threads_; }
  /// Computes them on `n` threads (at least 1); the copies do not depend on it.
  void set_preparation_threads(unsigned n) { preparation_threads_ = std::max(1u, n); }

  /// Embeds `options().bits` random bits drawn from `key`.
  /// \throws Error with a surface-RMS target when no copy of the search met it (not seen:
  ///   on the six shared meshes, three keys each, the search ends after two embeddings).
  Embedding_result<Kernel> embed(const std::string& key) const
  {
    auto choice = choose_level(key, options_.bits);
    double budget = 0.;
    if (options_.closed_loop) {
      // the budget is the paper's embedding of the paper's selection, before any replacement
      if (!budget_given()) budget = paper_rms(choice, watermark_bits(key, choice.fitting_bits));
      prefer_responsive(choice, key, options_.bits);
    }
    return embed_in_budget(watermark_bits(key, choice.fitting_bits), choice, options_.bits, std::string(), budget);
  }

  /// Embeds the text `message` (UTF-8, 1 to 255 bytes) protected by a CRC-32 and a
  /// convolutional code (see payload.h); uses `max(options().bits, message_coded_bits())`
  /// watermark bits when they fit, repeating the code to fill them. The level is chosen as by
  /// embed(); when the coded bits do not fit on any level at `options().threshold`, the
  /// threshold is lowered (halved up to `defaults::message_threshold_halvings` times, then 0)
  /// and then, when the level is searched, levels finer than the ladder's top are tried, up to
  /// N / `defaults::message_top_divisor` vertices (docs/algorithm.md §4). The record states the
  /// level and threshold used. Messages that fit at `options().threshold` are embedded exactly
  /// as before this rule.
  /// \throws Message_error if the message does not fit into the bits this mesh can carry.
  Embedding_result<Kernel> embed_message(const std::string& key, const std::string& message) const
  {
    if (message.empty() || message.size() > 255) throw Message_error("cgal_wm: a message must have 1 to 255 bytes");
    const std::size_t need = message_coded_bits(message.size());
    const std::size_t requested = std::max(options_.bits, need);
    auto choice = choose_message_level(key, requested, need);
    double budget = 0.;
    if (options_.closed_loop && choice.fitting_bits >= need) {
      if (!budget_given()) budget = paper_rms(choice, encode_message(message, key, choice.fitting_bits));
      prefer_responsive(choice, key, requested);
    }
    if (choice.fitting_bits < need)
      throw Message_error("cgal_wm: the message needs " + std::to_string(need) + " watermark bits but this mesh carries " +
                          std::to_string(choice.fitting_bits) + " (at most " +
                          std::to_string(message_capacity(choice.fitting_bits)) + " bytes) at threshold " +
                          std::to_string(choice.threshold) + " on a level of " +
                          std::to_string(choice.level ? choice.level->vertex_count() : 0) + " vertices; shorten it");
    return embed_in_budget(encode_message(message, key, choice.fitting_bits), choice, requested, message, budget);
  }

  /// The distance between the original and a copy with the original's faces (`copy`: one
  /// position per vertex, in the original's vertex order), exactly as
  /// `surface_distance(original, copy)` measures it; the original's samples and tree are made
  /// on the first call (or surface-RMS search) and kept. What a surface-RMS search measures.
  /// \pre `copy.size()` is the original's vertex count
  Surface_distance copy_distance(const std::vector<Point_3>& copy) const
  {
    CGAL_precondition(copy.size() == pyramid().fine_vertex_count());
    return meter().measure(copy);
  }

  /// Extracts the bits of `record` (with the record's extractor) from positions in the
  /// original's connectivity (no registration); a vertex flagged in `missing` (if given, one
  /// flag per vertex) is erased.
  std::vector<int> extract(const std::vector<Point_3>& suspect, const Watermark_record& record,
                           const std::vector<char>* missing = nullptr) const
  {
    return extract_watermark_bits(original_->level(record.level), suspect, record,
                                  extractor_from_name(record.extractor), missing);
  }

  /// \cond SKIP_IN_MANUAL
  // The original as the detector shares it (Watermark_detector(embedder, record)).
  const std::shared_ptr<const internal::Watermark_original<Kernel>>& shared_original() const { return original_; }
  // The closed loop's responses, which such a detector reads instead of computing them again.
  const std::shared_ptr<const internal::Response_store<Kernel>>& shared_responses() const { return responses_; }
  /// \endcond

private:
  // The checks both constructors make of their input; the vertex count of `original`.
  template <typename TriangleMesh, typename NamedParameters>
  static std::size_t checked_vertex_count(const TriangleMesh& original, const Embedding_options& options,
                                          const NamedParameters& np)
  {
    auto budget_ok = [](double t) { return std::isfinite(t) && t >= 0.; };
    if (!(options.strength > 0.) || !(options.threshold >= 0.) || !budget_ok(options.target_rms) ||
        !budget_ok(options.target_surface_rms))
      throw Error("cgal_wm: strength must be positive, threshold and target RMS finite and non-negative");
    if (options.target_rms > 0. && options.target_surface_rms > 0.)
      throw Error("cgal_wm: a vertex-RMS and a surface-RMS target exclude each other");
    internal::check_input_mesh(original, internal::point_map_of(original, np));
    const std::size_t n = static_cast<std::size_t>(std::distance(vertices(original).first, vertices(original).second));
    if (n < defaults::min_mesh_vertices)
      throw Invalid_mesh_error("cgal_wm: a mesh of fewer than " + std::to_string(defaults::min_mesh_vertices) +
                               " vertices cannot carry a watermark");
    return n;
  }

  // The ladder's levels the pyramid reaches (its coarsest if none), and the response store.
  void set_ladder(const Level_ladder& ladder)
  {
    const std::size_t reached = pyramid().coarse_vertex_count();
    for (std::size_t l : ladder.levels)
      if (l >= reached) ladder_.push_back(l);
    if (ladder_.empty()) ladder_.push_back(reached);
    responses_ = std::make_shared<const internal::Response_store<Kernel>>(options_.threshold * original_->largest_side());
    meter_ = std::make_shared<Lazy_meter>();
  }

  // A budget is set by the options, not by the paper's embedding.
  bool budget_given() const { return options_.target_rms > 0. || options_.target_surface_rms > 0.; }

  // The original's surface, measured against, made on the first search and shared by copies.
  struct Lazy_meter {
    std::once_flag once;
    std::unique_ptr<const internal::Surface_meter<Point_3>> meter;
  };
  const internal::Surface_meter<Point_3>& meter() const
  {
    std::call_once(meter_->once, [this] {
      meter_->meter = std::make_unique<const internal::Surface_meter<Point_3>>(pyramid().original_positions(),
                                                                              pyramid().fine_faces());
    });
    return *meter_->meter;
  }

  struct Choice : Vertex_selection {
    const Watermark_level<Kernel>* level = nullptr;
    double threshold = 0.; // T of the selection, in units of the largest side
  };

  Choice select(const Watermark_level<Kernel>& L, const std::string& key, std::size_t bits, double threshold,
                const std::vector<char>* banned = nullptr) const
  {
    Choice c;
    static_cast<Vertex_selection&>(c) =
        select_marked_vertices(L, key, bits, threshold * original_->largest_side(), banned);
    c.level = &L;
    c.threshold = threshold;
    return c;
  }

  // The selection of `bits` bits at threshold `t` on the first of `levels` where all fit, else
  // on the one where most fit (the first of those).
  Choice best_level(const std::vector<std::size_t>& levels, const std::string& key, std::size_t bits, double t) const
  {
    Choice best;
    for (std::size_t n : levels) {
      Choice c = select(original_->level(n), key, bits, t);
      if (c.fitting_bits > best.fitting_bits) best = std::move(c);
      if (best.fitting_bits == bits) break;
    }
    return best;
  }

  Choice choose_level(const std::string& key, std::size_t bits) const
  {
    Choice best = best_level(ladder_, key, bits, options_.threshold);
    if (best.fitting_bits == 0)
      throw Invalid_mesh_error("cgal_wm: no coarse vertex has all its edges longer than the threshold " +
                               std::to_string(options_.threshold) + " x the largest side; lower the threshold");
    return best;
  }

  // A message needs all its `need` coded bits. When they do not fit on the ladder at T, the
  // threshold is halved up to `defaults::message_threshold_halvings` times, then 0; when they
  // still do not fit and the level is searched, the levels finer than the ladder's top, up to
  // N / `defaults::message_top_divisor`, are tried at threshold 0, coarsest first. Returns the
  // first choice that fits, else the one where most bits fit.
  Choice choose_message_level(const std::string& key, std::size_t requested, std::size_t need) const
  {
    Choice best = best_level(ladder_, key, requested, options_.threshold);
    std::vector<double> lower;
    for (int k = 1; k <= defaults::message_threshold_halvings; ++k) lower.push_back(std::ldexp(options_.threshold, -k));
    lower.push_back(0.);
    for (double t : lower) {
      if (best.fitting_bits >= need || options_.threshold == 0.) break;
      Choice c = best_level(ladder_, key, requested, t);
      if (c.fitting_bits > best.fitting_bits) best = std::move(c);
    }
    if (best.fitting_bits < need && options_.coarse_vertices == 0) {
      std::vector<std::size_t> finer;
      const double top = double(pyramid().fine_vertex_count()) / double(defaults::message_top_divisor);
      for (double r = double(ladder_.front()) / defaults::ladder_ratio; r <= top; r /= defaults::ladder_ratio)
        finer.push_back(std::size_t(r));
      for (std::size_t n : finer) {
        if (best.fitting_bits >= need) break;
        Choice c = select(original_->level(n), key, requested, 0.);
        if (c.fitting_bits > best.fitting_bits) best = std::move(c);
      }
    }
    if (best.fitting_bits == 0)
      throw Message_error("cgal_wm: no coarse vertex can carry a bit of the message on this mesh");
    return best;
  }

  // Closed loop: weak responders (level_selection.h) are replaced by the next candidates in
  // key order, for a few rounds; the response of the final choice is kept in `c`.
  void prefer_responsive(Choice& c, const std::string& key, std::size_t bits) const
  {
    std::vector<char> banned(pyramid().fine_vertex_count(), 0);
    for (int round = 0; round < defaults::replacement_rounds && !c.marked.empty(); ++round) {
      const auto cols = responses_->at(*c.level).columns(c.marked, preparation_threads_);
      std::vector<double> own(c.marked.size());
      for (std::size_t j = 0; j < own.size(); ++j) own[j] = cols[j]->coarse[std::size_t(c.level->row(c.marked[j].vertex))];
      const auto weak = weak_responders(own);
      if (weak.empty()) return;
      for (std::size_t j : weak) banned[c.marked[j].vertex] = 1;
      c = select(*c.level, key, bits, c.threshold, &banned);
    }
  }

  internal::Additive_model<Kernel> model(const Choice& choice) const
  {
    return internal::additive_model(responses_->at(*choice.level), choice.marked, preparation_threads_);
  }

  // The paper's offsets of `w` on `choice`, 3 x M coordinate-major (see Coarse_edit).
  std::vector<double> paper_offsets(const Choice& choice, const std::vector<int>& w) const
  {
    const std::size_t M = choice.marked.size();
    std::vector<double> d(3 * M, 0.);
    for (std::size_t j = 0, k = 0; j < M; ++j)
      for (unsigned c = 0; c < choice.marked[j].bits; ++c, ++k) d[c * M + j] = options_.strength * choice.marked[j].min_edge * w[k];
    return d;
  }

  // The RMS displacement of the paper's offsets of `w` with `choice` in the additive model.
  double paper_rms(const Choice& choice, const std::vector<int>& w) const
  {
    const auto m = model(choice);
    const internal::Linear_edit edit(m.J, m.G, pyramid().fine_vertex_count(), original_->diagonal());
    return edit.rms(paper_offsets(choice, w));
  }

  // embed_bits() at the options' vertex-RMS target; with a surface-RMS budget B, at the target
  // searched (docs/algorithm.md §4): start at B, rescale by aim x B / measured until a copy
  // measures within [accept x B, B], keep the last copy within B, at most
  // `defaults::surface_rms_rounds` embeddings.
  Embedding_result<Kernel> embed_in_budget(const std::vector<int>& w, const Choice& choice, std::size_t requested,
                                           const std::string& message, double open_budget) const
  {
    const double B = options_.target_surface_rms;
    if (!(B > 0.)) return embed_bits(w, choice, requested, message, open_budget, options_.target_rms);
    std::optional<Embedding_result<Kernel>> best;
    double target = B;
    int round = 0;
    while (round < defaults::surface_rms_rounds) {
      ++round;
      auto r = embed_bits(w, choice, requested, message, 0., target);
      r.surface_distance = copy_distance(r.positions);
      const double s = r.surface_distance.larger_rms();
      const bool fits = s <= B;
      if (fits) best = std::move(r);
      if ((fits && s >= defaults::surface_rms_accept * B) || !(s > 0.)) break;
      target *= defaults::surface_rms_aim * B / s;
    }
    if (!best)
      throw Error("cgal_wm: no copy within the surface RMS budget " + std::to_string(B) + " after " +
                  std::to_string(round) + " embeddings");
    best->embedding_rounds = round;
    return std::move(*best);
  }

  // `target`: the vertex-RMS budget when positive. Else, in closed loop, `open_budget` (the
  // paper's RMS for the same key and level), or when 0 that of `choice` itself.
  Embedding_result<Kernel> embed_bits(const std::vector<int>& w, const Choice& choice, std::size_t requested,
                                      const std::string& message, double open_budget, double target) const
  {
    std::vector<double> delta = paper_offsets(choice, w);
    if (!options_.closed_loop) {
      // the paper: full synthesis of the edited analysis
      const internal::Coarse_edit<Kernel> edit(*choice.level, choice.marked, original_->diagonal());
      std::vector<Point_3> fine = edit.synthesize(delta);
      if (target > 0.) internal::spend_budget(edit, delta, fine, target);
      return make_result(std::move(fine), w, choice, requested, message, nullptr);
    }
    const std::size_t M = choice.marked.size();
    internal::Margin_goals g;
    g.target = delta;
    g.scale.assign(3 * M, 0.);
    g.alpha = options_.strength;
    for (std::size_t j = 0; j < M; ++j) {
      g.min_edge.push_back(choice.marked[j].min_edge);
      for (unsigned c = 0; c < choice.marked[j].bits; ++c) g.scale[c * M + j] = g.alpha * choice.marked[j].min_edge;
    }
    const auto m = model(choice);
    const internal::Linear_edit edit(m.J, m.G, pyramid().fine_vertex_count(), original_->diagonal());
    std::vector<double> state = edit.synthesize(delta);
    const double budget = target > 0. ? target : (open_budget > 0. ? open_budget : edit.rms(state));
    internal::run_closed_loop(edit, m.J, g, budget, {options_.iterations, options_.regularization, options_.max_offset},
                              delta, state);
    // the replayed level of the copy is the original's plus J delta (replay is linear)
    const std::vector<double> e = edit.offsets(delta);
    return make_result(responses_->at(*choice.level).synthesize(m.columns, delta), w, choice, requested, message, &e);
  }

  // `offsets`: the re-analysed offsets of `fine` at the marked vertices (3 x M,
  // coordinate-major) when known; else the self-check replays `fine`.
  Embedding_result<Kernel> make_result(std::vector<Point_3> fine, const std::vector<int>& w, const Choice& choice,
                                       std::size_t requested, const std::string& message,
                                       const std::vector<double>* offsets) const
  {
    Embedding_result<Kernel> out;
    Watermark_record& r = out.record;
    r.vertices = pyramid().fine_vertex_count();
    r.faces = pyramid().fine_faces().size();
    r.original_digest = original_->digest();
    r.largest_side = original_->largest_side();
    r.diagonal = original_->diagonal();
    r.pyramid_coarse_vertices = pyramid().coarse_vertex_count();
    r.min_triangle_angle = options_.min_triangle_angle;
    r.max_normal_change = options_.max_normal_change;
    r.level = choice.level->vertex_count();
    r.closed_loop = options_.closed_loop;
    r.strength = options_.strength;
    r.threshold = choice.threshold;
    r.bits = choice.fitting_bits;
    r.requested_bits = requested;
    r.message_bytes = message.size();
    r.message = message;
    r.marked = choice.marked;
    r.rms = internal::rms_displacement(fine, pyramid().original_positions(), r.diagonal, &r.max);
    const auto x = offsets ? internal::offset_signs(*offsets, choice.marked)
                           : extract_watermark_bits(*choice.level, fine, r, Extractor::sign);
    out.unattacked_correlation = linear_correlation(x, w).value;
    std::size_t wrong = 0;
    for (std::size_t k = 0; k < w.size(); ++k) wrong += (x[k] != w[k]);
    out.unattacked_bit_errors = double(wrong) / double(std::max<std::size_t>(1, w.size()));
    out.positions = std::move(fine);
    out.watermark = w;
    return out;
  }

  Embedding_options options_;
  std::shared_ptr<const internal::Watermark_original<Kernel>> original_;
  std::shared_ptr<const internal::Response_store<Kernel>> responses_;
  std::shared_ptr<Lazy_meter> meter_;
  unsigned preparation_threads_ = 1;
  std::vector<std::size_t> ladder_;
};


/// \ingroup cgal_wm_watermark
/// Marks `tm` with the watermark of `key`: builds the pyramid of `tm`, embeds (random bits, or
/// a text message) and writes the marked positions through the vertex point map of `tm`, or
/// through `output_vertex_point_map` when given (then `tm` is left unchanged). To mark many
/// copies of one original, build a Watermark_embedder once instead.
///
/// \tparam TriangleMesh a model of `FaceListGraph` and `HalfedgeGraph`
/// \param tm the original; its faces are those of the marked copy
/// \param key the owner's secret key
/// \param np optional named parameters among those below (`vertex_point_map` and
///   `number_of_iterations` are CGAL's, the others are in `cgal_wm::parameters`)
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the positions read (and written unless an output map is given)}
///     \cgalParamDefault{internal point map of `tm`}
///   \cgalParamNEnd
///   \cgalParamNBegin{output_vertex_point_map}
///     \cgalParamDescription{where the marked positions go (same value type)}
///     \cgalParamDefault{`vertex_point_map`}
///   \cgalParamNEnd
///   \cgalParamNBegin{number_of_bits}
///     \cgalParamType{`std::size_t`}
///     \cgalParamDescription{watermark bits requested}
///     \cgalParamDefault{`defaults::bits` (250)}
///   \cgalParamNEnd
///   \cgalParamNBegin{message}
///     \cgalParamType{`std::string`}
///     \cgalParamDescription{embed this text (1 to 255 bytes\, see payload.h) instead of random bits}
///     \cgalParamDefault{none}
///   \cgalParamNEnd
///   \cgalParamNBegin{strength}
///     \cgalParamType{`double`}
///     \cgalParamDescription{alpha\, which sets the distortion budget}
///     \cgalParamDefault{`defaults::strength` (0.08)}
///   \cgalParamNEnd
///   \cgalParamNBegin{target_rms}
///     \cgalParamType{`double`}
///     \cgalParamDescription{distortion budget as RMS displacement / diagonal; replaces alpha's when positive}
///     \cgalParamDefault{0}
///   \cgalParamNEnd
///   \cgalParamNBegin{target_surface_rms}
///     \cgalParamType{`double`}
///     \cgalParamDescription{distortion budget as the larger one-sided surface RMS distance / diagonal
///       (searched\, see `Embedding_options::target_surface_rms`); excludes `target_rms`}
///     \cgalParamDefault{0}
///   \cgalParamNEnd
///   \cgalParamNBegin{threshold}
///     \cgalParamType{`double`}
///     \cgalParamDescription{T\, shortest edge of a marked vertex / largest side}
///     \cgalParamDefault{`defaults::threshold` (0.03)}
///   \cgalParamNEnd
///   \cgalParamNBegin{coarse_vertices}
///     \cgalParamType{`std::size_t`}
///     \cgalParamDescription{the watermark level; 0 searches the ladder}
///     \cgalParamDefault{0}
///   \cgalParamNEnd
///   \cgalParamNBegin{closed_loop}
///     \cgalParamType{`bool`}
///     \cgalParamDescription{closed loop\, or the paper's open loop}
///     \cgalParamDefault{`true`}
///   \cgalParamNEnd
///   \cgalParamNBegin{number_of_iterations}
///     \cgalParamType{`unsigned`}
///     \cgalParamDescription{Gauss–Newton iterations per closed-loop round}
///     \cgalParamDefault{`defaults::iterations` (4)}
///   \cgalParamNEnd
///   \cgalParamNBegin{min_triangle_angle\, max_normal_change}
///     \cgalParamType{`double`\, degrees}
///     \cgalParamDescription{pyramid collapse filter}
///     \cgalParamDefault{10\, 60}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
///
/// \return the embedding: marked positions, the record (write it with write_record()), the
///   embedded bits and the unattacked self-check.
/// \throws as Watermark_embedder's constructor, and Message_error for a message that does
///   not fit.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
auto embed_watermark(TriangleMesh& tm, const std::string& key,
                     const NamedParameters& np = CGAL::parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  using VPM = typename CGAL::GetVertexPointMap<TriangleMesh, NamedParameters>::type;
  using Kernel = typename CGAL::Kernel_traits<typename boost::property_traits<VPM>::value_type>::Kernel;
  const VPM vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                                   get_property_map(CGAL::vertex_point, tm));
  const Watermark_embedder<Kernel> embedder(tm, internal::embedding_options(np), np);
  const std::string message = choose_parameter(get_parameter(np, internal_np::message), std::string());
  auto result = message.empty() ? embedder.embed(key) : embedder.embed_message(key, message);
  auto out = choose_parameter(get_parameter(np, internal_np::output_vertex_point_map), vpm);
  std::size_t i = 0;
  for (auto v : vertices(tm)) put(out, v, result.positions[i++]);
  return result;
}

} // namespace cgal_wm

#endif // CGAL_WM_EMBEDDING_H
