// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// The `cgal_wm fingerprint` verb: one pyramid of the original, then one marked copy and its
// record per key of a key file, on several threads. Outputs are named from a digest of the
// key (the key itself is never written), each copy is written atomically with its record, a
// copy already finished (both files present, the record authentic under its key and made from
// this original with these options) is skipped, so an interrupted run is resumed by running
// it again, and `--shard I/N` keeps the keys whose index is I modulo N, so that any scheduler
// can split a key file across machines.
#ifndef CGAL_WM_EXAMPLES_FINGERPRINT_COMMAND_H
#define CGAL_WM_EXAMPLES_FINGERPRINT_COMMAND_H

#include "pyramid_option.h"

#include <cgal_wm/internal/parse_number.h>
#include <cgal_wm/internal/sha256.h>
#include <cgal_wm/io.h>
#include <cgal_wm/record.h>
#include <cgal_wm/watermark.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace cgal_wm_cli {

using Fingerprint_kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Fingerprint_mesh = CGAL::Surface_mesh<Fingerprint_kernel::Point_3>;

inline const char* fingerprint_usage()
{
  return "usage: cgal_wm fingerprint ORIGINAL --keys FILE --out-dir DIR [--jobs N] [--shard I/N]\n"
         "                           [--bits N] [--strength A | --rms R | --surface-rms S] [--threshold T]\n"
         "                           [--pyramid FILE] [--quiet]\n"
         "  --keys FILE     one key per line (- for standard input); every line a key, none empty, no repeats\n"
         "  --out-dir DIR   where copy-DIGEST.EXT and copy-DIGEST.EXT.wmrec go (EXT: ORIGINAL's); must exist;\n"
         "                  DIR/fingerprint.json keeps the original and options, and a run with others is refused\n"
         "  --jobs N        threads, 1 to 1024 (default 1)\n"
         "  --shard I/N     only the keys whose line index (from 0) is I modulo N (default 0/1)\n"
         "  --bits, --strength, --rms, --surface-rms, --threshold\n"
         "                  as for embed (defaults 250, 0.08, none, none, 0.03)\n"
         "  --pyramid FILE  the original's pyramid, saved: read when FILE exists, else built and saved there\n"
         "                  (shards and later runs then skip the build)\n"
         "  --quiet         no progress on stderr\n"
         "Prints a JSON summary on stdout; exits 0 when every selected copy is written or was already\n"
         "finished, 2 on a usage error, 3 when any copy failed.\n";
}

struct Fingerprint_usage_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Fingerprint_request {
  std::string original, keys, out_dir, pyramid;
  std::size_t jobs = 1, shard = 0, shards = 1;
  cgal_wm::Embedding_options options;
  bool quiet = false;
};

