// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// cgal_wm: the command-line tool. It parses arguments, calls the library and prints; every
// algorithm lives in include/cgal_wm. Run `cgal_wm --help` or `cgal_wm VERB --help`.

#include "attack_command.h"
#include "fingerprint_command.h"
#include "pyramid_option.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/heap.h>
#include <cgal_wm/internal/parse_number.h>
#include <cgal_wm/io.h>
#include <cgal_wm/metrics.h>
#include <cgal_wm/record.h>
#include <cgal_wm/suspect_io.h>
#include <cgal_wm/watermark.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/Euler_operations.h>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace po = boost::program_options;
namespace fs = std::filesystem;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
using json = nlohmann::json;

namespace {

#ifndef CGAL_WM_VERSION
#define CGAL_WM_VERSION "unknown"
#endif

// A usage error: exit status 2 with one line on stderr.
struct Usage_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Thrown once --help has been printed: exit status 0, nothing else done.
struct Help_shown {};

class Clock {
public:
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

private:
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// Progress on stderr: a line when a step starts on a large input, and its duration when it
// took more than a second. Silenced by --quiet.
class Progress {
public:
  explicit Progress(bool quiet, std::size_t work) : quiet_(quiet), announce_(work >= 20000) {}
  template <typename F>
  auto step(const std::string& what, F&& f)
  {
    if (!quiet_ && announce_) std::cerr << "cgal_wm: " << what << "...\n";
    Clock c;
    auto r = f();
    if (!quiet_ && c.seconds() > 1.) std::cerr << "cgal_wm: " << what << " took " << c.seconds() << " s\n";
    return r;
  }

private:
  bool quiet_, announce_;
};

// The identity of a path for overwrite checks: its inode if it exists, else its resolved
// absolute path (so that `sub/../out.off` and `./out.off` are the same file before either exists).
bool same_file(const std::string& a, const std::string& b)
{
  struct stat sa, sb;
  if (::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  std::error_code ea, eb;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, ea), ea), cb = fs::weakly_canonical(fs::absolute(b, eb), eb);
  return !ea && !eb && ca == cb;
}

// Strict numeric options: the whole text is the number, finite, within [lo, hi] (an open end
// when the flag says so). Options are declared as strings so that nothing wraps or rounds first.
double real_option(const po::variables_map& vm, const std::string& verb, const std::string& name, double lo, double hi,
                   bool lo_open = false, bool hi_open = false)
{
  const std::string& text = vm[name].as<std::string>();
  double v = 0.;
  if (!cgal_wm::internal::parse_real(text, v) || v < lo || v > hi || (lo_open && v == lo) || (hi_open && v == hi)) {
    std::ostringstream range;
    range << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    throw Usage_error(verb + ": --" + name + " must be a number in " + range.str() + ", got '" + text + "'");
  }
  return v;
}

std::size_t count_option(const po::variables_map& vm, const std::string& verb, const std::string& name, std::uint64_t lo,
                         std::uint64_t hi)
{
  const std::string& text = vm[name].as<std::string>();
  std::uint64_t v = 0;
  if (!cgal_wm::internal::parse_unsigned(text, v, hi) || v < lo)
    throw Usage_error(verb + ": --" + name + " must be a whole number from " + std::to_string(lo) + " to " +
                      std::to_string(hi) + ", got '" + text + "'");
  return static_cast<std::size_t>(v);
}

// The key options every keyed verb has.
void add_key_options(po::options_description& o)
{
  o.add_options()("key", po::value<std::string>(), "the secret key (visible to other users: for tests and demos)")(
      "key-file", po::value<std::string>(), "read the key from FILE (its first line; - for standard input)");
}

// The secret key from --key, --key-file or the environment variable CGAL_WM_KEY, in that order
// of precedence; exactly one of the options at most, and never empty.
std::string read_key(const po::variables_map& vm, const std::string& verb)
{
  if (vm.count("key") && vm.count("key-file")) throw Usage_error(verb + ": --key and --key-file exclude each other");
  std::string key;
  if (vm.count("key")) {
    key = vm["key"].as<std::string>();
  } else if (vm.count("key-file")) {
    const std::string path = vm["key-file"].as<std::string>();
    std::ifstream file;
    if (path != "-") {
      std::error_code ec;
      if (!fs::is_regular_file(path, ec)) throw cgal_wm::Io_error("cgal_wm: cannot read the key file '" + path + "'");
      file.open(path, std::ios::binary);
    }
    std::istream& in = path == "-" ? std::cin : file;
    if (!in || !std::getline(in, key)) throw cgal_wm::Io_error("cgal_wm: cannot read a key from '" + path + "'");
    if (!key.empty() && key.back() == '\r') key.pop_back();
  } else if (const char* env = std::getenv("CGAL_WM_KEY")) {
    key = env;
  } else {
    throw Usage_error(verb + ": no key: give --key-file FILE, set CGAL_WM_KEY, or --key KEY");
  }
  if (key.empty()) throw Usage_error(verb + ": the key is empty");
  return key;
}

// One JSON object on stdout; text that is not valid UTF-8 is replaced, never an exception.
void print_json(const json& j) { std::cout << j.dump(-1, ' ', false, json::error_handler_t::replace) << std::endl; }

po::variables_map parse(const std::string& verb, const std::vector<std::string>& args, po::options_description& opts,
                        const po::positional_options_description& pos, const std::string& usage)
{
  opts.add_options()("help,h", "show this help")("quiet,q", "no progress messages on stderr");
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(opts).positional(pos).run(), vm);
    if (vm.count("help")) {
      std::cout << "usage: " << usage << "\n\n" << opts << "\n";
      throw Help_shown();
    }
    po::notify(vm);
  } catch (const po::error& e) {
    // Boost's what() loops forever substituting its placeholders (%option%, %original_token%,
    // ...) when an argument holds one (found by fuzz_options): then name no argument.
    const bool placeholder = std::any_of(args.begin(), args.end(), [](const std::string& a) { return a.find('%') != std::string::npos; });
    throw Usage_error(verb + ": " + (placeholder ? std::string("invalid arguments") : std::string(e.what())) +
                      " (see cgal_wm " + verb + " --help)");
  }
  return vm;
}

