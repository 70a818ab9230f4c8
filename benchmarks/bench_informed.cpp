// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// bench_informed MESH [--keys K] [--rms R] [--message TEXT]
//
// The sign test beside the informed detector (docs/algorithm.md §10) on same-connectivity
// attacks of copies marked at a vertex-RMS budget R of the diagonal (default 1e-4), keys
// "key 0" .. "key K-1" (default 2), each carrying TEXT (default "ACME") when it fits, else
// random bits. Attacks: uniform noise of 0.45% of the largest side and of 0.5% of the mean
// centroid distance, uniform Laplacian 0.03 x 50 and 0.5 x 15, Taubin 0.5/-0.53 x 10 and x 30,
// 15 relaxation sweeps (in the filter family only roughly: relax_mesh() recomputes its weights
// every sweep), 8- and 7-bit quantization.
// Prints one JSON object: per key and attack the sign test's correlation and p-value, the
// informed T, z = T / sqrt(sum y^2), p-value and chosen filter, whether each read the message,
// the informed z, p and message with the decorrelating weights (`adapt_to_noise` off),
// and the matched-filter bound z_bound = |D| / sigma (D the mark's fine displacement, sigma the
// per-coordinate RMS of the attack's change to the marked copy).

#include "bench_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/informed_detection.h>
#include <cgal_wm/io.h>
#include <cgal_wm/relaxation.h>
#include <cgal_wm/watermark.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/centroid.h>

#include <nlohmann/json.hpp>

#include <functional>
#include <iostream>
#include <string>
#include <vector>

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Positions = std::vector<Point>;