inline Fingerprint_request parse_fingerprint_request(const std::vector<std::string>& args)
{
  Fingerprint_request r;
  std::vector<std::string> positional;
  std::set<std::string> seen;
  auto value = [&](std::size_t& i) -> const std::string& {
    if (i + 1 >= args.size()) throw Fingerprint_usage_error("fingerprint: " + args[i] + " needs a value");
    if (!seen.insert(args[i]).second) throw Fingerprint_usage_error("fingerprint: " + args[i] + " given twice");
    return args[++i];
  };
  auto count = [](const std::string& name, const std::string& text, std::uint64_t lo, std::uint64_t hi) {
    std::uint64_t v = 0;
    if (!cgal_wm::internal::parse_unsigned(text, v, hi) || v < lo)
      throw Fingerprint_usage_error("fingerprint: " + name + " must be a whole number from " + std::to_string(lo) +
                                    " to " + std::to_string(hi) + ", got '" + text + "'");
    return std::size_t(v);
  };
  auto real = [](const std::string& name, const std::string& text, double lo, double hi, bool lo_open) {
    double v = 0.;
    if (!cgal_wm::internal::parse_real(text, v) || v < lo || v > hi || (lo_open && v == lo))
      throw Fingerprint_usage_error("fingerprint: " + name + " must be a number in " + (lo_open ? "(" : "[") +
                                    std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + text + "'");
    return v;
  };
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--keys") r.keys = value(i);
    else if (a == "--out-dir") r.out_dir = value(i);
    else if (a == "--jobs") r.jobs = count(a, value(i), 1, 1024);
    else if (a == "--bits") r.options.bits = count(a, value(i), 1, 100000);
    else if (a == "--strength") r.options.strength = real(a, value(i), 0., 1., true);
    else if (a == "--rms") r.options.target_rms = real(a, value(i), 0., 0.1, true);
    else if (a == "--surface-rms") r.options.target_surface_rms = real(a, value(i), 0., 0.1, true);
    else if (a == "--threshold") r.options.threshold = real(a, value(i), 0., 0.5, false);
    else if (a == "--pyramid") r.pyramid = value(i);
    else if (a == "--quiet") r.quiet = true;
    else if (a == "--shard") {
      const std::string& t = value(i);
      const auto slash = t.find('/');
      if (slash == std::string::npos) throw Fingerprint_usage_error("fingerprint: --shard takes I/N, got '" + t + "'");
      r.shards = count("--shard N", t.substr(slash + 1), 1, 1000000000);
      r.shard = count("--shard I", t.substr(0, slash), 0, r.shards - 1);
    } else if (a.size() > 1 && a[0] == '-') throw Fingerprint_usage_error("fingerprint: unknown option '" + a + "'");
    else positional.push_back(a);
  }
  if (positional.size() != 1) throw Fingerprint_usage_error("fingerprint: takes one ORIGINAL (see cgal_wm fingerprint --help)");
  if (r.keys.empty() || r.out_dir.empty()) throw Fingerprint_usage_error("fingerprint: --keys and --out-dir are required");
  if (seen.count("--strength") + seen.count("--rms") + seen.count("--surface-rms") > 1)
    throw Fingerprint_usage_error("fingerprint: --strength, --rms and --surface-rms exclude each other");
  r.original = positional[0];
  return r;
}

// The keys of `path`, one a line (a final line end is optional, a CR before it is dropped).
inline std::vector<std::string> read_fingerprint_keys(const std::string& path)
{
  std::ifstream file;
  if (path != "-") {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw cgal_wm::Io_error("cgal_wm: cannot read the key file '" + path + "'");
    file.open(path, std::ios::binary);
    if (!file) throw cgal_wm::Io_error("cgal_wm: cannot read the key file '" + path + "'");
  }
  std::istream& in = path == "-" ? std::cin : file;
  std::vector<std::string> keys;
  std::set<std::string> distinct;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // errors name the line, never the key
    if (line.empty()) throw cgal_wm::Io_error("cgal_wm: line " + std::to_string(keys.size() + 1) + " of the key file is empty");
    if (!distinct.insert(line).second)
      throw cgal_wm::Io_error("cgal_wm: line " + std::to_string(keys.size() + 1) + " of the key file repeats an earlier key");
    keys.push_back(std::move(line));
  }
  if (keys.empty()) throw cgal_wm::Io_error("cgal_wm: the key file '" + path + "' holds no key");
  return keys;
}

// The name of a key's copy: "copy-" and 24 hex digits of SHA-256 over a label and the key.
inline std::string fingerprint_copy_name(const std::string& key)
{
  const auto d = cgal_wm::internal::sha256(std::string("cgal_wm fingerprint copy name") + '\0' + key);
  static const char* hex = "0123456789abcdef";
  std::string out = "copy-";
  for (std::size_t i = 0; i < 12; ++i) {
    out += hex[d[i] >> 4];
    out += hex[d[i] & 15];
  }
  return out;
}

