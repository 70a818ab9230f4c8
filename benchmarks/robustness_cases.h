// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// The attacks of the robustness table: every registered attack at the strengths of the paper's
// Table 1, of Wang et al.'s benchmark (SMI 2010) and of common pipelines, with the published
// figures shown beside ours.
#ifndef CGAL_WM_ROBUSTNESS_CASES_H
#define CGAL_WM_ROBUSTNESS_CASES_H

#include <cgal_wm/attacks/registry.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace robustness {

constexpr double none = std::numeric_limits<double>::quiet_NaN();

struct Case {
  std::string group;  // paper, benchmark, pipeline
  std::string family; // one curve of the plot
  std::string label;  // unique, no spaces
  std::string attack; // registry name
  cgal_wm::Attack_arguments args;
  double strength = 0.; // x of the plot
  double paper_correlation = none;
  double cho_ber = none, wang_ber = none; // benchmark results page, Venus, geometric protocol
  std::string call = {};                  // the `cgal_wm attack` arguments, filled by with_calls()
};

// True for the attacks that add another owner's watermark: their residual is a mark, not noise.
inline bool adds_another_mark(const Case& c) { return c.attack == "second-mark" || c.attack == "combined"; }

inline std::vector<Case> all_cases()
{
  std::vector<Case> c;
  auto add = [&](Case k) { c.push_back(std::move(k)); };
  // The paper's Table 1 (head model, 250 bits; the crop figure is the mean of its five crops).
  add({"paper", "reorder", "reorder", "reorder", {}, 0., 0.7856});
  add({"paper", "noise (largest side)", "noise-0.45%", "noise", {{"amplitude", 0.0045}}, 0.45, 0.5184});
  add({"paper", "second mark", "second-mark-A", "second-mark", {{"bits", 350}, {"strength", 0.04}, {"level", 0.0625}},
       1., 0.7504});
  add({"paper", "second mark", "second-mark-B", "second-mark", {}, 2., 0.5600});
  add({"paper", "simplification", "simplify-A-1/8", "simplify", {{"keep", 0.125}}, 0.125, 0.6656});
  add({"paper", "simplification", "simplify-B-LT-23%", "simplify-lt", {{"keep", 0.23}}, 0.23, 0.5600});
  add({"paper", "multiresolution", "mr-filtering", "multires", {{"factor", 0.}}, 0., 0.6464});
  add({"paper", "multiresolution", "mr-enhancement", "multires", {{"factor", 2.}}, 2., 0.6258});
  add({"paper", "single resolution", "sr-filtering-15", "relax", {{"steps", 15}, {"factor", 0.}}, 0., 0.6752});
  add({"paper", "single resolution", "sr-enhancement-15", "relax", {{"steps", 15}, {"factor", 2.}}, 2., 0.7264});
  const char* sides[] = {"x-", "x+", "y-", "y+", "z-", "z+"};
  for (int s = 0; s < 6; ++s)
    add({"paper", "crop quarter", std::string("crop-") + sides[s], "crop", {{"side", s}, {"fraction", 0.25}}, double(s),
         0.6512});
  add({"paper", "similarity", "similarity", "similarity", {}, 0., 0.7792});
  add({"paper", "combined", "combined", "combined", {}, 0., 0.4256});
  // Wang, Lavoue, Denis, Baskurt: parameters and the published BERs of two blind schemes.
  const double na[] = {0.0005, 0.001, 0.003, 0.005}, nc[] = {0, .01, .10, .24}, nw[] = {.02, .15, .29, .40};
  for (int i = 0; i < 4; ++i)
    add({"benchmark", "benchmark noise", "bnoise-" + std::to_string(int(na[i] * 1e4 + 0.5)) + "e-4", "centroid-noise",
         {{"amplitude", na[i]}}, na[i] * 100., none, nc[i], nw[i]});
  const int si[] = {5, 10, 30, 50};
  const double sc[] = {.06, .16, .34, .42}, sw[] = {.06, .18, .39, .51};
  for (int i = 0; i < 4; ++i)
    add({"benchmark", "laplacian 0.03", "smooth-0.03x" + std::to_string(si[i]), "laplacian",
         {{"lambda", 0.03}, {"iterations", si[i]}}, double(si[i]), none, sc[i], sw[i]});
  const double qc[] = {0, .02, .06, .18, .41}, qw[] = {.01, .17, .27, .39, .53};
  for (int b = 11; b >= 7; --b)
    add({"benchmark", "quantization", "quantize-" + std::to_string(b), "quantize", {{"bits", b}}, double(b), none,
         qc[11 - b], qw[11 - b]});
  const char* schemes[] = {"midpoint", "sqrt3", "loop"};
  const double dc[] = {.02, .09, .09}, dw[] = {0, .01, .01};
  for (int s = 0; s < 3; ++s)
    add({"benchmark", "subdivision", std::string("subdivide-") + schemes[s], "subdivide", {{"scheme", s}}, double(s),
         none, dc[s], dw[s]});
  for (int r = 10; r <= 90; r += 20)
    add({"benchmark", "Lindstrom-Turk", "lt-remove-" + std::to_string(r) + "%", "simplify-lt",
         {{"keep", 1. - r / 100.}}, double(r)});
  // Pipelines.
  add({"pipeline", "taubin", "taubin-10", "taubin", {{"steps", 10}}, 10.});
  add({"pipeline", "taubin", "taubin-30", "taubin", {{"steps", 30}}, 30.});
  add({"pipeline", "cotangent", "cotangent-0.9x3", "cotangent", {{"lambda", 0.9}, {"iterations", 3}}, 3.});
  add({"pipeline", "laplacian 0.5", "smooth-0.5x15", "laplacian", {{"lambda", 0.5}, {"iterations", 15}}, 15.});
  add({"pipeline", "remeshing", "remesh-mean-edge", "remesh", {}, 1.});
  add({"pipeline", "clustering", "cluster-1%", "cluster", {{"cell", 0.01}}, 1.});
  for (int f = 10; f <= 50; f += 10)
    add({"pipeline", "crop y+", "crop-y+-" + std::to_string(f) + "%", "crop", {{"side", 3}, {"fraction", f / 100.}},
         double(f)});
  add({"pipeline", "crop ball", "crop-ball-25%", "crop-ball", {{"fraction", 0.25}}, 25.});
  add({"pipeline", "gaussian noise", "gauss-0.1%", "gaussian-noise", {{"sigma", 0.001}}, 0.1});
  add({"pipeline", "conversion", "convert-obj", "convert", {{"format", 0}}, 0.});
  add({"pipeline", "conversion", "convert-ply", "convert", {{"format", 1}}, 1.});
  add({"pipeline", "conversion", "convert-stl", "convert", {{"format", 2}}, 2.});
  return c;
}

// `cases` with `call` set: the registry name and the arguments as the command takes them.
template <typename Mesh>
std::vector<Case> with_calls(std::vector<Case> cases)
{
  for (auto& c : cases) {
    const auto& attack = cgal_wm::find_attack<Mesh>(c.attack);
    c.call = c.attack;
    for (const auto& p : attack.parameters) {
      const auto it = c.args.find(p.name);
      if (it == c.args.end()) continue;
      std::ostringstream v;
      if (p.choices.empty()) v << it->second;
      else v << p.choices[std::size_t(it->second)];
      c.call += " --" + p.name + " " + v.str();
    }
  }
  return cases;
}

} // namespace robustness

#endif