namespace {

const char* const usage_line = "usage: bench_informed MESH [--keys K] [--rms R] [--message TEXT]\n";

Positions positions_of(const Mesh& m)
{
  const auto p = cgal_wm::get_positions(m);
  return Positions(p.begin(), p.end());
}

// Every coordinate rounded to one of 2^bits levels across the bounding box's extent.
Positions quantized(const Positions& p, int bits)
{
  CGAL::Bbox_3 b;
  for (const auto& q : p) b += q.bbox();
  const double levels = std::exp2(bits) - 1.;
  auto r = [&](double v, double lo, double hi) { return lo + std::round((v - lo) / (hi - lo) * levels) / levels * (hi - lo); };
  Positions out;
  for (const auto& q : p)
    out.emplace_back(r(q.x(), b.xmin(), b.xmax()), r(q.y(), b.ymin(), b.ymax()), r(q.z(), b.zmin(), b.zmax()));
  return out;
}

double sum_squared_distance(const Positions& a, const Positions& b)
{
  double s = 0.;
  for (std::size_t i = 0; i < a.size(); ++i) s += CGAL::squared_distance(a[i], b[i]);
  return s;
}

// Cosine between the mark's true fine displacement and the detector's linear model of it,
// sum_k w_k a_k B_k.
double model_cosine(const cgal_wm::Informed_reference<K>& ref, const cgal_wm::Embedding_result<K>& marked,
                    const Positions& o, const std::string& key)
{
  const auto& rec = marked.record;
  const auto w = cgal_wm::internal::informed_reference_bits(rec, key);
  std::vector<double> model(3 * o.size(), 0.);
  for (std::size_t i = 0, k = 0; i < rec.marked.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      double delta = 0.;
      for (std::size_t j = 0, kj = 0; j < rec.marked.size(); kj += rec.marked[j].bits, ++j)
        if (unsigned(c) < rec.marked[j].bits)
          delta += ref.goal_to_offset()(Eigen::Index(i), Eigen::Index(j)) * rec.marked[j].min_edge * w[kj + unsigned(c)];
      const std::size_t M = rec.marked.size();
      for (std::size_t v = 0; v < o.size(); ++v) model[3 * v + unsigned(c)] += delta * ref.responses()[v * M + i];
      (void)k;
    }
  double dot = 0., a = 0., b = 0.;
  for (std::size_t v = 0; v < o.size(); ++v)
    for (int c = 0; c < 3; ++c) {
      const double d = marked.positions[v][c] - o[v][c];
      dot += d * model[3 * v + unsigned(c)];
      a += d * d;
      b += model[3 * v + unsigned(c)] * model[3 * v + unsigned(c)];
    }
  return dot / std::sqrt(a * b);
}

using Attack = std::pair<std::string, std::function<Positions(const Positions&)>>;

std::vector<Attack> attacks(const Mesh& original, const cgal_wm::Informed_reference<K>& ref, double largest_side)
{
  const auto o = positions_of(original);
  Point c = CGAL::centroid(o.begin(), o.end());
  double mean_centroid = 0.;
  for (const auto& p : o) mean_centroid += std::sqrt(CGAL::squared_distance(p, c)) / double(o.size());
  auto on_mesh = [original](std::function<void(Mesh&)> f) {
    return [original, f](const Positions& p) {
      Mesh m = original;
      cgal_wm::set_positions(m, p);
      f(m);
      return positions_of(m);
    };
  };
  auto family = [&ref](cgal_wm::Linear_filter f) {
    return [&ref, f](const Positions& p) {
      std::vector<double> x;
      for (const auto& q : p) x.insert(x.end(), {q.x(), q.y(), q.z()});
      cgal_wm::internal::apply_linear_filter(ref.adjacency(), f, x, 3);
      Positions out;
      for (std::size_t i = 0; i < p.size(); ++i) out.emplace_back(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
      return out;
    };
  };
  const double centroid_amplitude = 0.005 * mean_centroid / largest_side;
  return {
      {"none", [](const Positions& p) { return p; }},
      {"noise_0.45%_side", on_mesh([](Mesh& m) { cgal_wm::add_uniform_noise(m, 0.0045, 1); })},
      {"noise_0.5%_centroid", on_mesh([centroid_amplitude](Mesh& m) { cgal_wm::add_uniform_noise(m, centroid_amplitude, 2); })},
      {"laplacian_0.03x50", on_mesh([](Mesh& m) { cgal_wm::laplacian_smooth(m, 0.03, 50); })},
      {"laplacian_0.5x15", on_mesh([](Mesh& m) { cgal_wm::laplacian_smooth(m, 0.5, 15); })},
      {"taubin_10", family({cgal_wm::Linear_filter::taubin, 0.5, -0.53, 10})},
      {"taubin_30", family({cgal_wm::Linear_filter::taubin, 0.5, -0.53, 30})},
      {"relaxation_15", on_mesh([](Mesh& m) { cgal_wm::relax_mesh(m, CGAL::parameters::number_of_iterations(15)); })},
      {"quantization_8bit", [](const Positions& p) { return quantized(p, 8); }},
      {"quantization_7bit", [](const Positions& p) { return quantized(p, 7); }},
  };
}

} // namespace

int main(int argc, char** argv)
{
  std::size_t keys = 2;
  double rms = 1e-4;
  std::string text = "ACME";
  bench::Command_line cl("bench_informed", usage_line);
  cl.integer("--keys", keys, 1, 999999999, "  --keys K       keys 'key 0' .. 'key K-1' (default 2)\n")
      .real("--rms", rms, 0., 1e300, "a positive number", "  --rms R        vertex RMS budget / diagonal (default 1e-4)\n")
      .text("--message", text, "  --message TEXT message carried when it fits (default ACME)\n");
  return cl.run(argc, argv, [&](const std::vector<std::string>& positional) {
    const auto t0 = std::chrono::steady_clock::now();
    Mesh original;
    cgal_wm::read_triangle_mesh(positional[0], original);
    cgal_wm::Embedding_options opt;
    opt.target_rms = rms;
    const cgal_wm::Watermark_embedder<K> embedder(original, opt);
    const auto o = positions_of(original);
    nlohmann::json out;
    out["mesh"] = positional[0];
    out["vertices"] = o.size();
    out["target_rms"] = rms;
    for (std::size_t k = 0; k < keys; ++k) {
      const std::string key = "key " + std::to_string(k);
      cgal_wm::Embedding_result<K> marked;
      try {
        marked = embedder.embed_message(key, text);
      } catch (const cgal_wm::Message_error&) {
        marked = embedder.embed(key);
      }
      const cgal_wm::Watermark_detector<K> sign(embedder, marked.record);
      auto t = std::chrono::steady_clock::now();
      const cgal_wm::Informed_reference<K> ref(embedder.pyramid(), marked.record);
      nlohmann::json kj{{"key", key}, {"bits", marked.record.bits}, {"level", marked.record.level},
                        {"vertex_rms", marked.record.rms}, {"message_bytes", marked.record.message_bytes},
                        {"reference_seconds", bench::seconds_since(t)}};
      kj["model_cosine"] = model_cosine(ref, marked, o, key);
      for (const auto& [name, apply] : attacks(original, ref, marked.record.largest_side)) {
        const Positions s = apply(marked.positions);
        const double sigma = std::sqrt(sum_squared_distance(s, marked.positions) / (3. * double(s.size())));
        const double bound = bench::matched_filter_bound(o, marked.positions, s, {}, marked.record.diagonal);
        const auto d = sign.detect(s, key);
        t = std::chrono::steady_clock::now();
        const auto r = cgal_wm::detect_informed(ref, s, key);
        const double seconds = bench::seconds_since(t);
        cgal_wm::Informed_detection_options plain;
        plain.adapt_to_noise = false;
        const auto r0 = cgal_wm::detect_informed(ref, s, key, nullptr, plain);
        kj["attacks"][name] = {{"sign_correlation", d.correlation},
                               {"sign_p", d.p_value},
                               {"sign_message", d.message_valid},
                               {"informed_T", r.statistic},
                               {"informed_z", r.z},
                               {"informed_p", r.p_value},
                               {"informed_detected", r.detected},
                               {"informed_message", r.message_valid},
                               {"decorrelating_z", r0.z},
                               {"decorrelating_p", r0.p_value},
                               {"decorrelating_message", r0.message_valid},
                               {"filter", r.filter.description()},
                               {"z_bound", std::isfinite(bound) ? bound : -1.},
                               {"sigma_over_diagonal", sigma / marked.record.diagonal},
                               {"informed_seconds", seconds}};
      }
      out["keys"].push_back(kj);
    }
    out["seconds"] = bench::seconds_since(t0);
    std::cout << out.dump() << std::endl;
  });
}