Mesh read_mesh(const std::string& path)
{
  Mesh m;
  cgal_wm::read_triangle_mesh(path, m);
  return m;
}

// What embedding requires of an original beyond the library's input checks; `info` reports
// the same.
constexpr std::size_t min_watermark_vertices = 64;

void check_watermarkable(const Mesh& m)
{
  cgal_wm::internal::check_input_mesh(m);
  if (m.number_of_vertices() < min_watermark_vertices)
    throw cgal_wm::Invalid_mesh_error("cgal_wm: a mesh of fewer than 64 vertices cannot carry a watermark");
}

// Removes the vertices with a non-finite coordinate, and their faces, from a suspect: they are
// then missing for detection (their bits erased) instead of poisoning registration. Returns
// how many vertices were removed in all (the bad ones and those left without a face).
std::size_t drop_non_finite_vertices(Mesh& m)
{
  std::vector<Mesh::Face_index> doomed;
  for (auto v : m.vertices()) {
    const auto& p = m.point(v);
    if (std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z())) continue;
    for (auto f : CGAL::faces_around_target(m.halfedge(v), m))
      if (f != Mesh::null_face() && std::find(doomed.begin(), doomed.end(), f) == doomed.end()) doomed.push_back(f);
  }
  const std::size_t before = m.number_of_vertices();
  for (auto f : doomed) CGAL::Euler::remove_face(m.halfedge(f), m);
  for (auto v : m.vertices())
    if (m.is_isolated(v)) m.remove_vertex(v);
  m.collect_garbage();
  if (m.number_of_faces() == 0) throw cgal_wm::Invalid_mesh_error("cgal_wm: the suspect has no face with finite vertices");
  return before - m.number_of_vertices();
}

// A suspect as it comes, parsed once: a valid triangle mesh is read as such (non-finite
// vertices dropped); anything else the file holds as a polygon soup (non-manifold edges or
// vertices, polygons, duplicated faces, several components...) is repaired into one. Sets
// `dropped` to the vertices with non-finite coordinates and `repaired` to what the repair
// changed (empty when the file was a valid mesh).
// A file with no usable triangle is read as a point set: `points` receives it and the mesh is
// empty.
Mesh read_suspect_mesh(const std::string& path, std::size_t& dropped, std::string& repaired,
                       std::vector<Kernel::Point_3>& points)
{
  Mesh m;
  const auto r = [&] {
    const cgal_wm::internal::Silence_cerr quiet;
    return cgal_wm::read_suspect(path, m, points, cgal_wm::Suspect_reading::keep_valid_mesh);
  }();
  if (r.kept_as_mesh) {
    dropped = drop_non_finite_vertices(m);
    return m;
  }
  dropped = r.non_finite_points;
  std::ostringstream os;
  if (r.point_set) {
    os << "read as a point set of " << r.vertices << " points (no usable triangle among " << r.input_polygons
       << " polygons; " << r.merged_points << " duplicate points merged)";
    repaired = os.str();
    return m;
  }
  os << "read as a polygon soup of " << r.input_points << " points and " << r.input_polygons << " polygons: ";
  os << r.invalid_polygons << " invalid polygons, " << r.merged_points << " merged points, " << r.triangulated_polygons
     << " polygons triangulated, " << r.degenerate_triangles << " degenerate and " << r.duplicate_triangles
     << " duplicate triangles, " << r.isolated_points << " unused points dropped, " << r.duplicated_points
     << " points duplicated to make it manifold; " << r.components << " components, " << r.vertices
     << " vertices, " << r.faces << " faces";
  repaired = os.str();
  return m;
}

