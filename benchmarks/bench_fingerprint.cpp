// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// bench_fingerprint MESH [--loop K] [--copies C] [--check D] [--open-loop] [--jobs N] [--system-heap]
//
// The throughput of fingerprinting: MESH (optionally Loop-subdivided K times first) gets one
// Watermark_embedder, which then marks C copies (default 10) with the keys buyer-1 ... buyer-C
// (closed loop unless --open-loop). Every copy is tested with its own buyer's record and key,
// and once with the record and key of the next buyer (which must not detect); --check D tests
// only the first D copies (default all). Each record
// marks its own vertices, so detection needs one Watermark_detector per buyer; here they share
// the embedder's pyramid ("detector_build_seconds"), and one detector rebuilt from the
// original alone is timed as well ("standalone_detector_seconds"). Prints one JSON object; times are medians over
// the copies unless named otherwise; "copies_per_second" counts every copy, "later_copies_per_second" all but
// the first (which analyses the levels and computes the closed loop's responses, "first_embed_seconds"),
// "warm_copies_per_second" a second pass over the same keys, once every level they use is prepared.
// With --jobs N > 1, a second embedder on the same pyramid prepares its levels on N threads
// (Watermark_embedder::set_preparation_threads) and marks the same keys:
// "threaded_first_embed_seconds", "threaded_embed_total_seconds" beside "embed_total_seconds",
// and whether its copies are the same bytes ("threaded_copies_identical"). The program keeps
// freed memory in the heap, as `cgal_wm fingerprint` does (cgal_wm::reuse_freed_memory(),
// heap.h), unless given --system-heap; the JSON says which ("heap_reuse") and gives the peak
// memory of the whole run ("peak_memory_mb").

#include <cgal_wm/heap.h>
#include <cgal_wm/io.h>
#include <cgal_wm/watermark.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Subdivision_method_3/subdivision_methods_3.h>
#include <CGAL/Surface_mesh.h>

#include <nlohmann/json.hpp>

#include "bench_util.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <limits>
#include <map>
#include <string>
#include <vector>

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

namespace {

using bench::median;
using bench::seconds_since;

const char* const usage_line =
    "usage: bench_fingerprint MESH [--loop K] [--copies C] [--check D] [--open-loop] [--jobs N] [--system-heap]\n";

} // namespace

