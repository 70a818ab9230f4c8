// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// bench_detection MESH [--loop K] [--repeat R] [--keep F] [--jobs N] [--system-heap]
//
// Detection of an attacked copy, stage by stage. MESH (optionally Loop-subdivided K times
// first; fandisk.off with --loop 2 has 103k vertices) is marked with the default embedding;
// the copy is re-ordered, simplified to F of its vertices (default 0.5, half-edge collapses)
// and moved by a random similarity. Then, R times (default 3), a detector is built from the
// original (this builds its pyramid, the cost a user pays once per original) and
// detect_copy() runs registration, resampling and extraction. Prints one JSON object with
// the medians of the R runs: pyramid build seconds beside the seconds of every detection
// stage, measured in the same run. The embedder's pyramid is also saved once to a file in the
// system's temporary directory (removed at the end), and each run reads it back as
// `cgal_wm detect --pyramid` does (read, digest, checks, then the detector from it), so that
// the cost of a detection with a saved pyramid stands beside the build. Each run's detector
// then tests a second copy (the same simplification, shuffled and moved otherwise): the cost
// of a later suspect of a batch, which finds the pyramid and the informed reference built
// (`median_seconds_later_suspect`, `later_suspect_over_build`). With --jobs N > 1,
// every run also detects with N threads of registration, resampling and extraction, right
// after the serial detection (with the detector read from the file, whose caches are as cold
// as the built one's), and the JSON adds those medians (`median_seconds_threaded`), the
// serial-over-threaded ratios of the stages and whether the threaded result equals the
// serial one bit for bit. The program keeps freed memory in the heap, as the `cgal_wm`
// command does (cgal_wm::reuse_freed_memory(), heap.h), unless given --system-heap; the JSON
// says which (`heap_reuse`) and gives the peak memory of the whole run.

#include "bench_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/heap.h>
#include <cgal_wm/io.h>
#include <cgal_wm/watermark.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Subdivision_method_3/subdivision_methods_3.h>
#include <CGAL/Surface_mesh.h>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;

namespace {

// The seconds of one kind of detection over the runs, stage by stage.
struct Stage_seconds {
  std::vector<double> registration, resampling, extraction, total;

  void add(const cgal_wm::Detection_result& r, double seconds)
  {
    registration.push_back(r.registration_seconds);
    resampling.push_back(r.resampling_seconds);
    extraction.push_back(r.extraction_seconds);
    total.push_back(seconds);
  }
  nlohmann::json medians() const
  {
    return {{"registration", bench::median(registration)},
            {"resampling", bench::median(resampling)},
            {"extraction", bench::median(extraction)},
            {"detect_copy_total", bench::median(total)}};
  }
};

} // namespace

namespace {
const char* const usage_line =
    "usage: bench_detection MESH [--loop K] [--repeat R] [--keep F] [--jobs N] [--system-heap]\n";
}

