// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// The robustness table's measures and reports: one-sided surface distances, the markdown
// tables, the SVG plot and the regression expectations, all computed from the run's JSON.
#ifndef CGAL_WM_ROBUSTNESS_REPORT_H
#define CGAL_WM_ROBUSTNESS_REPORT_H

#include "robustness_cases.h"

#include <cgal_wm/metrics.h>

#include <CGAL/Polygon_mesh_processing/distance.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace robustness {

using json = nlohmann::json;

inline std::string fmt(double x, int digits = 3)
{
  if (std::isnan(x)) return "";
  std::ostringstream os;
  os << std::setprecision(digits) << x;
  return os.str();
}

// Statistics of one case over every run of one protocol (and optionally one mesh).
struct Summary {
  double sum_corr = 0., min_corr = 1., worst_p = 0., sum_ber = 0.;
  int n = 0, detected = 0;
  // runs carrying a text, and those that read it back from hard bits / in the detection
  int messages = 0, messages_hard = 0, messages_read = 0;
  // informed z over all runs; the matched-filter bound and z / bound over the runs with one
  double sum_z = 0., sum_bound = 0., sum_share = 0.;
  int bounded = 0;
};

inline std::map<std::string, Summary> summarise(const json& all, const std::string& protocol, const std::string& mesh = "")
{
  std::map<std::string, Summary> s;
  for (const auto& m : all["meshes"]) {
    if (!mesh.empty() && m["mesh"] != mesh) continue;
    for (const auto& run : m["runs"]) {
      if (run["protocol"] != protocol) continue;
      for (const auto& a : run["attacks"]) {
        auto& x = s[a["label"].get<std::string>()];
        const double c = a["correlation"].get<double>();
        x.sum_corr += c;
        x.min_corr = std::min(x.min_corr, c);
        x.worst_p = std::max(x.worst_p, a["p_value"].get<double>());
        x.sum_ber += a["ber"].get<double>();
        ++x.n;
        x.detected += a["detected"].get<bool>() ? 1 : 0;
        if (a.contains("message_read")) {
          ++x.messages;
          x.messages_read += a["message_read"].get<bool>() ? 1 : 0;
          x.messages_hard += a.value("message_read_hard", false) ? 1 : 0;
        }
        const double z = a.value("informed_z", 0.);
        x.sum_z += z;
        if (a.contains("bound_z")) {
          // a weighted sum of n signs has z <= sqrt(n): the share is of the lesser of the two
          const double b = a["bound_z"].get<double>();
          const double reach = std::min(b, std::sqrt(a.value("bits", 0.)));
          x.sum_bound += b;
          x.sum_share += reach > 0. ? z / reach : 0.;
          ++x.bounded;
        }
      }
    }
  }
  return s;
}

inline std::string mesh_list(const json& all)
{
  std::string s;
  for (const auto& m : all["meshes"])
    s += (s.empty() ? "" : ", ") + m["mesh"].get<std::string>() + " (" + std::to_string(m["vertices"].get<int>()) + ")";
  return s;
}

inline void attack_table(std::ostream& os, const json& all, const std::vector<Case>& cases)
{
  const auto paper = summarise(all, "paper"), bench = summarise(all, "benchmark");
  bool bench_messages = false; // a message column for the benchmark protocol only when it carried texts
  for (const auto& [label, b] : bench) bench_messages = bench_messages || b.messages > 0;
  os << "| attack | registry call | paper: mean corr | min corr | detected | worst p | message: hard | soft | paper's Table 1 | "
        "benchmark: BER | detected | "
     << (bench_messages ? "message | " : "") << "Cho BER | Wang BER |\n|---|---|---|---|---|---|---|---|---|---|---|"
     << (bench_messages ? "---|" : "") << "---|---|\n";
  for (const auto& c : cases) {
    os << "| " << c.label << " | `" << c.call << "` | ";
    if (paper.count(c.label)) {
      const auto& p = paper.at(c.label);
      os << fmt(p.sum_corr / p.n) << " | " << fmt(p.min_corr) << " | " << p.detected << "/" << p.n << " | "
         << fmt(p.worst_p, 2) << " | ";
      if (p.messages > 0) os << p.messages_hard << "/" << p.messages << " | " << p.messages_read << "/" << p.messages;
      else os << " | ";
      os << " | ";
    } else {
      os << " | | | | | | ";
    }
    os << fmt(c.paper_correlation, 4) << " | ";
    if (bench.count(c.label)) {
      const auto& b = bench.at(c.label);
      os << fmt(b.sum_ber / b.n, 2) << " | " << b.detected << "/" << b.n << " | ";
      if (bench_messages) os << b.messages_read << "/" << b.messages << " | ";
    } else {
      os << (bench_messages ? " | | | " : " | | ");
    }
    os << fmt(c.cho_ber, 2) << " | " << fmt(c.wang_ber, 2) << " |\n";
  }
  const std::string text = all.value("message", std::string());
  if (text.empty())
    os << "\nMessage: the paper protocol's copies carry the longest text their bits hold (10 bytes in 250 bits; the "
          "distortion table gives each copy's bits); ";
  else
    os << "\nMessage: every copy carries the " << text.size() << "-byte text \"" << text
       << "\" (the distortion table gives each copy's level, threshold and bits); ";
  os << "\"hard\" counts the copies whose text the Viterbi decoder reads from the sign test's bits (±1, 0 for an "
        "erasure), \"soft\" "
     << (bench_messages ? "(and the benchmark's \"message\") " : "")
     << "those whose text the detection reads (those bits, else the informed detector's weighted values).\n";
}

