// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// cgal_wm: the command-line tool. It parses arguments, calls the library and prints; every
// algorithm lives in include/cgal_wm. Run `cgal_wm --help` or `cgal_wm VERB --help`.

#include "attack_command.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/io.h>
#include <cgal_wm/metrics.h>
#include <cgal_wm/watermark.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Surface_mesh.h>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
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

// A usage error: exit status 2 with one line on stderr.
struct Usage_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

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

bool same_file(const std::string& a, const std::string& b)
{
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

void write_text_atomically(const std::string& path, const std::string& text)
{
  const fs::path target(path);
  fs::path tmp = target;
  tmp.replace_filename("." + target.filename().string() + ".tmp");
  {
    std::ofstream os(tmp, std::ios::binary);
    os << text;
    os.flush();
    if (!os) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw cgal_wm::Io_error("cgal_wm: cannot write '" + path + "'");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw cgal_wm::Io_error("cgal_wm: cannot move the output into place at '" + path + "'");
  }
}

po::variables_map parse(const std::string& verb, const std::vector<std::string>& args, po::options_description& opts,
                        const po::positional_options_description& pos, const std::string& usage)
{
  opts.add_options()("help,h", "show this help")("quiet,q", "no progress messages on stderr");
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(opts).positional(pos).run(), vm);
    if (vm.count("help")) {
      std::cout << "usage: " << usage << "\n\n" << opts << "\n";
      std::exit(0);
    }
    po::notify(vm);
  } catch (const po::error& e) {
    throw Usage_error(verb + ": " + e.what() + " (see cgal_wm " + verb + " --help)");
  }
  return vm;
}

Mesh read_mesh(const std::string& path)
{
  Mesh m;
  cgal_wm::read_triangle_mesh(path, m);
  return m;
}

