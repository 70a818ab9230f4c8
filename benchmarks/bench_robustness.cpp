// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// bench_robustness MESH [--bits N] [--trials T] [--key K]
//
// Open loop (the paper's embedding) against closed loop at equal distortion: both embed N
// bits (default 250) with key K and the default strength, and the closed loop spends exactly
// the RMS displacement of the open-loop embedding. Each marked copy is then attacked with
// uniform noise of amplitude 0.45% of the largest bounding-box side (T trials, seeds 1..T,
// default 5) and, once, with 15 relaxation steps (deterministic), and tested with the right
// key in the original's connectivity. Prints one JSON object.

#include "bench_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/io.h>
#include <cgal_wm/relaxation.h>
#include <cgal_wm/watermark.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

namespace {

constexpr double noise_amplitude = 0.0045;
constexpr unsigned relaxation_steps = 15;
const char* const usage_line = "usage: bench_robustness MESH [--bits N] [--trials T] [--key K]\n";

// Embeds with `options`, then attacks and tests the marked copy.
nlohmann::json run_loop(const Mesh& original, const cgal_wm::Embedding_options& options, const std::string& key,
                        std::size_t trials, std::size_t& bits_out, std::size_t& level_out)
{
  const cgal_wm::Watermark_embedder<K> embedder(original, options);
  const auto result = embedder.embed(key);
  bits_out = result.record.bits;
  level_out = result.record.level;
  const cgal_wm::Watermark_detector<K> detector(original, result.record);

  Mesh marked = original;
  cgal_wm::set_positions(marked, result.positions);

  nlohmann::json out;
  out["rms"] = result.record.rms;
  out["max"] = result.record.max;
  out["unattacked"] = detector.detect(marked, key).correlation;

  double sum = 0., lowest = std::numeric_limits<double>::infinity();
  std::size_t detected = 0;
  for (std::size_t seed = 1; seed <= trials; ++seed) {
    Mesh noisy = marked;
    cgal_wm::add_uniform_noise(noisy, noise_amplitude, std::uint64_t(seed));
    const auto d = detector.detect(noisy, key);
    sum += d.correlation;
    lowest = std::min(lowest, d.correlation);
    detected += d.detected;
  }
  out["noise_0.45%"] = {{"mean_correlation", sum / double(trials)},
                        {"min_correlation", lowest},
                        {"detected_fraction", double(detected) / double(trials)}};

  Mesh relaxed = marked;
  cgal_wm::relax_mesh(relaxed, CGAL::parameters::number_of_iterations(relaxation_steps));
  const auto r = detector.detect(relaxed, key);
  // How far the filter moved the copy (RMS / diagonal), to tell a smoothing from a blow-up.
  const auto before = cgal_wm::get_positions(marked), after = cgal_wm::get_positions(relaxed);
  double s = 0.;
  for (std::size_t i = 0; i < before.size(); ++i) s += CGAL::squared_distance(before[i], after[i]);
  const double moved = std::sqrt(s / double(before.size())) / result.record.diagonal;
  out["relaxation_15"] = {{"correlation", r.correlation}, {"detected", r.detected}, {"rms_change", moved}};
  return out;
}

} // namespace

int main(int argc, char** argv)
{
  std::size_t bits = cgal_wm::Embedding_options().bits, trials = 5;
  std::string key = "bench-robustness";
  bench::Command_line cl("bench_robustness", usage_line);
  cl.integer("--bits", bits, 1, 999999999, "  --bits N    watermark bits to embed (default 250)\n")
      .integer("--trials", trials, 1, 999999999, "  --trials T  noise trials, seeds 1..T (default 5)\n")
      .text("--key", key, "  --key K     embedding key (default bench-robustness)\n");
  return cl.run(argc, argv, [&](const std::vector<std::string>& positional) {
    const auto t0 = std::chrono::steady_clock::now();
    Mesh mesh;
    cgal_wm::read_triangle_mesh(positional[0], mesh);

    cgal_wm::Embedding_options open_options, closed_options;
    open_options.bits = closed_options.bits = bits;
    open_options.closed_loop = false;
    closed_options.closed_loop = true;

    std::size_t open_bits = 0, closed_bits = 0, open_level = 0, closed_level = 0;
    nlohmann::json out;
    out["mesh"] = positional[0];
    out["vertices"] = mesh.number_of_vertices();
    out["open"] = run_loop(mesh, open_options, key, trials, open_bits, open_level);
    out["closed"] = run_loop(mesh, closed_options, key, trials, closed_bits, closed_level);
    // Both loops choose the level and the marked vertices the same way, so they carry the
    // same bits; report a disagreement rather than hide it.
    out["bits"] = closed_bits;
    if (open_bits != closed_bits || open_level != closed_level) {
      out["open_bits"] = open_bits;
      out["open_level"] = open_level;
    }
    out["requested_bits"] = bits;
    out["level"] = closed_level;
    out["trials"] = trials;
    out["key"] = key;
    const double open_rms = out["open"]["rms"], closed_rms = out["closed"]["rms"];
    out["rms_relative_difference"] = open_rms > 0. ? (closed_rms - open_rms) / open_rms : 0.;
    out["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << out.dump() << std::endl;
  });
}
