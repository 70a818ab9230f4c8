// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// robustness_table [MESH ...] [--keys K1,K2,...] [--protocols paper,benchmark] [--only L1,L2,...]
//                  [--no-unmarked] [--statistic sign|informed|combined] [--budget B] [--bits N]
//                  [--message TEXT] [--out PREFIX] [--expect FILE] [--write-expected FILE] [--report JSON]
//
// The robustness table: for every mesh (default: the six shared test meshes) and key, embed
// once per protocol, apply every attack of robustness_cases.h, detect through
// align_copy() (registration and resampling as needed; a triangle-soup result is first
// repaired into a surface) and Watermark_detector::detect(), as detect_copy() does, and write
// PREFIX.json, PREFIX.md and PREFIX.svg.
//   paper protocol:     250 bits, alpha 0.08, T 0.03 (the library's defaults), carrying the
//                       longest prefix of `table_message` the bits that fit hold (10 bytes in
//                       250 bits), so that every attack also says whether the message was read;
//   benchmark protocol: 64 bits (--bits), the library's target RMS searched until the larger of
//                       the two one-sided RMS surface distances is at most the budget (--budget,
//                       default 2e-4 of the diagonal); bit error rate with erasures counted as
//                       one half.
// "message read" counts the copies whose text came back: from the sign test's hard bits alone,
// and from the detection (those, else the informed detector's soft values).
// --message TEXT: every copy of both protocols carries TEXT instead (the benchmark protocol's
// bits are then max(--bits, the text's coded bits)), so that the table shows how a text of
// that length survives each attack at each protocol's distortion.
// Every attacked copy also gets the matched-filter bound of its measured attack: the z-score
// of a detector that knows the mark's displacement field D (marked - original) exactly and
// takes the attack's residual R (aligned suspect - marked copy, over the vertices present) as
// white noise, |D| / sigma with sigma^2 = |R|^2 / (3 n). It is the optimum for additive white
// noise; for an attack that filters the mesh, R holds the filtered shape too, and a detector
// that estimates the filter (the informed one) can exceed it. The informed z (T / |y|) is
// shown beside it.
// False positives on the same run: every unmarked original under every attack, tested with
// each paper-protocol record, and every marked copy tested with a wrong key.
// --statistic S: what detection decides on (default: the library's, defaults::statistic); the
// sign test's and the informed detector's p-values are recorded beside the decision's.
// --expect FILE: exit 1 unless every "MESH LABEL" line of FILE (paper protocol, for meshes of
// this run) is detected for every key, and nothing is ever detected falsely.
// --write-expected FILE: write those lines for the attacks detected for every key.
// --report JSON: no run; the reports are regenerated from the JSON of an earlier run.

#include "bench_util.h"
#include "robustness_cases.h"
#include "robustness_report.h"

#include <cgal_wm/attacks/registry.h>
#include <cgal_wm/internal/parse_number.h>
#include <cgal_wm/io.h>
#include <cgal_wm/metrics.h>
#include <cgal_wm/watermark.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using json = nlohmann::json;

