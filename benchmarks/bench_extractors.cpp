// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// bench_extractors MESH [--trials T] [--key K]
//
// The paper's sign extractor against the differential extractor (docs/algorithm.md §5) on one
// marked copy (default embedding, key K), under the attacks that move coarse vertices with
// their neighbours: uniform noise of 0.45% of the largest side (T seeds, default 5), 15
// damped relaxation sweeps, uniform Laplacian smoothing (lambda 0.5 x 15 and 0.1 x 10), and
// simplification to 1/8 (half-edge) and 1/2 (Lindstrom-Turk placement), the last two through
// registration and resampling. Prints one JSON object: per attack and extractor, the mean
// correlation and the fraction of copies detected at the default false-positive rate 1e-6.

#include "bench_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/io.h>
#include <cgal_wm/relaxation.h>
#include <cgal_wm/watermark.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <nlohmann/json.hpp>

#include <functional>
#include <iostream>
#include <string>
#include <vector>

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

namespace {

const char* const usage_line = "usage: bench_extractors MESH [--trials T] [--key K]\n";

struct Attack {
  std::string name;
  std::size_t runs; // seeds 1..runs
  std::function<Mesh(const Mesh&, std::uint64_t)> apply;
};

// The attacks, each a function of the copy and a seed.
std::vector<Attack> attacks_of(std::size_t trials)
{
  return {
      {"noise_0.45%", trials,
       [](const Mesh& m, std::uint64_t seed) {
         Mesh s = m;
         cgal_wm::add_uniform_noise(s, 0.0045, seed);
         return s;
       }},
      {"relaxation_15", 1,
       [](const Mesh& m, std::uint64_t) {
         Mesh s = m;
         cgal_wm::relax_mesh(s, CGAL::parameters::number_of_iterations(15));
         return s;
       }},
      {"laplacian_0.5x15", 1,
       [](const Mesh& m, std::uint64_t) {
         Mesh s = m;
         cgal_wm::laplacian_smooth(s, 0.5, 15);
         return s;
       }},
      {"laplacian_0.1x10", 1,
       [](const Mesh& m, std::uint64_t) {
         Mesh s = m;
         cgal_wm::laplacian_smooth(s, 0.1, 10);
         return s;
       }},
      {"simplify_1/8_half_edge", 1,
       [](const Mesh& m, std::uint64_t) {
         Mesh s = m;
         cgal_wm::simplify(s, 0.125);
         s.collect_garbage();
         return s;
       }},
      {"simplify_1/2_lindstrom_turk", 1,
       [](const Mesh& m, std::uint64_t) {
         Mesh s = m;
         cgal_wm::simplify(s, 0.5, cgal_wm::Simplification_placement::lindstrom_turk);
         s.collect_garbage();
         return s;
       }},
  };
}

} // namespace

int main(int argc, char** argv)
{
  std::size_t trials = 5;
  std::string key = "bench-extractors";
  bench::Command_line cl("bench_extractors", usage_line);
  cl.integer("--trials", trials, 1, 999999999, "  --trials T  noise trials, seeds 1..T (default 5)\n")
      .text("--key", key, "  --key K     embedding key (default bench-extractors)\n");
  return cl.run(argc, argv, [&](const std::vector<std::string>& positional) {
    const auto t0 = std::chrono::steady_clock::now();
    Mesh original;
    cgal_wm::read_triangle_mesh(positional[0], original);
    const cgal_wm::Watermark_embedder<K> embedder(original);
    const auto marked = embedder.embed(key);
    Mesh copy = original;
    cgal_wm::set_positions(copy, marked.positions);
    cgal_wm::Watermark_detector<K> detector(embedder, marked.record);

    const std::vector<Attack> attacks = attacks_of(trials);

    nlohmann::json out;
    out["mesh"] = positional[0];
    out["vertices"] = original.number_of_vertices();
    out["bits"] = marked.record.bits;
    out["level"] = marked.record.level;
    out["rms"] = marked.record.rms;
    out["key"] = key;
    for (const auto& attack : attacks) {
      std::vector<Mesh> copies;
      for (std::size_t seed = 1; seed <= attack.runs; ++seed) copies.push_back(attack.apply(copy, seed));
      for (const char* extractor : {"sign", "differential"}) {
        detector.set_extractor(cgal_wm::extractor_from_name(extractor));
        double sum = 0.;
        std::size_t detected = 0;
        for (const auto& s : copies) {
          const auto d = detector.detect_copy(original, s, key);
          sum += d.correlation;
          detected += d.detected;
        }
        out["attacks"][attack.name][extractor] = {{"mean_correlation", sum / double(copies.size())},
                                                  {"detected_fraction", double(detected) / double(copies.size())},
                                                  {"runs", copies.size()}};
      }
    }
    out["seconds"] = bench::seconds_since(t0);
    std::cout << out.dump() << std::endl;
  });
}