int main(int argc, char** argv)
{
  std::size_t loop = 0, repeat = 3, jobs = 1;
  double keep = 0.5;
  bool system_heap = false;
  bench::Command_line cl("bench_detection", usage_line);
  cl.integer("--loop", loop, 0, 6, "  --loop K    Loop-subdivide the mesh K times first (default 0, at most 6)\n")
      .integer("--repeat", repeat, 1, 999999999, "  --repeat R  detections timed, medians reported (default 3)\n")
      .real("--keep", keep, 0., 1., "a fraction in (0, 1]",
            "  --keep F    fraction of the vertices the simplification keeps (default 0.5)\n")
      .integer("--jobs", jobs, 1, 1024, "  --jobs N    also detect with N threads (default 1: serial only)\n")
      .flag("--system-heap", system_heap,
            "  --system-heap  leave the C library's allocator as it is (by default freed memory is kept in the heap)\n");
  return cl.run(argc, argv, [&](const std::vector<std::string>& positional) {
    const bool heap_reuse = !system_heap && cgal_wm::reuse_freed_memory();
    Mesh original;
    cgal_wm::read_triangle_mesh(positional[0], original);
    if (loop) CGAL::Subdivision_method_3::Loop_subdivision(original, CGAL::parameters::number_of_iterations(int(loop)));
    const std::string key = "bench-detection";

    auto t0 = std::chrono::steady_clock::now();
    const cgal_wm::Watermark_embedder<K> embedder(original);
    const double embedder_pyramid = bench::seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    const auto marked = embedder.embed(key);
    const double embed_seconds = bench::seconds_since(t0);

    Mesh suspect = original;
    cgal_wm::set_positions(suspect, marked.positions);
    suspect = cgal_wm::reorder_vertices(suspect, 1);
    cgal_wm::simplify(suspect, keep);
    suspect.collect_garbage();
    // the next suspect of a batch: the same simplification, shuffled and moved otherwise
    Mesh later_suspect = cgal_wm::reorder_vertices(suspect, 3);
    cgal_wm::apply_similarity(later_suspect, cgal_wm::random_similarity(4, 10. * marked.record.diagonal));
    cgal_wm::apply_similarity(suspect, cgal_wm::random_similarity(2, 10. * marked.record.diagonal));

    const std::string pyramid_path =
        (std::filesystem::temp_directory_path() / ("bench_detection-" + std::to_string(::getpid()) + ".pyramid"))
            .string();
    struct Remove {
      std::string path;
      ~Remove() { std::remove(path.c_str()); }
    } remove_at_end{pyramid_path};
    t0 = std::chrono::steady_clock::now();
    cgal_wm::write_pyramid_file(pyramid_path, embedder.pyramid());
    const double write_seconds = bench::seconds_since(t0);

    std::vector<double> build, load, correlation;
    Stage_seconds first, later, threaded_first;
    double later_p = 1.;
    cgal_wm::Copy_detection_options threaded;
    threaded.registration_parameters.threads = unsigned(jobs);
    threaded.resampling_parameters.threads = unsigned(jobs);
    cgal_wm::Detection_result last;
    bool same = true, threaded_same = true;
    for (std::size_t run = 0; run < repeat; ++run) {
      t0 = std::chrono::steady_clock::now();
      const cgal_wm::Watermark_detector<K> detector(original, marked.record);
      build.push_back(bench::seconds_since(t0));
      t0 = std::chrono::steady_clock::now();
      cgal_wm::Watermark_detector<K> loaded(original, marked.record, cgal_wm::read_pyramid_file<K>(pyramid_path));
      loaded.set_extraction_threads(unsigned(jobs));
      load.push_back(bench::seconds_since(t0));
      same = same && loaded.pyramid().number_of_rows() == detector.pyramid().number_of_rows();
      t0 = std::chrono::steady_clock::now();
      last = detector.detect_copy(original, suspect, key);
      first.add(last, bench::seconds_since(t0));
      correlation.push_back(last.correlation);
      t0 = std::chrono::steady_clock::now();
      const auto next = detector.detect_copy(original, later_suspect, key);
      later.add(next, bench::seconds_since(t0));
      later_p = next.p_value;
      if (jobs > 1) {
        t0 = std::chrono::steady_clock::now();
        // the detector read from the file: its level caches are as cold as the serial run's
        const auto t = loaded.detect_copy(original, suspect, key, cgal_wm::defaults::max_false_positive_rate, threaded);
        threaded_first.add(t, bench::seconds_since(t0));
        threaded_same = threaded_same && t.correlation == last.correlation && t.p_value == last.p_value &&
                        t.registration_residual == last.registration_residual && t.matched == last.matched &&
                        t.projected == last.projected && t.missing == last.missing;
      }
    }

    nlohmann::json out;
    out["mesh"] = positional[0];
    out["loop"] = loop;
    out["vertices"] = original.number_of_vertices();
    out["suspect_vertices"] = suspect.number_of_vertices();
    out["keep"] = keep;
    out["bits"] = marked.record.bits;
    out["level"] = marked.record.level;
    out["embed_seconds"] = embed_seconds;
    out["embedder_pyramid_seconds"] = embedder_pyramid;
    out["repeat"] = repeat;
    out["pyramid_file_bytes"] = std::filesystem::file_size(pyramid_path);
    out["pyramid_write_seconds"] = write_seconds;
    out["median_seconds"] = first.medians();
    out["median_seconds"]["detector_pyramid_build"] = bench::median(build);
    out["median_seconds"]["detector_from_saved_pyramid"] = bench::median(load);
    out["detection_over_build"] = bench::median(first.total) / bench::median(build);
    out["median_seconds_later_suspect"] = later.medians();
    out["later_suspect_over_build"] = bench::median(later.total) / bench::median(build);
    out["later_suspect_p_value"] = later_p;
    out["jobs"] = jobs;
    if (jobs > 1) {
      out["median_seconds_threaded"] = threaded_first.medians();
      auto ratio = [](const std::vector<double>& a, const std::vector<double>& b) { return bench::median(a) / bench::median(b); };
      out["registration_serial_over_threaded"] = ratio(first.registration, threaded_first.registration);
      out["resampling_serial_over_threaded"] = ratio(first.resampling, threaded_first.resampling);
      out["extraction_serial_over_threaded"] = ratio(first.extraction, threaded_first.extraction);
      out["threaded_detection_over_build"] = ratio(threaded_first.total, build);
      out["threaded_same_result"] = threaded_same;
    }
    out["heap_reuse"] = heap_reuse;
    out["peak_memory_mb"] = bench::peak_memory_mb();
    out["saved_pyramid_over_build"] = bench::median(load) / bench::median(build);
    out["saved_pyramid_same_rows"] = same;
    out["correlation"] = last.correlation;
    out["p_value"] = last.p_value;
    out["detected"] = last.detected;
    out["matched"] = last.matched;
    out["projected"] = last.projected;
    out["missing"] = last.missing;
    out["registration_residual"] = last.registration_residual;
    std::cout << out.dump() << std::endl;
  });
}