namespace {

const char* const usage_line =
    "usage: robustness_table [MESH ...] [--keys K1,K2] [--protocols paper,benchmark] [--only L1,L2] [--no-unmarked]\n"
    "                        [--statistic sign|informed|combined] [--budget B] [--bits N] [--message TEXT]\n"
    "                        [--out PREFIX] [--expect FILE] [--write-expected FILE] [--report JSON]\n";

constexpr double default_benchmark_budget = 2e-4; // of the diagonal, larger one-sided surface RMS
const std::string table_message = "cgal_wm 26"; // 10 bytes: message_capacity(250)

struct Options {
  std::vector<std::string> meshes, keys{"table-key-1", "table-key-2"}, protocols{"paper", "benchmark"}, only;
  bool unmarked = true;
  cgal_wm::Detection_statistic statistic = cgal_wm::defaults::statistic;
  double budget = default_benchmark_budget;
  std::size_t bits = 64; // of the benchmark protocol
  std::string message;   // --message: the text of every copy; empty: the default texts
  std::string out = "robustness", expect, write_expected, report;
};

std::vector<std::string> split(const std::string& s)
{
  std::vector<std::string> v;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');)
    if (!t.empty()) v.push_back(t);
  return v;
}

// One marked copy and its detector: the one embedding of a (mesh, key, protocol).
struct Marked {
  Mesh mesh;
  std::vector<K::Point_3> positions; // the marked positions, in the original's vertex order
  std::vector<K::Point_3> original;  // the original's positions
  std::vector<int> watermark;
  std::string message;               // the embedded text, empty when none
  std::unique_ptr<cgal_wm::Watermark_detector<K>> detector;
  json distortion;
};

// Embeds `key` into `original` with `o`: the text `text` when it is not empty; else, with
// `with_message`, the longest prefix of table_message that the bits which fit hold (learnt
// from a plain embedding with the same pyramid; no text when not even one byte fits); else
// random bits. The detector shares the embedder's pyramid.
Marked embed(const Mesh& original, const std::string& key, const cgal_wm::Embedding_options& o,
             cgal_wm::Detection_statistic statistic, bool with_message = false, const std::string& text = "")
{
  const cgal_wm::Watermark_embedder<K> embedder(original, o);
  std::string message = text;
  auto r = message.empty() ? embedder.embed(key) : embedder.embed_message(key, message);
  if (message.empty() && with_message) {
    message = table_message.substr(0, std::min(table_message.size(), cgal_wm::message_capacity(r.record.bits)));
    if (!message.empty()) r = embedder.embed_message(key, message);
  }
  Marked m;
  m.mesh = original;
  cgal_wm::set_positions(m.mesh, r.positions);
  m.positions = r.positions;
  m.original = embedder.pyramid().original_positions();
  m.watermark = r.watermark;
  m.message = message;
  m.detector = std::make_unique<cgal_wm::Watermark_detector<K>>(embedder, r.record);
  m.detector->set_statistic(statistic);
  // measured here, whatever the embedder measured in its search
  const auto d = cgal_wm::surface_distance(original, m.mesh);
  m.distortion = {{"bits", r.record.bits},
                  {"level", r.record.level},
                  {"threshold", r.record.threshold},
                  {"target_rms", o.target_rms},
                  {"target_surface_rms", o.target_surface_rms},
                  {"search_rounds", r.embedding_rounds},
                  {"surface_rms_original_to_marked", d.rms_a_to_b},
                  {"surface_rms_marked_to_original", d.rms_b_to_a},
                  {"hausdorff_original_to_marked", d.max_a_to_b},
                  {"hausdorff_marked_to_original", d.max_b_to_a},
                  {"vertex_rms", r.record.rms},
                  {"vertex_max", r.record.max},
                  {"unattacked_correlation", r.unattacked_correlation},
                  {"message", message}};
  return m;
}

// The benchmark protocol: `bits` bits at a surface-RMS budget (`target_surface_rms`: the
// embedder searches its vertex-RMS target until the larger one-sided surface RMS is within
// [0.9, 1] of `budget`).
Marked embed_benchmark(const Mesh& original, const std::string& key, cgal_wm::Detection_statistic statistic,
                       double budget, std::size_t bits, const std::string& text)
{
  cgal_wm::Embedding_options o;
  o.bits = bits;
  o.target_surface_rms = budget;
  return embed(original, key, o, statistic, false, text);
}

// The suspect an attack leaves: a surface, or a soup repaired into one.
Mesh attacked_copy(const Mesh& input, const robustness::Case& c, std::uint64_t seed, bool& soup)
{
  const auto out = cgal_wm::run_attack(cgal_wm::find_attack<Mesh>(c.attack), input, c.args, seed);
  soup = out.is_soup;
  if (!soup) return out.mesh;
  Mesh m;
  cgal_wm::soup_to_mesh(out.soup, m);
  return m;
}

double bit_error_rate(const std::vector<int>& extracted, const std::vector<int>& w)
{
  double e = 0.;
  for (std::size_t k = 0; k < w.size(); ++k) e += extracted[k] == 0 ? 0.5 : (extracted[k] != w[k] ? 1. : 0.);
  return w.empty() ? 0. : e / double(w.size());
}

// Attacks the marked copy with `c` and detects with the right and a wrong key, on one
// alignment of the suspect (what detect_copy() does for each key).
json run_case(const Mesh& original, const Marked& m, const std::string& key, const robustness::Case& c,
              std::uint64_t seed)
{
  json j{{"label", c.label}};
  const auto t0 = std::chrono::steady_clock::now();
  try {
    bool soup = false;
    const Mesh suspect = attacked_copy(m.mesh, c, seed, soup);
    const auto& det = *m.detector;
    const auto a = cgal_wm::align_copy(det.pyramid(), original, suspect, det.record().diagonal);
    const std::vector<char>* missing = a.missing.empty() ? nullptr : &a.missing;
    const double pfa = cgal_wm::defaults::max_false_positive_rate;
    const auto* surface = a.suspect_points.empty() ? nullptr : &a.suspect_points;
    const auto d = det.detect(a.positions, key, pfa, missing, surface);
    const auto w = det.detect(a.positions, "wrong-" + key, pfa, missing, surface);
    const double bound = bench::matched_filter_bound(m.original, m.positions, a.positions, a.missing, m.detector->record().diagonal);
    if (std::isfinite(bound)) j["bound_z"] = bound;
    if (!m.message.empty()) {
      // the sign test's hard bits alone, and the detection's message (those, else the informed
      // detector's soft values)
      const auto hard = cgal_wm::decode_message(std::vector<double>(d.extracted.begin(), d.extracted.end()),
                                                m.message.size(), key);
      j.update({{"message_read", d.message_valid && d.message == m.message},
                {"message_read_hard", hard.valid && hard.text == m.message},
                {"wrong_key_message_valid", w.message_valid}});
    }
    j.update({{"soup", soup},
              {"vertices", suspect.number_of_vertices()},
              {"correlation", d.correlation},
              {"p_value", d.p_value},
              {"sign_p_value", d.sign_p_value},
              {"informed_p_value", d.informed_p_value},
              {"informed_z", d.informed_z},
              {"surface_p_value", d.surface_p_value},
              {"surface_z", d.surface_z},
              {"detected", d.detected},
              {"bits", d.bits},
              {"erased", d.erased},
              {"ber", bit_error_rate(d.extracted, m.watermark)},
              {"wrong_key_p_value", w.p_value},
              {"wrong_key_detected", w.detected}});
  } catch (const std::exception& e) {
    j.update({{"error", e.what()}, {"detected", false}, {"correlation", 0.}, {"p_value", 1.}, {"ber", 0.5}});
  }
  j["seconds"] = bench::seconds_since(t0);
  return j;
}

// The unmarked original under `c`, tested with the record of `m`: never to be detected.
json run_unmarked(const Mesh& original, const Marked& m, const std::string& key, const robustness::Case& c,
                  std::uint64_t seed)
{
  json j{{"label", c.label}};
  try {
    bool soup = false;
    const auto d = m.detector->detect_copy(original, attacked_copy(original, c, seed, soup), key);
    j.update({{"p_value", d.p_value}, {"sign_p_value", d.sign_p_value}, {"detected", d.detected}});
  } catch (const std::exception& e) {
    j.update({{"error", e.what()}, {"detected", false}, {"p_value", 1.}});
  }
  return j;
}

json run_mesh(const std::string& path, const Options& opt, const std::vector<robustness::Case>& cases)
{
  Mesh original;
  cgal_wm::read_triangle_mesh(path, original);
  const std::string name = std::filesystem::path(path).stem().string();
  json out{{"mesh", name}, {"vertices", original.number_of_vertices()}, {"runs", json::array()}};
  for (std::size_t k = 0; k < opt.keys.size(); ++k) {
    const std::string& key = opt.keys[k];
    const std::uint64_t seed = 1 + k;
    for (const auto& protocol : opt.protocols) {
      std::cerr << "robustness_table: " << name << ", " << key << ", " << protocol << " protocol\n";
      const auto t0 = std::chrono::steady_clock::now();
      const Marked m = protocol == "paper"
                           ? embed(original, key, cgal_wm::Embedding_options(), opt.statistic, true, opt.message)
                           : embed_benchmark(original, key, opt.statistic, opt.budget, opt.bits, opt.message);
      json run{{"key", key}, {"protocol", protocol}, {"distortion", m.distortion}, {"attacks", json::array()}};
      for (const auto& c : cases) run["attacks"].push_back(run_case(original, m, key, c, seed));
      if (protocol == "paper" && opt.unmarked) {
        run["unmarked"] = json::array();
        for (const auto& c : cases) run["unmarked"].push_back(run_unmarked(original, m, key, c, seed));
      }
      run["seconds"] = bench::seconds_since(t0);
      out["runs"].push_back(run);
    }
  }
  return out;
}

bool parse_options(int argc, char** argv, Options& o)
{
  std::vector<std::string> positional;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--keys" && has_value) o.keys = split(argv[++i]);
    else if (a == "--protocols" && has_value) o.protocols = split(argv[++i]);
    else if (a == "--only" && has_value) o.only = split(argv[++i]);
    else if (a == "--out" && has_value) o.out = argv[++i];
    else if (a == "--expect" && has_value) o.expect = argv[++i];
    else if (a == "--write-expected" && has_value) o.write_expected = argv[++i];
    else if (a == "--report" && has_value) o.report = argv[++i];
    else if (a == "--no-unmarked") o.unmarked = false;
    else if (a == "--message" && has_value) {
      o.message = argv[++i];
      if (o.message.empty() || o.message.size() > 255) {
        std::cerr << "robustness_table: --message takes a text of 1 to 255 bytes\n" << usage_line;
        return false;
      }
    }
    else if (a == "--bits" && has_value) {
      if (!bench::parse_positive(argv[++i], o.bits)) {
        std::cerr << "robustness_table: --bits takes a positive integer\n" << usage_line;
        return false;
      }
    }
    else if (a == "--budget" && has_value) {
      if (!cgal_wm::internal::parse_real(argv[++i], o.budget) || !(o.budget > 0.)) {
        std::cerr << "robustness_table: --budget takes a positive number\n" << usage_line;
        return false;
      }
    }
    else if (a == "--statistic" && has_value) {
      try {
        o.statistic = cgal_wm::statistic_from_name(argv[++i]);
      } catch (const cgal_wm::Error& e) {
        std::cerr << e.what() << "\n" << usage_line;
        return false;
      }
    }
    else if (!bench::take_positional(argv[0], a, usage_line, positional)) return false;
  }
  for (const auto& p : o.protocols)
    if (p != "paper" && p != "benchmark") {
      std::cerr << "robustness_table: unknown protocol '" << p << "'\n" << usage_line;
      return false;
    }
  if (o.keys.empty() || o.protocols.empty()) {
    std::cerr << usage_line;
    return false;
  }
  o.meshes = positional;
  if (o.meshes.empty())
    for (const char* n : {"head", "elephant", "fandisk", "camel", "bunny00", "refined_elephant"})
      o.meshes.push_back(std::string(CGAL_WM_TEST_DATA_DIR) + "/" + n + ".off");
  return true;
}

} // namespace