// A suspect's coordinates within +-1e30 and a non-zero extent: its mesh's, or, when it was read
// as a point set, its points'.
void check_suspect(const Mesh& m, const std::vector<Kernel::Point_3>& points)
{
  CGAL::Bbox_3 box;
  auto check = [&](const Kernel::Point_3& p) {
    for (int c = 0; c < 3; ++c)
      if (!(std::abs(p[c]) <= cgal_wm::internal::max_coordinate))
        throw cgal_wm::Invalid_mesh_error("cgal_wm: the suspect has a coordinate beyond 1e30 in magnitude");
    box += p.bbox();
  };
  for (auto v : m.vertices()) check(m.point(v));
  for (const auto& p : points) check(p);
  if (!(cgal_wm::internal::largest_side_of(box) >= 1. / cgal_wm::internal::max_coordinate))
    throw cgal_wm::Invalid_mesh_error("cgal_wm: the suspect has no extent (all vertices coincide)");
}

int cmd_embed(const std::vector<std::string>& args)
{
  const std::string usage =
      "cgal_wm embed ORIGINAL OUTPUT (--key-file FILE | --key KEY) [--bits N | --message TEXT] [--strength A] [--rms R | --surface-rms S] "
      "[--threshold T] [--coarse N] [--open-loop] [--record FILE] [--pyramid FILE] [--json]";
  po::options_description o("embed options (the key may also come from the environment variable CGAL_WM_KEY)");
  o.add_options()("original", po::value<std::string>()->required(), "the original mesh")(
      "output", po::value<std::string>()->required(), "the marked copy to write (format by extension)");
  add_key_options(o);
  o.add_options()("bits", po::value<std::string>(), "random watermark bits to embed, 1 to 100000 (default 250)")(
      "message", po::value<std::string>(), "a text to embed instead of random bits (UTF-8, 1 to 255 bytes)")(
      "strength", po::value<std::string>()->default_value("0.08"), "alpha in (0, 1]: offsets are alpha x shortest coarse edge")(
      "rms", po::value<std::string>(), "distortion budget in (0, 0.1]: RMS vertex displacement / bounding-box diagonal")(
      "surface-rms", po::value<std::string>(),
      "distortion budget in (0, 0.1]: the larger one-sided surface RMS distance between ORIGINAL and OUTPUT / "
      "bounding-box diagonal (searched: at most 6 embeddings from one pyramid)")(
      "threshold", po::value<std::string>()->default_value("0.03"), "T in [0, 0.5]: minimum coarse edge, in units of the largest side")(
      "coarse", po::value<std::string>(), "the watermark level in vertices, at least 4 (default: searched)")(
      "open-loop", "the paper's open-loop embedding instead of the closed loop")(
      "record", po::value<std::string>(), "the record file (default: OUTPUT.wmrec)")(
      "pyramid", po::value<std::string>(),
      "the original's pyramid, saved: read from this file when it exists (it must be ORIGINAL's, built for these "
      "options), else built and saved there with OUTPUT and the record")(
      "json", "print one JSON object on stdout");
  po::positional_options_description pos;
  pos.add("original", 1).add("output", 1);
  const auto vm = parse("embed", args, o, pos, usage);
  if (vm.count("bits") && vm.count("message")) throw Usage_error("embed: --bits and --message exclude each other");
  if (vm.count("message") && vm["message"].as<std::string>().empty()) throw Usage_error("embed: --message is empty");
  if (vm.count("rms") && vm.count("surface-rms")) throw Usage_error("embed: --rms and --surface-rms exclude each other");

  const std::string original = vm["original"].as<std::string>(), output = vm["output"].as<std::string>();
  const std::string record_path = vm.count("record") ? vm["record"].as<std::string>() : output + ".wmrec";
  if (same_file(original, output)) throw Usage_error("embed: OUTPUT is the ORIGINAL; refusing to overwrite it");
  if (same_file(record_path, original) || same_file(record_path, output))
    throw Usage_error("embed: the record file would overwrite a mesh");
  const std::string pyramid_path = vm.count("pyramid") ? vm["pyramid"].as<std::string>() : std::string();
  if (!pyramid_path.empty() &&
      (same_file(pyramid_path, original) || same_file(pyramid_path, output) || same_file(pyramid_path, record_path)))
    throw Usage_error("embed: the pyramid file would overwrite the original, the output or the record");

  cgal_wm::Embedding_options opt;
  if (vm.count("bits")) opt.bits = count_option(vm, "embed", "bits", 1, 100000);
  opt.strength = real_option(vm, "embed", "strength", 0., 1., true);
  if (vm.count("rms")) opt.target_rms = real_option(vm, "embed", "rms", 0., 0.1, true);
  if (vm.count("surface-rms")) opt.target_surface_rms = real_option(vm, "embed", "surface-rms", 0., 0.1, true);
  opt.threshold = real_option(vm, "embed", "threshold", 0., 0.5);
  if (vm.count("coarse")) opt.coarse_vertices = count_option(vm, "embed", "coarse", 4, UINT32_MAX);
  opt.closed_loop = !vm.count("open-loop");
  const std::string key = read_key(vm, "embed");

  Clock clock;
  const Mesh mesh = read_mesh(original);
  check_watermarkable(mesh);
  // before the work: a run that cannot write its outputs fails in a moment, not after minutes
  cgal_wm::check_output_path(output, true);
  cgal_wm::check_output_path(record_path);
  const cgal_wm_cli::Pyramid_option pyramid(pyramid_path);
  Progress progress(vm.count("quiet") > 0, mesh.number_of_vertices());
  using Embedder = cgal_wm::Watermark_embedder<Kernel>;
  const auto embedder =
      progress.step(pyramid.read() ? "reading the pyramid from " + pyramid_path : "building the pyramid", [&] {
        return pyramid.make<Kernel>([&](auto p) { return Embedder(mesh, std::move(p), opt); },
                                    [&] { return Embedder(mesh, opt); });
      });
  auto result = progress.step("embedding", [&] {
    return vm.count("message") ? embedder.embed_message(key, vm["message"].as<std::string>()) : embedder.embed(key);
  });
  Mesh marked = mesh;
  cgal_wm::set_positions(marked, result.positions);
  // a surface-RMS search measured its copy already
  const auto dist = opt.target_surface_rms > 0.
                        ? result.surface_distance
                        : progress.step("measuring the distortion", [&] { return embedder.copy_distance(result.positions); });

  cgal_wm::sign_record(result.record, key);
  const std::string ext = cgal_wm::internal::file_extension(output);
  std::vector<cgal_wm::Output_file> outputs{
      {output, [&](std::ostream& os) { cgal_wm::write_mesh(os, ext, marked); }},
      {record_path, [&](std::ostream& os) { cgal_wm::write_record(os, result.record); }}};
  if (pyramid.to_save()) // in the same atomic set as the copy and its record
    outputs.push_back({pyramid_path, [&](std::ostream& os) { cgal_wm::write_pyramid(os, embedder.pyramid()); }});
  cgal_wm::write_files_atomically(outputs);

  const auto& r = result.record;
  if (vm.count("json")) {
    json j;
    j["output"] = output;
    j["record"] = record_path;
    pyramid.add_to(j);
    j["bits"] = r.bits;
    j["requested_bits"] = r.requested_bits;
    j["marked_vertices"] = r.marked.size();
    j["coarse_vertices"] = r.level;
    j["threshold"] = r.threshold;
    j["vertices"] = r.vertices;
    j["loop"] = r.closed_loop ? "closed" : "open";
    j["message_bytes"] = r.message_bytes;
    j["rms"] = dist.rms;
    j["max"] = dist.max;
    j["surface_rms_original_to_marked"] = dist.rms_a_to_b;
    j["surface_rms_marked_to_original"] = dist.rms_b_to_a;
    if (opt.target_surface_rms > 0.) j["surface_rms_budget"] = opt.target_surface_rms;
    j["embedding_rounds"] = result.embedding_rounds;
    j["vertex_rms"] = r.rms;
    j["vertex_max"] = r.max;
    j["unattacked_correlation"] = result.unattacked_correlation;
    j["seconds"] = clock.seconds();
    print_json(j);
  } else {
    std::cout << "embedded " << r.bits << " of " << r.requested_bits << " bits"
              << (r.message_bytes ? " (a " + std::to_string(r.message_bytes) + "-byte message)" : std::string())
              << " in " << r.marked.size() << " vertices of level " << r.level << " at threshold " << r.threshold << " ("
              << (r.closed_loop ? "closed" : "open") << " loop)\n"
              << "distortion: surface RMS " << dist.rms << " (original to copy " << dist.rms_a_to_b << ", copy to original "
              << dist.rms_b_to_a << "), max " << dist.max << ", vertex RMS " << r.rms << " of the bounding-box diagonal\n";
    if (opt.target_surface_rms > 0.)
      std::cout << "surface RMS budget " << opt.target_surface_rms << ": met in " << result.embedding_rounds
                << " embeddings\n";
    std::cout << "wrote " << output << " and " << record_path
              << (pyramid.to_save() ? " and " + pyramid_path : std::string()) << " in " << clock.seconds() << " s\n";
  }
  return 0;
}