// Achieved informed z against the matched-filter bound of the measured attack (file comment
// of robustness_table.cpp), mean over the runs of each protocol.
inline void bound_table(std::ostream& os, const json& all, const std::vector<Case>& cases)
{
  const auto paper = summarise(all, "paper"), bench = summarise(all, "benchmark");
  os << "\nAgainst the matched-filter bound: the informed detector's z (T / |y|) and the z-score a detector "
        "knowing the mark's displacement field exactly would reach if the measured attack residual were white "
        "noise (mean over runs). A weighted sum of n signs cannot pass z = sqrt(n) (15.8 for 250 bits, 8 for 64), so "
        "share = mean of z / min(bound, sqrt(n)), n the bits not erased. Above 1 means the filter fit recovers what a "
        "white-noise model of the attack counts as lost; no bound where the attack left no residual. ‡: the attack "
        "adds another owner's mark (the combined chain too), a signal in the band of ours and at the paper's strength, "
        "not white noise: there the bound overstates what any detector can reach.\n\n"
        "| attack | paper: z | bound | share | benchmark: z | bound | share |\n|---|---|---|---|---|---|---|\n";
  auto cells = [&](const std::map<std::string, Summary>& s, const std::string& label) {
    if (!s.count(label)) return std::string(" | | |");
    const auto& x = s.at(label);
    std::string c = " " + fmt(x.sum_z / x.n, 3) + " |";
    if (x.bounded > 0) c += " " + fmt(x.sum_bound / x.bounded, 3) + " | " + fmt(x.sum_share / x.bounded, 2) + " |";
    else c += " | |";
    return c;
  };
  for (const auto& c : cases)
    os << "| " << c.label << (adds_another_mark(c) ? " ‡" : "") << " |" << cells(paper, c.label) << cells(bench, c.label)
       << "\n";
}

inline void per_mesh_table(std::ostream& os, const json& all, const std::vector<Case>& cases)
{
  os << "\nPaper protocol per mesh: detected / runs (mean correlation).\n\n| attack |";
  std::vector<std::map<std::string, Summary>> per;
  for (const auto& m : all["meshes"]) {
    os << " " << m["mesh"].get<std::string>() << " |";
    per.push_back(summarise(all, "paper", m["mesh"].get<std::string>()));
  }
  os << "\n|---|";
  for (std::size_t i = 0; i < per.size(); ++i) os << "---|";
  os << "\n";
  for (const auto& c : cases) {
    os << "| " << c.label << " |";
    for (const auto& s : per)
      if (s.count(c.label)) os << " " << s.at(c.label).detected << "/" << s.at(c.label).n << " (" << fmt(s.at(c.label).sum_corr / s.at(c.label).n, 2) << ") |";
      else os << " |";
    os << "\n";
  }
}

// The distortion budget of an embedding: a surface RMS, a vertex RMS, or the paper's alpha.
inline std::string budget_of(const json& d)
{
  if (d.value("target_surface_rms", 0.) > 0.) return "surface " + fmt(d["target_surface_rms"].get<double>());
  if (d.value("target_rms", 0.) > 0.) return "vertex " + fmt(d["target_rms"].get<double>());
  return "alpha";
}