int cmd_embed(const std::vector<std::string>& args)
{
  const std::string usage =
      "cgal_wm embed ORIGINAL OUTPUT --key KEY [--bits N | --message TEXT] [--strength A | --rms R] "
      "[--threshold T] [--coarse N] [--open-loop] [--record FILE] [--json]";
  po::options_description o("embed options");
  o.add_options()("original", po::value<std::string>()->required(), "the original mesh")(
      "output", po::value<std::string>()->required(), "the marked copy to write (format by extension)")(
      "key", po::value<std::string>()->required(), "the secret key")(
      "bits", po::value<std::size_t>(), "random watermark bits to embed (default 250)")(
      "message", po::value<std::string>(), "a text to embed instead of random bits (UTF-8, at most 255 bytes)")(
      "strength", po::value<double>()->default_value(0.08), "alpha: offsets are alpha x shortest coarse edge")(
      "rms", po::value<double>(), "distortion budget: RMS vertex displacement / bounding-box diagonal")(
      "threshold", po::value<double>()->default_value(0.03), "T: minimum coarse edge, in units of the largest side")(
      "coarse", po::value<std::size_t>(), "the watermark level in vertices (default: searched)")(
      "open-loop", "the paper's open-loop embedding instead of the closed loop")(
      "record", po::value<std::string>(), "the record file (default: OUTPUT.wmrec)")(
      "json", "print one JSON object on stdout");
  po::positional_options_description pos;
  pos.add("original", 1).add("output", 1);
  const auto vm = parse("embed", args, o, pos, usage);
  if (vm.count("bits") && vm.count("message")) throw Usage_error("embed: --bits and --message exclude each other");

  const std::string original = vm["original"].as<std::string>(), output = vm["output"].as<std::string>();
  const std::string record_path = vm.count("record") ? vm["record"].as<std::string>() : output + ".wmrec";
  if (same_file(original, output)) throw Usage_error("embed: OUTPUT is the ORIGINAL; refusing to overwrite it");
  if (same_file(record_path, original) || same_file(record_path, output))
    throw Usage_error("embed: the record file would overwrite a mesh");

  cgal_wm::Embedding_options opt;
  if (vm.count("bits")) opt.bits = vm["bits"].as<std::size_t>();
  opt.strength = vm["strength"].as<double>();
  if (vm.count("rms")) opt.target_rms = vm["rms"].as<double>();
  opt.threshold = vm["threshold"].as<double>();
  if (vm.count("coarse")) opt.coarse_vertices = vm["coarse"].as<std::size_t>();
  opt.closed_loop = !vm.count("open-loop");
  if (opt.bits == 0) throw Usage_error("embed: --bits must be positive");

  Clock clock;
  const Mesh mesh = read_mesh(original);
  Progress progress(vm.count("quiet") > 0, mesh.number_of_vertices());
  const auto embedder = progress.step("building the pyramid", [&] { return cgal_wm::Watermark_embedder<Kernel>(mesh, opt); });
  const std::string key = vm["key"].as<std::string>();
  const auto result = progress.step("embedding", [&] {
    return vm.count("message") ? embedder.embed_message(key, vm["message"].as<std::string>()) : embedder.embed(key);
  });
  Mesh marked = mesh;
  cgal_wm::set_positions(marked, result.positions);
  const auto dist = progress.step("measuring the distortion", [&] { return cgal_wm::surface_distance(mesh, marked); });

  cgal_wm::write_mesh_atomically(output, marked);
  std::ostringstream rec;
  cgal_wm::write_record(rec, result.record);
  write_text_atomically(record_path, rec.str());

  const auto& r = result.record;
  if (vm.count("json")) {
    json j;
    j["output"] = output;
    j["record"] = record_path;
    j["bits"] = r.bits;
    j["requested_bits"] = r.requested_bits;
    j["marked_vertices"] = r.marked.size();
    j["coarse_vertices"] = r.level;
    j["vertices"] = r.vertices;
    j["loop"] = r.closed_loop ? "closed" : "open";
    j["message_bytes"] = r.message_bytes;
    j["rms"] = dist.rms;
    j["max"] = dist.max;
    j["vertex_rms"] = r.rms;
    j["vertex_max"] = r.max;
    j["unattacked_correlation"] = result.unattacked_correlation;
    j["seconds"] = clock.seconds();
    std::cout << j.dump() << std::endl;
  } else {
    std::cout << "embedded " << r.bits << " of " << r.requested_bits << " bits"
              << (r.message_bytes ? " (a " + std::to_string(r.message_bytes) + "-byte message)" : std::string())
              << " in " << r.marked.size() << " vertices of level " << r.level << " (" << (r.closed_loop ? "closed" : "open")
              << " loop)\n"
              << "distortion: RMS " << dist.rms << ", max " << dist.max << " of the bounding-box diagonal\n"
              << "wrote " << output << " and " << record_path << " in " << clock.seconds() << " s\n";
  }
  return 0;
}