cgal_wm::Watermark_record read_record_file(const std::string& path, const std::string& key)
{
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw cgal_wm::Io_error("cgal_wm: cannot read the record '" + path + "': no such file");
  std::ifstream rs(path, std::ios::binary);
  if (!rs) throw cgal_wm::Io_error("cgal_wm: cannot read the record '" + path + "'");
  const auto record = cgal_wm::read_record(rs);
  if (cgal_wm::authenticate_record(record, key) == cgal_wm::Record_authentication::legacy)
    std::cerr << "cgal_wm: warning: '" << path << "' is a version-1 record without a MAC; its integrity cannot be checked\n";
  return record;
}

json detection_json(const cgal_wm::Detection_result& d, double pfa, std::size_t dropped)
{
  json j;
  j["correlation"] = d.correlation;
  j["bits"] = d.bits;
  j["erased"] = d.erased;
  j["p_value"] = d.p_value;
  j["threshold"] = d.threshold;
  j["max_pfa"] = pfa;
  j["detected"] = d.detected;
  j["message"] = d.message_valid ? json(d.message) : json(nullptr);
  j["message_readable"] = d.has_message ? json(d.message_valid) : json(nullptr);
  j["dropped_vertices"] = dropped;
  j["statistic"] = cgal_wm::statistic_name(d.statistic);
  j["sign_p_value"] = d.sign_p_value;
  j["informed_p_value"] = d.statistic == cgal_wm::Detection_statistic::sign ? json(nullptr) : json(d.informed_p_value);
  j["informed_z"] = d.statistic == cgal_wm::Detection_statistic::sign ? json(nullptr) : json(d.informed_z);
  j["informed_filter"] = d.statistic == cgal_wm::Detection_statistic::sign ? json(nullptr) : json(d.informed_filter);
  const bool surface = d.statistic != cgal_wm::Detection_statistic::sign && d.resampled;
  j["surface_p_value"] = surface ? json(d.surface_p_value) : json(nullptr);
  j["surface_z"] = surface ? json(d.surface_z) : json(nullptr);
  j["registered"] = d.registered;
  if (d.registered) {
    json t;
    t["scale"] = d.transform.scale;
    t["rotation"] = json::array();
    for (int r = 0; r < 3; ++r)
      t["rotation"].push_back({d.transform.rotation(r, 0), d.transform.rotation(r, 1), d.transform.rotation(r, 2)});
    t["translation"] = {d.transform.translation.x(), d.transform.translation.y(), d.transform.translation.z()};
    j["transform"] = t;
    j["registration_residual"] = d.registration_residual;
  }
  j["resampled"] = d.resampled;
  if (d.resampled) {
    j["matched_vertices"] = d.matched;
    j["projected_vertices"] = d.projected;
    j["missing_vertices"] = d.missing;
  }
  j["stage_seconds"] = {
      {"registration", d.registration_seconds}, {"resampling", d.resampling_seconds}, {"extraction", d.extraction_seconds}};
  return j;
}