inline void false_positive_and_distortion(std::ostream& os, const json& all)
{
  int unmarked = 0, unmarked_hits = 0, wrong = 0, wrong_hits = 0, wrong_messages = 0, wrong_message_hits = 0;
  double min_unmarked = 1., min_wrong = 1.;
  os << "\nEmbedding distortion (relative to the diagonal; surface RMS and Hausdorff distances each way).\n\n"
        "| mesh | key | protocol | bits | level | T | budget | surface RMS o→m | m→o | Hausdorff o→m | m→o | "
        "vertex RMS | vertex max |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : all["meshes"])
    for (const auto& run : m["runs"]) {
      const auto& d = run["distortion"];
      os << "| " << m["mesh"].get<std::string>() << " | " << run["key"].get<std::string>() << " | "
         << run["protocol"].get<std::string>() << " | " << d["bits"] << " | " << d.value("level", 0) << " | "
         << (d.contains("threshold") ? fmt(d["threshold"].get<double>(), 2) : std::string()) << " | "
         << budget_of(d)
         << " | " << fmt(d["surface_rms_original_to_marked"].get<double>()) << " | "
         << fmt(d["surface_rms_marked_to_original"].get<double>()) << " | "
         << fmt(d["hausdorff_original_to_marked"].get<double>()) << " | "
         << fmt(d["hausdorff_marked_to_original"].get<double>()) << " | " << fmt(d["vertex_rms"].get<double>()) << " | "
         << fmt(d["vertex_max"].get<double>()) << " |\n";
      for (const auto& a : run["attacks"])
        if (a.contains("wrong_key_p_value")) {
          ++wrong;
          wrong_hits += a["wrong_key_detected"].get<bool>();
          min_wrong = std::min(min_wrong, a["wrong_key_p_value"].get<double>());
          if (a.contains("wrong_key_message_valid")) {
            ++wrong_messages;
            wrong_message_hits += a["wrong_key_message_valid"].get<bool>();
          }
        }
      if (run.contains("unmarked"))
        for (const auto& a : run["unmarked"]) {
          ++unmarked;
          unmarked_hits += a["detected"].get<bool>();
          min_unmarked = std::min(min_unmarked, a["p_value"].get<double>());
        }
    }
  os << "\nFalse positives at p <= 1e-6: unmarked originals under every attack (paper records) " << unmarked_hits << " of "
     << unmarked << " detected, smallest p " << fmt(min_unmarked, 2) << "; marked copies with a wrong key " << wrong_hits
     << " of " << wrong << " detected, smallest p " << fmt(min_wrong, 2) << "; a message decoded (CRC passed) with a wrong key "
     << wrong_message_hits << " of " << wrong_messages << ".\n";
}

inline std::string markdown(const json& all, const std::vector<Case>& cases)
{
  std::ostringstream os;
  os << "Meshes (vertices): " << mesh_list(all) << "; keys: " << all["keys"].size() << "; statistic: "
     << all.value("statistic", std::string("sign")) << "; benchmark budget "
     << fmt(all.value("benchmark_budget", 2e-4), 2) << " of the diagonal, " << all.value("benchmark_bits", 64)
     << " bits; total "
     << fmt(all["seconds"].get<double>() / 60., 3) << " min.\n\n";
  attack_table(os, all, cases);
  bound_table(os, all, cases);
  per_mesh_table(os, all, cases);
  false_positive_and_distortion(os, all);
  return os.str();
}

// Mean paper-protocol correlation against attack strength, one panel per family with at
// least two strengths, one line per mesh.
std::string svg_plot(const json& all, const std::vector<Case>& cases);

// "MESH LABEL" for every paper-protocol attack detected in every run of the mesh.
inline std::string always_detected(const json& all)
{
  std::ostringstream os;
  for (const auto& m : all["meshes"])
    for (const auto& [label, s] : summarise(all, "paper", m["mesh"].get<std::string>()))
      if (s.n > 0 && s.detected == s.n) os << m["mesh"].get<std::string>() << " " << label << "\n";
  return os.str();
}