int main(int argc, char** argv)
{
  Options opt;
  if (!parse_options(argc, argv, opt)) return 2;
  std::vector<robustness::Case> cases;
  for (const auto& c : robustness::with_calls<Mesh>(robustness::all_cases()))
    if (opt.only.empty() || std::find(opt.only.begin(), opt.only.end(), c.label) != opt.only.end()) cases.push_back(c);
  try {
    json all{{"keys", opt.keys},       {"protocols", opt.protocols},
             {"statistic", cgal_wm::statistic_name(opt.statistic)},
             {"benchmark_budget", opt.budget}, {"benchmark_bits", opt.bits}, {"message", opt.message},
             {"meshes", json::array()}};
    if (opt.report.empty()) {
      const auto t0 = std::chrono::steady_clock::now();
      for (const auto& path : opt.meshes) all["meshes"].push_back(run_mesh(path, opt, cases));
      all["seconds"] = bench::seconds_since(t0);
      std::ofstream(opt.out + ".json") << all.dump(1) << "\n";
    } else {
      std::ifstream is(opt.report);
      if (!is) throw cgal_wm::Io_error("cannot read '" + opt.report + "'");
      is >> all;
    }
    std::ofstream(opt.out + ".md") << robustness::markdown(all, cases);
    std::ofstream(opt.out + ".svg") << robustness::svg_plot(all, cases);
    if (!opt.write_expected.empty()) std::ofstream(opt.write_expected) << robustness::always_detected(all);
    const std::string failures = opt.expect.empty() ? std::string() : robustness::check_expected(all, opt.expect);
    std::cout << json{{"json", opt.out + ".json"}, {"markdown", opt.out + ".md"}, {"svg", opt.out + ".svg"},
                      {"seconds", all["seconds"]}, {"failures", failures}}
                     .dump()
              << std::endl;
    if (!failures.empty()) {
      std::cerr << failures;
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "robustness_table: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