// The text report of one detection.
void print_detection(const cgal_wm::Detection_result& d, double pfa, std::size_t dropped, const std::string& repaired)
{
  std::cout << (d.detected ? "DETECTED" : "not detected") << ": correlation " << d.correlation << " over " << d.bits
            << " bits (" << d.erased << " erased), p-value " << d.p_value << ", threshold " << d.threshold
            << " at false-positive rate " << pfa << "\n";
  if (d.statistic != cgal_wm::Detection_statistic::sign) {
    std::cout << "statistic " << cgal_wm::statistic_name(d.statistic) << ": sign test p " << d.sign_p_value
              << ", informed p " << d.informed_p_value << " (z " << d.informed_z << ", filter " << d.informed_filter
              << ")";
    if (d.resampled) std::cout << ", surface reading p " << d.surface_p_value << " (z " << d.surface_z << ")";
    std::cout << "\n";
  }
  if (dropped) std::cout << "dropped " << dropped << " suspect vertices with non-finite coordinates (treated as missing)\n";
  if (!repaired.empty()) std::cout << "suspect " << repaired << "\n";
  if (d.registered) std::cout << "registered: scale " << d.transform.scale << ", residual " << d.registration_residual << "\n";
  if (d.resampled)
    std::cout << "resampled: " << d.matched << " vertices matched, " << d.projected << " projected, " << d.missing
              << " missing\n";
  if (d.has_message)
    std::cout << (d.message_valid ? "message: " + d.message : std::string("message: unreadable (CRC mismatch)")) << "\n";
}