// Lines of failures: expected detections lost (for meshes of this run) and false positives.
inline std::string check_expected(const json& all, const std::string& path)
{
  std::ifstream is(path);
  if (!is) return "cannot read the expectations '" + path + "'\n";
  std::set<std::string> run_meshes;
  for (const auto& m : all["meshes"]) run_meshes.insert(m["mesh"].get<std::string>());
  std::string out;
  for (std::string mesh, label; is >> mesh >> label;) {
    if (!run_meshes.count(mesh)) continue;
    const auto s = summarise(all, "paper", mesh);
    if (s.count(label) && s.at(label).detected < s.at(label).n)
      out += "lost: " + mesh + " " + label + " (" + std::to_string(s.at(label).detected) + "/" +
             std::to_string(s.at(label).n) + " detected)\n";
  }
  for (const auto& m : all["meshes"])
    for (const auto& run : m["runs"]) {
      for (const auto& a : run["attacks"])
        if (a.value("wrong_key_detected", false)) out += "false positive (wrong key): " + m["mesh"].get<std::string>() + " " + a["label"].get<std::string>() + "\n";
      if (run.contains("unmarked"))
        for (const auto& a : run["unmarked"])
          if (a["detected"].get<bool>()) out += "false positive (unmarked): " + m["mesh"].get<std::string>() + " " + a["label"].get<std::string>() + "\n";
    }
  return out;
}

inline std::string svg_plot(const json& all, const std::vector<Case>& cases)
{
  std::vector<std::string> families;
  std::map<std::string, std::vector<const Case*>> members;
  for (const auto& c : cases) {
    if (members[c.family].empty()) families.push_back(c.family);
    members[c.family].push_back(&c);
  }
  families.erase(std::remove_if(families.begin(), families.end(), [&](const std::string& f) { return members[f].size() < 2; }),
                 families.end());
  const int W = 260, H = 200, cols = 4, rows = int((families.size() + cols - 1) / cols);
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  std::ostringstream os;
  os << "<svg xmlns='http://www.w3.org/2000/svg' width='" << cols * W << "' height='" << rows * H + 30
     << "' font-family='sans-serif' font-size='10'>\n";
  int mi = 0;
  for (const auto& m : all["meshes"]) {
    os << "<text x='" << 10 + 110 * mi << "' y='" << rows * H + 20 << "' fill='" << colours[mi % 6] << "'>"
       << m["mesh"].get<std::string>() << "</text>\n";
    ++mi;
  }
  for (std::size_t f = 0; f < families.size(); ++f) {
    const int x0 = int(f % cols) * W + 35, y0 = int(f / cols) * H + 20, w = W - 50, h = H - 60;
    const auto& mem = members[families[f]];
    double lo = mem.front()->strength, hi = lo;
    for (auto* c : mem) lo = std::min(lo, c->strength), hi = std::max(hi, c->strength);
    if (hi == lo) hi = lo + 1.;
    auto X = [&](double s) { return x0 + (s - lo) / (hi - lo) * w; };
    auto Y = [&](double c) { return y0 + h - std::clamp(c, -0.2, 1.) / 1.2 * h - 0.2 / 1.2 * h; };
    os << "<text x='" << x0 << "' y='" << y0 - 6 << "' font-weight='bold'>" << families[f] << "</text>\n"
       << "<rect x='" << x0 << "' y='" << y0 << "' width='" << w << "' height='" << h << "' fill='none' stroke='#999'/>\n";
    for (double c : {0., 0.5, 1.})
      os << "<text x='" << x0 - 22 << "' y='" << Y(c) + 3 << "'>" << c << "</text><line x1='" << x0 << "' x2='" << x0 + w
         << "' y1='" << Y(c) << "' y2='" << Y(c) << "' stroke='#eee'/>\n";
    for (auto* c : mem)
      os << "<text x='" << X(c->strength) - 8 << "' y='" << y0 + h + 12 << "'>" << fmt(c->strength, 3) << "</text>\n";
    mi = 0;
    for (const auto& m : all["meshes"]) {
      const auto s = summarise(all, "paper", m["mesh"].get<std::string>());
      os << "<polyline fill='none' stroke='" << colours[mi++ % 6] << "' points='";
      for (auto* c : mem)
        if (s.count(c->label)) os << X(c->strength) << "," << Y(s.at(c->label).sum_corr / s.at(c->label).n) << " ";
      os << "'/>\n";
    }
  }
  os << "<text x='10' y='12'>mean correlation (paper protocol) against attack strength</text>\n</svg>\n";
  return os.str();
}

} // namespace robustness

#endif