// The original as records name it: vertex and face counts and `mesh_digest()`.
struct Fingerprint_original_id {
  std::size_t vertices = 0, faces = 0;
  std::uint64_t digest = 0;
};

inline Fingerprint_original_id fingerprint_original_id(const Fingerprint_mesh& m)
{
  const auto pos = cgal_wm::get_positions(m);
  const auto fs = cgal_wm::internal::read_faces(m, cgal_wm::internal::make_vertex_indices(m));
  return {pos.size(), fs.size(), cgal_wm::mesh_digest(pos, fs)};
}

// A finished copy: the mesh is there and not empty, and its record reads, is authentic under
// `key`, belongs to `original` and was made with `options`.
inline bool fingerprint_copy_done(const std::string& mesh_path, const std::string& record_path, const std::string& key,
                                  const Fingerprint_original_id& original, const cgal_wm::Embedding_options& options)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(mesh_path, ec) || std::filesystem::file_size(mesh_path, ec) == 0) return false;
  std::ifstream rs(record_path, std::ios::binary);
  if (!rs) return false;
  try {
    const auto r = cgal_wm::read_record(rs);
    return cgal_wm::authenticate_record(r, key) == cgal_wm::Record_authentication::authentic &&
           r.vertices == original.vertices && r.faces == original.faces && r.original_digest == original.digest &&
           r.requested_bits == options.bits && r.strength == options.strength && r.threshold == options.threshold &&
           r.closed_loop == options.closed_loop;
  } catch (const cgal_wm::Error&) {
    return false;
  }
}

// The options and original a directory's copies are made with, kept as DIR/fingerprint.json by
// the first run: a copy's record names its original and strength but not its distortion
// budget, so without it a run with another budget would take the copies of an earlier one for
// its own, and a run for another original would overwrite them.
inline nlohmann::json fingerprint_manifest(const Fingerprint_original_id& id, const cgal_wm::Embedding_options& o)
{
  std::ostringstream digest;
  digest << std::hex << std::setw(16) << std::setfill('0') << id.digest;
  return {{"format", "cgal_wm fingerprint directory 1"},
          {"original_digest", digest.str()},
          {"vertices", id.vertices},
          {"faces", id.faces},
          {"bits", o.bits},
          {"strength", o.strength},
          {"target_rms", o.target_rms},
          {"target_surface_rms", o.target_surface_rms},
          {"threshold", o.threshold},
          {"loop", o.closed_loop ? "closed" : "open"}};
}

inline std::string fingerprint_manifest_path(const std::string& out_dir)
{
  return (std::filesystem::path(out_dir) / "fingerprint.json").string();
}

// Refuses a directory whose manifest differs (another original or other options), or cannot
// be read. Returns whether the directory has none yet (write_fingerprint_manifest() then
// writes it, before the first copy, so that a run that fails earlier claims nothing).
inline bool check_fingerprint_directory(const std::string& out_dir, const nlohmann::json& manifest)
{
  const std::string path = fingerprint_manifest_path(out_dir);
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    std::ifstream is(path, std::ios::binary);
    nlohmann::json held;
    try {
      is >> held;
    } catch (const nlohmann::json::exception&) {
      throw Fingerprint_usage_error("fingerprint: " + path + " cannot be read; remove it if no copy in " + out_dir +
                                    " is to be kept");
    }
    if (held != manifest)
      throw Fingerprint_usage_error("fingerprint: " + out_dir + " holds copies made for another original or with other " +
                                    "options (" + path + ": " + held.dump() + "); use another directory");
    return false;
  }
  return true;
}

// Shards that write it at the same time write the same bytes; one file remains.
inline void write_fingerprint_manifest(const std::string& out_dir, const nlohmann::json& manifest)
{
  cgal_wm::write_files_atomically(
      {{fingerprint_manifest_path(out_dir), [&](std::ostream& os) { os << manifest.dump(2) << "\n"; }}});
}