int cmd_detect(const std::vector<std::string>& args)
{
  const std::string usage = "cgal_wm detect ORIGINAL SUSPECT... (--key-file FILE | --key KEY) --record FILE [--max-pfa P] "
                            "[--statistic S] [--weights W] [--pyramid FILE] [--jobs N] [--json]";
  po::options_description o("detect options (the key may also come from the environment variable CGAL_WM_KEY)");
  o.add_options()("original", po::value<std::string>()->required(), "the original (unmarked) mesh")(
      "suspect", po::value<std::vector<std::string>>()->required(),
      "the meshes or point sets to test (several: the original's pyramid is built once for all)");
  add_key_options(o);
  o.add_options()("record", po::value<std::string>()->required(), "the record written by embed")(
      "max-pfa", po::value<std::string>()->default_value("1e-06"), "false-positive rate of the decision, in (0, 1)")(
      "no-registration", "do not register the suspect onto the original")(
      "no-resampling", "do not resample a suspect whose connectivity differs (it is then refused)")(
      "statistic", po::value<std::string>()->default_value(cgal_wm::statistic_name(cgal_wm::defaults::statistic)),
      "what the decision rests on: sign (the sign test), informed (amplitudes against the original, "
      "an estimated smoothing filter) or combined (both, union bound; the default)")(
      "weights", po::value<std::string>()->default_value("adaptive"),
      "how the informed detector weighs the bits: adaptive (by the noise the suspect shows; the default) or "
      "decorrelating (each bit freed of its neighbours, as when the mark dominates)")(
      "pyramid", po::value<std::string>(),
      "the original's pyramid, saved: read from this file when it exists (it must be ORIGINAL's, with the "
      "record's settings), else built and saved there for the next run")(
      "jobs", po::value<std::string>(),
      "threads of the registration, the resampling and the informed detector, 1 to 1024 (default 1); the result does not depend on it")(
      "json", "print one JSON object on stdout");
  po::positional_options_description pos;
  pos.add("original", 1).add("suspect", -1);
  const auto vm = parse("detect", args, o, pos, usage);
  cgal_wm::Copy_detection_options copy_options;
  copy_options.registration = !vm.count("no-registration");
  copy_options.resampling = !vm.count("no-resampling");
  const auto jobs = vm.count("jobs") ? unsigned(count_option(vm, "detect", "jobs", 1, 1024)) : 1u;
  copy_options.registration_parameters.threads = jobs;
  copy_options.resampling_parameters.threads = jobs;
  const double pfa = real_option(vm, "detect", "max-pfa", 0., 1., true, true);
  const std::string key = read_key(vm, "detect");
  cgal_wm::Detection_statistic statistic;
  try {
    statistic = cgal_wm::statistic_from_name(vm["statistic"].as<std::string>());
  } catch (const cgal_wm::Error&) {
    throw Usage_error("detect: --statistic takes sign, informed or combined");
  }
  const std::string weights = vm["weights"].as<std::string>();
  if (weights != "adaptive" && weights != "decorrelating")
    throw Usage_error("detect: --weights takes adaptive or decorrelating");
  const auto suspects = vm["suspect"].as<std::vector<std::string>>();
  const std::string original_path = vm["original"].as<std::string>();

  Clock clock;
  const auto record = read_record_file(vm["record"].as<std::string>(), key);
  const Mesh original = read_mesh(original_path);
  cgal_wm::internal::check_input_mesh(original);
  const bool batch = suspects.size() > 1;
  // One suspect: its errors are the command's. Several: each is read when its turn comes, and
  // one that cannot be read or tested is reported and skipped.
  std::size_t dropped = 0;
  std::string repaired;
  Mesh first;
  std::vector<Kernel::Point_3> first_points;
  if (!batch) {
    first = read_suspect_mesh(suspects.front(), dropped, repaired, first_points);
    check_suspect(first, first_points);
  }
  Progress progress(vm.count("quiet") > 0, original.number_of_vertices());
  // The pyramid: read from --pyramid when that file exists, else built (and then saved there).
  const cgal_wm_cli::Pyramid_option pyramid(vm.count("pyramid") ? vm["pyramid"].as<std::string>() : std::string());
  using Detector = cgal_wm::Watermark_detector<Kernel>;
  auto detector = progress.step(pyramid.read() ? "reading the original's pyramid from " + pyramid.path()
                                               : "rebuilding the original's pyramid",
                                [&] {
                                  return pyramid.make<Kernel>([&](auto p) { return Detector(original, record, std::move(p)); },
                                                              [&] { return Detector(original, record); });
                                });
  pyramid.save(detector.pyramid());
  detector.set_statistic(statistic);
  detector.set_extraction_threads(jobs);
  detector.set_noise_adaptive_weights(weights == "adaptive");
  // a suspect read as a point set is tested as one
  auto detect = [&](const Mesh& mesh, const std::vector<Kernel::Point_3>& points) {
    return points.empty() ? detector.detect_copy(original, mesh, key, pfa, copy_options)
                          : detector.detect_point_set(points, key, pfa, copy_options);
  };
  if (!batch) {
    const auto d = progress.step("detecting", [&] { return detect(first, first_points); });
    if (vm.count("json")) {
      json j = detection_json(d, pfa, dropped);
      j["suspect_repairs"] = repaired.empty() ? json(nullptr) : json(repaired);
      j["suspect_point_set"] = !first_points.empty();
      j["informed_weights"] = weights;
      pyramid.add_to(j);
      j["seconds"] = clock.seconds();
      print_json(j);
    } else {
      print_detection(d, pfa, dropped, repaired);
    }
    return d.detected ? 0 : 1;
  }

  json results = json::array();
  std::size_t detected = 0, failed = 0;
  for (const auto& path : suspects) {
    json j;
    Clock one;
    try {
      dropped = 0;
      repaired.clear();
      std::vector<Kernel::Point_3> points;
      Mesh suspect = read_suspect_mesh(path, dropped, repaired, points);
      check_suspect(suspect, points);
      const auto d = progress.step("detecting " + path, [&] { return detect(suspect, points); });
      detected += d.detected ? 1 : 0;
      if (vm.count("json")) {
        j = detection_json(d, pfa, dropped);
        j["suspect_repairs"] = repaired.empty() ? json(nullptr) : json(repaired);
        j["suspect_point_set"] = !points.empty();
      } else {
        std::cout << path << ": ";
        print_detection(d, pfa, dropped, repaired);
      }
    } catch (const cgal_wm::Error& e) {
      ++failed;
      if (vm.count("json")) j["error"] = e.what();
      else std::cout << path << ": not tested: " << e.what() << "\n";
    }
    if (vm.count("json")) {
      j["suspect"] = path;
      j["seconds"] = one.seconds();
      results.push_back(j);
    }
  }
  if (vm.count("json")) {
    json j;
    j["original"] = original_path;
    j["suspects"] = suspects.size();
    j["suspects_detected"] = detected;
    j["suspects_not_tested"] = failed;
    j["informed_weights"] = weights;
    pyramid.add_to(j);
    j["results"] = results;
    j["seconds"] = clock.seconds();
    print_json(j);
  } else {
    std::cout << detected << " of " << suspects.size() << " suspects detected";
    if (failed) std::cout << ", " << failed << " not tested";
    std::cout << "\n";
  }
  return failed ? 3 : detected == suspects.size() ? 0 : 1;
}