int cmd_detect(const std::vector<std::string>& args)
{
  const std::string usage = "cgal_wm detect ORIGINAL SUSPECT --key KEY --record FILE [--max-pfa P] [--json]";
  po::options_description o("detect options");
  o.add_options()("original", po::value<std::string>()->required(), "the original (unmarked) mesh")(
      "suspect", po::value<std::string>()->required(), "the mesh to test")("key", po::value<std::string>()->required(),
                                                                           "the secret key")(
      "record", po::value<std::string>()->required(), "the record written by embed")(
      "max-pfa", po::value<double>()->default_value(1e-6), "false-positive rate of the decision")(
      "no-registration", "do not register the suspect onto the original")(
      "no-resampling", "do not resample a suspect whose connectivity differs (it is then refused)")(
      "json", "print one JSON object on stdout");
  po::positional_options_description pos;
  pos.add("original", 1).add("suspect", 1);
  const auto vm = parse("detect", args, o, pos, usage);
  cgal_wm::Copy_detection_options copy_options;
  copy_options.registration = !vm.count("no-registration");
  copy_options.resampling = !vm.count("no-resampling");
  const double pfa = vm["max-pfa"].as<double>();
  if (!(pfa > 0. && pfa < 1.)) throw Usage_error("detect: --max-pfa must lie in (0, 1)");

  Clock clock;
  const std::string record_path = vm["record"].as<std::string>();
  std::ifstream rs(record_path);
  if (!rs) throw cgal_wm::Io_error("cgal_wm: cannot read the record '" + record_path + "'");
  const auto record = cgal_wm::read_record(rs);
  const Mesh original = read_mesh(vm["original"].as<std::string>());
  const Mesh suspect = read_mesh(vm["suspect"].as<std::string>());
  Progress progress(vm.count("quiet") > 0, original.number_of_vertices());
  const auto detector =
      progress.step("rebuilding the original's pyramid", [&] { return cgal_wm::Watermark_detector<Kernel>(original, record); });
  const auto d = progress.step("detecting", [&] {
    return detector.detect_copy(original, suspect, vm["key"].as<std::string>(), pfa, copy_options);
  });

  if (vm.count("json")) {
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
    j["stage_seconds"] = {{"registration", d.registration_seconds},
                          {"resampling", d.resampling_seconds},
                          {"extraction", d.extraction_seconds}};
    j["seconds"] = clock.seconds();
    std::cout << j.dump() << std::endl;
  } else {
    std::cout << (d.detected ? "DETECTED" : "not detected") << ": correlation " << d.correlation << " over " << d.bits
              << " bits (" << d.erased << " erased), p-value " << d.p_value << ", threshold " << d.threshold
              << " at false-positive rate " << pfa << "\n";
    if (d.registered) std::cout << "registered: scale " << d.transform.scale << ", residual " << d.registration_residual << "\n";
    if (d.resampled)
      std::cout << "resampled: " << d.matched << " vertices matched, " << d.projected << " projected, " << d.missing
                << " missing\n";
    if (d.has_message)
      std::cout << (d.message_valid ? "message: " + d.message : std::string("message: unreadable (CRC mismatch)")) << "\n";
  }
  return d.detected ? 0 : 1;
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
    cgal_wm::internal::check_input_mesh(m);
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
    j["diagonal"] = diag;
    j["largest_side"] = side;
    j["watermarkable"] = problem.empty() && m.number_of_vertices() >= 64;
    j["problem"] = problem.empty() ? json(nullptr) : json(problem);
    std::cout << j.dump() << std::endl;
  } else {
    std::cout << m.number_of_vertices() << " vertices, " << m.number_of_faces() << " faces, " << m.number_of_edges()
              << " edges, " << border << " border edges, " << components << " connected component(s)\n"
              << "bounding box: diagonal " << diag << ", largest side " << side << "\n"
              << (problem.empty() ? std::string("suitable for watermarking") : problem) << "\n";
  }
  return 0;
}

} // namespace

int main(int argc, char** argv)
{
  const std::string top = "usage: cgal_wm VERB ...\n"
                          "  embed   ORIGINAL OUTPUT --key KEY [...]   mark a copy\n"
                          "  detect  ORIGINAL SUSPECT --key KEY --record FILE [...]   test a copy (exit 0 = detected)\n"
                          "  attack  NAME INPUT OUTPUT [--PARAMETER V ...] [--seed S]   damage a copy (attack --list)\n"
                          "  info    MESH   describe a mesh\n"
                          "cgal_wm VERB --help for the options of a verb\n";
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
    if (verb == "--help" || verb == "-h" || verb == "help") {
      std::cout << top;
      return 0;
    }
    std::cerr << "cgal_wm: unknown verb '" << verb << "'\n" << top;
    return 2;
  } catch (const Usage_error& e) {
    std::cerr << "cgal_wm " << e.what() << "\n";
  } catch (const cgal_wm::Error& e) {
    std::cerr << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "cgal_wm: " << e.what() << "\n";
  }
  return 3;
}