struct Fingerprint_copy {
  std::string name, status = "pending", error;
  std::size_t bits = 0, level = 0;
  double rms = 0., correlation = 0., surface_rms = 0.; // surface_rms: measured by a surface-RMS search
};

// Marks the pending copies of `todo` with `jobs` threads; progress on stderr unless `quiet`.
inline void run_fingerprint_jobs(const cgal_wm::Watermark_embedder<Fingerprint_kernel>& embedder,
                                 const Fingerprint_mesh& original, const std::vector<std::string>& keys,
                                 const std::vector<std::size_t>& todo, const std::vector<std::string>& mesh_paths,
                                 std::vector<Fingerprint_copy>& copies, const Fingerprint_request& r)
{
  std::atomic<std::size_t> next{0}, finished{0};
  std::mutex report;
  auto last = std::chrono::steady_clock::now();
  const std::string ext = cgal_wm::internal::file_extension(r.original);
  auto work = [&] {
    Fingerprint_mesh marked = original;
    for (std::size_t t; (t = next++) < todo.size();) {
      const std::size_t k = todo[t];
      Fingerprint_copy& c = copies[k];
      try {
        auto result = embedder.embed(keys[k]);
        cgal_wm::sign_record(result.record, keys[k]);
        cgal_wm::set_positions(marked, result.positions);
        cgal_wm::write_files_atomically(
            {{mesh_paths[k], [&](std::ostream& os) { cgal_wm::write_mesh(os, ext, marked); }},
             {mesh_paths[k] + ".wmrec", [&](std::ostream& os) { cgal_wm::write_record(os, result.record); }}});
        c.status = "written";
        c.bits = result.record.bits;
        c.level = result.record.level;
        c.rms = result.record.rms;
        c.surface_rms = result.surface_distance.larger_rms();
        c.correlation = result.unattacked_correlation;
      } catch (const std::exception& e) {
        c.status = "failed";
        c.error = e.what();
      }
      const std::size_t done = ++finished;
      const std::lock_guard<std::mutex> lock(report);
      const cgal_wm::internal::Cerr_lock cerr_free; // not while another thread silences std::cerr
      if (c.status == "failed") std::cerr << "cgal_wm: fingerprint: " << c.name << " (key line " << k + 1 << "): " << c.error << "\n";
      const auto now = std::chrono::steady_clock::now();
      if (!r.quiet && (done == todo.size() || now - last > std::chrono::seconds(1))) {
        std::cerr << "cgal_wm: fingerprint: " << done << " of " << todo.size() << " copies\n";
        last = now;
      }
    }
  };
  std::vector<std::thread> threads;
  for (std::size_t j = 1; j < std::min(r.jobs, todo.size()); ++j) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
}