int cmd_info(const std::vector<std::string>& args)
{
  const std::string usage = "cgal_wm info MESH [--json]";
  po::options_description o("info options");
  o.add_options()("mesh", po::value<std::string>()->required(), "the mesh")("json", "print one JSON object on stdout");
  po::positional_options_description pos;
  pos.add("mesh", 1);
  const auto vm = parse("info", args, o, pos, usage);
  Mesh m = read_mesh(vm["mesh"].as<std::string>());
  std::size_t border = 0;
  for (auto h : halfedges(m)) border += m.is_border(h) ? 1 : 0;
  auto fccmap = m.template add_property_map<Mesh::Face_index, std::size_t>("f:cc", 0).first;
  const std::size_t components = CGAL::Polygon_mesh_processing::connected_components(m, fccmap);
  std::string problem;
  try {
    check_watermarkable(m);
  } catch (const cgal_wm::Error& e) {
    problem = e.what();
  }
  const double diag = cgal_wm::bounding_box_diagonal(m), side = cgal_wm::largest_bounding_box_side(m);
  if (vm.count("json")) {
    json j;
    j["vertices"] = m.number_of_vertices();
    j["faces"] = m.number_of_faces();
    j["edges"] = m.number_of_edges();
    j["border_edges"] = border;
    j["closed"] = border == 0;
    j["connected_components"] = components;
    j["diagonal"] = std::isfinite(diag) ? json(diag) : json(nullptr);
    j["largest_side"] = std::isfinite(side) ? json(side) : json(nullptr);
    j["watermarkable"] = problem.empty();
    j["problem"] = problem.empty() ? json(nullptr) : json(problem);
    print_json(j);
  } else {
    std::cout << m.number_of_vertices() << " vertices, " << m.number_of_faces() << " faces, " << m.number_of_edges()
              << " edges, " << border << " border edges, " << components << " connected component(s)\n"
              << "bounding box: diagonal " << diag << ", largest side " << side << "\n"
              << (problem.empty() ? std::string("suitable for watermarking") : problem) << "\n";
  }
  return 0;
}

} // namespace