int main(int argc, char** argv)
{
  std::size_t loop = 0, copies = 10, check = 0, jobs = 1;
  bool open_loop = false, system_heap = false;
  bench::Command_line cl("bench_fingerprint", usage_line);
  cl.integer("--loop", loop, 0, 6, "  --loop K     Loop-subdivide the mesh K times first (default 0)\n")
      .integer("--copies", copies, 2, 999999999, "  --copies C   buyers' copies to mark, at least 2 (default 10)\n")
      .integer("--check", check, 1, 999999999, "  --check D    detect only the first D copies (default all)\n")
      .flag("--open-loop", open_loop, "  --open-loop  the paper's open-loop embedding (default: closed loop)\n")
      .integer("--jobs", jobs, 1, 1024, "  --jobs N     also prepare the levels on N threads, in a second embedder (default 1: not)\n")
      .flag("--system-heap", system_heap,
            "  --system-heap  leave the C library's allocator as it is (by default freed memory is kept in the heap)\n");
  return cl.run(argc, argv, [&](const std::vector<std::string>& positional) {
    const bool heap_reuse = !system_heap && cgal_wm::reuse_freed_memory();
    Mesh mesh;
    cgal_wm::read_triangle_mesh(positional[0], mesh);
    if (loop) CGAL::Subdivision_method_3::Loop_subdivision(mesh, CGAL::parameters::number_of_iterations(int(loop)));

    cgal_wm::Embedding_options options;
    options.closed_loop = !open_loop;

    auto t0 = std::chrono::steady_clock::now();
    const cgal_wm::Watermark_embedder<K> embedder(mesh, options);
    const double pyramid_seconds = seconds_since(t0);

    // Only the copies the detection checks are kept whole (copy checked + 1 is the cross
    // test's); of the others the record and a digest of the positions are kept, so that the
    // embedding loop allocates as a writer of copies would, not 2.5 MB more per copy.
    const std::size_t checked = check ? std::min(check, copies) : copies;
    const std::size_t kept = std::min(copies, checked + 1);
    const auto digest = [](const std::vector<K::Point_3>& p) {
      return cgal_wm::mesh_digest(p, std::vector<std::array<std::uint32_t, 3>>());
    };
    std::vector<std::string> keys;
    std::vector<cgal_wm::Embedding_result<K>> marked;
    std::vector<cgal_wm::Watermark_record> records;
    std::vector<std::uint64_t> digests;
    std::vector<double> embed_times;
    for (std::size_t c = 0; c < copies; ++c) {
      keys.push_back("buyer-" + std::to_string(c + 1));
      t0 = std::chrono::steady_clock::now();
      auto r = embedder.embed(keys.back());
      embed_times.push_back(seconds_since(t0));
      digests.push_back(digest(r.positions));
      records.push_back(r.record);
      if (c < kept) marked.push_back(std::move(r));
    }
    double embed_total = 0.;
    for (double t : embed_times) embed_total += t;
    // The same keys again: every level they use has its responses by now, so this is the rate
    // of a long batch (the copies are the same; checked below).
    bool warm_same = true;
    t0 = std::chrono::steady_clock::now();
    for (std::size_t c = 0; c < copies; ++c) warm_same = warm_same && digest(embedder.embed(keys[c]).positions) == digests[c];
    const double warm_total = seconds_since(t0);

    // A second embedder on the same pyramid, its levels prepared on `jobs` threads.
    double threaded_first = 0., threaded_total = 0.;
    bool threaded_same = true;
    if (jobs > 1) {
      cgal_wm::Watermark_embedder<K> threaded(mesh, embedder.pyramid(), options);
      threaded.set_preparation_threads(unsigned(jobs));
      for (std::size_t c = 0; c < copies; ++c) {
        t0 = std::chrono::steady_clock::now();
        const auto r = threaded.embed(keys[c]);
        const double t = seconds_since(t0);
        if (c == 0) threaded_first = t;
        threaded_total += t;
        threaded_same = threaded_same && digest(r.positions) == digests[c];
      }
    }

    // Buyer c's detector tests copy c (must detect) and copy c+1 (must not).
    std::vector<double> build_times, detect_times;
    bool all_detected = true, cross_detected = false;
    double own_min = std::numeric_limits<double>::infinity(), own_max_p = 0.;
    double cross_max = -std::numeric_limits<double>::infinity(), cross_min_p = 1.;
    for (std::size_t c = 0; c < checked; ++c) {
      t0 = std::chrono::steady_clock::now();
      const cgal_wm::Watermark_detector<K> detector(embedder, marked[c].record);
      build_times.push_back(seconds_since(t0));

      t0 = std::chrono::steady_clock::now();
      const auto own = detector.detect(marked[c].positions, keys[c]);
      detect_times.push_back(seconds_since(t0));
      all_detected = all_detected && own.detected;
      own_min = std::min(own_min, own.correlation);
      own_max_p = std::max(own_max_p, own.p_value);

      const auto cross = detector.detect(marked[(c + 1) % kept].positions, keys[c]);
      cross_detected = cross_detected || cross.detected;
      cross_max = std::max(cross_max, cross.correlation);
      cross_min_p = std::min(cross_min_p, cross.p_value);
    }

    nlohmann::json out;
    out["mesh"] = positional[0];
    out["loop"] = loop;
    out["vertices"] = mesh.number_of_vertices();
    out["closed_loop"] = !open_loop;
    out["heap_reuse"] = heap_reuse;
    out["copies"] = copies;
    out["checked_copies"] = checked;
    // Each key picks its own vertices (and possibly level): report the range of bits.
    std::size_t min_bits = records.front().bits, max_bits = min_bits;
    for (const auto& r : records) {
      min_bits = std::min(min_bits, r.bits);
      max_bits = std::max(max_bits, r.bits);
    }
    out["bits"] = min_bits;
    if (max_bits != min_bits) out["max_bits"] = max_bits;
    out["level"] = marked.front().record.level;
    out["rms"] = marked.front().record.rms;
    out["pyramid_seconds"] = pyramid_seconds;
    out["embed_seconds"] = median(embed_times);
    out["first_embed_seconds"] = embed_times.front(); // includes filling the embedder's level cache
    {
      // a copy on a level no earlier copy used first computes that level's responses
      std::map<std::string, std::size_t> levels;
      for (const auto& r : records) ++levels[std::to_string(r.level)];
      out["copies_per_level"] = levels;
    }
    out["copies_per_second"] = double(copies) / embed_total;
    // after the first copy, which analyses the levels and computes the closed loop's responses
    out["later_copies_per_second"] = double(copies - 1) / (embed_total - embed_times.front());
    out["warm_copies_per_second"] = double(copies) / warm_total;
    out["warm_seconds_per_copy"] = warm_total / double(copies);
    out["warm_copies_identical"] = warm_same;
    out["embed_total_seconds"] = embed_total;
    if (jobs > 1) {
      out["jobs"] = jobs;
      out["threaded_first_embed_seconds"] = threaded_first;
      out["threaded_embed_total_seconds"] = threaded_total;
      out["threaded_copies_identical"] = threaded_same;
    }
    out["detector_build_seconds"] = median(build_times);
    {
      const auto t1 = std::chrono::steady_clock::now();
      const cgal_wm::Watermark_detector<K> standalone(mesh, marked.front().record);
      out["standalone_detector_seconds"] = seconds_since(t1);
      all_detected = all_detected && standalone.detect(marked.front().positions, keys.front()).detected;
      out["all_detected"] = all_detected;
    }
    out["detect_seconds"] = median(detect_times);
    out["all_detected"] = all_detected;
    out["own_min_correlation"] = own_min;
    out["own_max_p_value"] = own_max_p;
    out["cross_detected"] = cross_detected;
    out["cross_max_correlation"] = cross_max;
    out["cross_min_p_value"] = cross_min_p;
    out["peak_memory_mb"] = bench::peak_memory_mb();
    std::cout << out.dump() << std::endl;
  });
}