inline int run_fingerprint_request(const Fingerprint_request& r)
{
  namespace fs = std::filesystem;
  const auto t0 = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  std::error_code ec;
  if (!fs::is_directory(r.out_dir, ec)) throw cgal_wm::Io_error("cgal_wm: the output directory '" + r.out_dir + "' does not exist");
  const auto keys = read_fingerprint_keys(r.keys);
  Fingerprint_mesh original;
  cgal_wm::read_triangle_mesh(r.original, original);
  const std::string ext = cgal_wm::internal::file_extension(r.original);
  // a directory where no copy can be written fails now, not after the pyramid
  cgal_wm::check_output_path((fs::path(r.out_dir) / ("copy" + ext)).string(), true);
  const Pyramid_option pyramid(r.pyramid);

  std::vector<Fingerprint_copy> copies(keys.size());
  std::vector<std::string> mesh_paths(keys.size());
  std::vector<std::size_t> selected, todo;
  const Fingerprint_original_id id = fingerprint_original_id(original);
  const nlohmann::json manifest = fingerprint_manifest(id, r.options);
  const bool unclaimed = check_fingerprint_directory(r.out_dir, manifest);
  for (std::size_t k = r.shard; k < keys.size(); k += r.shards) {
    selected.push_back(k);
    copies[k].name = fingerprint_copy_name(keys[k]);
    mesh_paths[k] = (fs::path(r.out_dir) / (copies[k].name + ext)).string();
    if (fingerprint_copy_done(mesh_paths[k], mesh_paths[k] + ".wmrec", keys[k], id, r.options))
      copies[k].status = "skipped";
    else
      todo.push_back(k);
  }
  double pyramid_seconds = 0., copy_seconds = 0.;
  if (!todo.empty()) {
    if (!r.quiet)
      std::cerr << "cgal_wm: fingerprint: " << (pyramid.read() ? "reading" : "building") << " the pyramid for "
                << todo.size() << " copies...\n";
    auto t = std::chrono::steady_clock::now();
    using Embedder = cgal_wm::Watermark_embedder<Fingerprint_kernel>;
    Embedder embedder =
        pyramid.make<Fingerprint_kernel>([&](auto p) { return Embedder(original, std::move(p), r.options); },
                                         [&] { return Embedder(original, r.options); });
    // the first copy on a level computes the level's responses on all the threads
    embedder.set_preparation_threads(unsigned(r.jobs));
    // written atomically: shards that save it at the same time leave one whole file
    pyramid.save(embedder.pyramid());
    if (unclaimed) write_fingerprint_manifest(r.out_dir, manifest);
    pyramid_seconds = since(t);
    t = std::chrono::steady_clock::now();
    run_fingerprint_jobs(embedder, original, keys, todo, mesh_paths, copies, r);
    copy_seconds = since(t);
  }
  std::size_t written = 0, skipped = 0, failed = 0;
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t k : selected) {
    const auto& c = copies[k];
    written += c.status == "written";
    skipped += c.status == "skipped";
    failed += c.status == "failed";
    nlohmann::json e = {{"index", k}, {"name", c.name}, {"mesh", mesh_paths[k]}, {"status", c.status}};
    if (c.status == "written")
      e.update({{"bits", c.bits}, {"level", c.level}, {"vertex_rms", c.rms}, {"unattacked_correlation", c.correlation}});
    if (c.status == "written" && c.surface_rms > 0.) e["surface_rms"] = c.surface_rms;
    if (c.status == "failed") e["error"] = c.error;
    list.push_back(e);
  }
  nlohmann::json j = {{"original", r.original}, {"out_dir", r.out_dir}, {"keys", keys.size()},
                      {"shard", {r.shard, r.shards}}, {"selected", selected.size()}, {"written", written},
                      {"skipped", skipped}, {"failed", failed}, {"jobs", r.jobs}, {"pyramid_seconds", pyramid_seconds},
                      {"copy_seconds", copy_seconds},
                      {"copies_per_second", copy_seconds > 0. ? double(written + failed) / copy_seconds : 0.},
                      {"seconds", since(t0)}, {"copies", list}};
  pyramid.add_to(j, !todo.empty());
  std::cout << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << std::endl;
  return failed ? 3 : 0;
}

// `cgal_wm fingerprint ...`: 0 when every selected copy exists, 2 on a usage error, 3 on any
// other error (one line on stderr each).
inline int fingerprint_command(const std::vector<std::string>& args)
{
  if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << fingerprint_usage();
    return 0;
  }
  try {
    return run_fingerprint_request(parse_fingerprint_request(args));
  } catch (const Fingerprint_usage_error& e) {
    std::cerr << "cgal_wm " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    const std::string what = e.what(); // the library's errors start with "cgal_wm: "
    std::cerr << (what.compare(0, 9, "cgal_wm: ") == 0 ? "" : "cgal_wm: ") << what << "\n";
    return 3;
  }
}

} // namespace cgal_wm_cli

#endif // CGAL_WM_EXAMPLES_FINGERPRINT_COMMAND_H