// The fuzz target of the option parsing (fuzz/fuzz_options.cpp) includes this file with
// CGAL_WM_MAIN defined to another name.
#ifndef CGAL_WM_MAIN
#define CGAL_WM_MAIN main
#endif

int CGAL_WM_MAIN(int argc, char** argv)
{
  // SIGINT, SIGTERM, SIGHUP and SIGQUIT remove the temporary files of an output being written
  cgal_wm::remove_temporary_files_on_signals();
  // detection and fingerprinting free and allocate again buffers of tens of megabytes: keep
  // freed memory in the heap rather than paying fresh pages for each (heap.h)
  cgal_wm::reuse_freed_memory();
  const std::string top = "usage: cgal_wm VERB ...\n"
                          "  embed   ORIGINAL OUTPUT --key-file FILE [...]   mark a copy\n"
                          "  detect  ORIGINAL SUSPECT... --key-file FILE --record FILE [...]   test copies (exit 0 = all detected)\n"
                          "  attack  NAME INPUT OUTPUT [--PARAMETER V ...] [--seed S]   damage a copy (attack --list)\n"
                          "  fingerprint ORIGINAL --keys FILE --out-dir DIR [--jobs N] [--shard I/N]   a marked copy per key\n"
                          "  info    MESH   describe a mesh\n"
                          "cgal_wm VERB --help for the options of a verb, cgal_wm --version for the version\n";
  if (argc < 2) {
    std::cerr << top;
    return 2;
  }
  const std::string verb = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  try {
    if (verb == "embed") return cmd_embed(args);
    if (verb == "detect") return cmd_detect(args);
    if (verb == "info") return cmd_info(args);
    if (verb == "attack") return cgal_wm_cli::attack_command(args);
    if (verb == "fingerprint") return cgal_wm_cli::fingerprint_command(args);
    if (verb == "--help" || verb == "-h" || verb == "help") {
      std::cout << top;
      return 0;
    }
    if (verb == "--version") {
      std::cout << "cgal_wm " << CGAL_WM_VERSION << " (record format " << cgal_wm::Watermark_record::current_version
                << ")\n";
      return 0;
    }
    std::cerr << "cgal_wm: unknown verb '" << verb << "' (embed, detect, attack, fingerprint or info; see cgal_wm --help)\n";
    return 2;
  } catch (const Help_shown&) {
    return 0;
  } catch (const Usage_error& e) {
    std::cerr << "cgal_wm " << e.what() << "\n";
    return 2;
  } catch (const cgal_wm::Error& e) {
    std::cerr << e.what() << "\n";
  } catch (const std::bad_alloc&) {
    std::cerr << "cgal_wm: out of memory\n";
  } catch (const std::exception& e) {
    std::cerr << "cgal_wm: " << e.what() << "\n";
  }
  return 3;
}
