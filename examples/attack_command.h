// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
//
// The `cgal_wm attack` verb: runs one attack of the library's registry (attacks/registry.h)
// by name. It parses and checks the arguments, calls the library and writes the result
// atomically; a soup result is written through CGAL's polygon-soup writer.
#ifndef CGAL_WM_EXAMPLES_ATTACK_COMMAND_H
#define CGAL_WM_EXAMPLES_ATTACK_COMMAND_H

#include <cgal_wm/attacks/registry.h>
#include <cgal_wm/io.h>
#include <cgal_wm/metrics.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Surface_mesh.h>

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace cgal_wm_cli {

using Attack_mesh = CGAL::Surface_mesh<CGAL::Exact_predicates_inexact_constructions_kernel::Point_3>;

inline const char* attack_usage()
{
  return "usage: cgal_wm attack NAME INPUT OUTPUT [--PARAMETER VALUE ...] [--seed S] [--json]\n"
         "       cgal_wm attack --list      names, parameters, defaults and ranges\n";
}

// Prints every registered attack with its parameters.
inline void list_attacks(std::ostream& os)
{
  for (const auto& a : cgal_wm::attack_registry<Attack_mesh>()) {
    os << a.name << (a.seeded ? " (seeded)" : "") << ": " << a.description << "\n";
    for (const auto& p : a.parameters) {
      os << "    --" << p.name << " ";
      if (!p.choices.empty()) {
        for (std::size_t i = 0; i < p.choices.size(); ++i) os << (i ? "|" : "") << p.choices[i];
        os << " (default " << p.choices[std::size_t(p.default_value)] << ")";
      } else {
        os << (p.integer ? "N" : "X") << " in [" << p.min << ", " << p.max << "] (default " << p.default_value << ")";
      }
      os << "  " << p.description << "\n";
    }
  }
}

// A whole-string number; false for anything else (empty, trailing text, not finite).
inline bool parse_number(const std::string& s, double& out)
{
  if (s.empty() || std::isspace(static_cast<unsigned char>(s[0]))) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s.c_str(), &end);
  return errno == 0 && end == s.c_str() + s.size() && std::isfinite(out);
}

struct Attack_request {
  std::string name, input, output;
  cgal_wm::Attack_arguments args;
  std::uint64_t seed = 1;
  bool json = false;
};

// The library's message without its "cgal_wm: " prefix (the command adds its own).
inline std::string library_message(const std::exception& e)
{
  const std::string w = e.what(), prefix = "cgal_wm: ";
  return w.compare(0, prefix.size(), prefix) == 0 ? w.substr(prefix.size()) : w;
}

struct Attack_usage_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The value of `--name` for `attack`: a choice's index or a checked number.
inline double parameter_value(const cgal_wm::Attack<Attack_mesh>& attack, const std::string& name, const std::string& text)
{
  for (const auto& p : attack.parameters) {
    if (p.name != name) continue;
    if (!p.choices.empty()) {
      for (std::size_t i = 0; i < p.choices.size(); ++i)
        if (p.choices[i] == text) return double(i);
      throw Attack_usage_error("attack: --" + name + " takes one of " + [&] {
        std::string s;
        for (const auto& c : p.choices) s += (s.empty() ? "" : ", ") + c;
        return s;
      }() + ", got '" + text + "'");
    }
    double v = 0.;
    if (!parse_number(text, v)) throw Attack_usage_error("attack: --" + name + " takes a number, got '" + text + "'");
    return v;
  }
  throw Attack_usage_error("attack: " + attack.name + " has no parameter --" + name + " (see cgal_wm attack --list)");
}

inline Attack_request parse_attack_request(const std::vector<std::string>& args)
{
  Attack_request r;
  std::vector<std::string> positional;
  std::vector<std::pair<std::string, std::string>> named;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--json") {
      r.json = true;
    } else if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      if (i + 1 >= args.size()) throw Attack_usage_error("attack: " + a + " needs a value");
      named.emplace_back(a.substr(2), args[++i]);
    } else if (!a.empty() && a[0] == '-' && a.size() > 1) {
      throw Attack_usage_error("attack: unknown option '" + a + "'");
    } else {
      positional.push_back(a);
    }
  }
  if (positional.size() != 3) throw Attack_usage_error("attack: takes NAME INPUT OUTPUT (see cgal_wm attack --help)");
  r.name = positional[0];
  r.input = positional[1];
  r.output = positional[2];
  const cgal_wm::Attack<Attack_mesh>* attack = nullptr;
  try {
    attack = &cgal_wm::find_attack<Attack_mesh>(r.name);
  } catch (const cgal_wm::Error& e) {
    throw Attack_usage_error("attack: " + library_message(e));
  }
  for (const auto& [name, text] : named) {
    if (name == "seed") {
      if (text.empty() || text.size() > 19 || text.find_first_not_of("0123456789") != std::string::npos)
        throw Attack_usage_error("attack: --seed takes a non-negative integer below 10^19, got '" + text + "'");
      r.seed = std::stoull(text);
    } else {
      if (r.args.count(name)) throw Attack_usage_error("attack: --" + name + " given twice");
      r.args[name] = parameter_value(*attack, name, text);
    }
  }
  try {
    cgal_wm::complete_arguments(*attack, r.args); // range checks before anything is read
  } catch (const cgal_wm::Error& e) {
    throw Attack_usage_error("attack: " + library_message(e));
  }
  return r;
}

// Writes `soup` to `path` (format by extension) atomically, as every output of the command.
template <typename Point>
void write_soup_atomically(const std::string& path, const cgal_wm::Triangle_soup<Point>& soup)
{
  cgal_wm::write_polygon_soup_atomically(path, soup.points, soup.triangles);
}

inline int run_attack_request(const Attack_request& r)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(r.output, ec) && fs::exists(r.input, ec) && fs::equivalent(r.input, r.output, ec))
    throw Attack_usage_error("attack: OUTPUT is the INPUT; refusing to overwrite it");
  Attack_mesh in;
  cgal_wm::read_triangle_mesh(r.input, in);
  const auto& attack = cgal_wm::find_attack<Attack_mesh>(r.name);
  cgal_wm::check_output_path(r.output, true); // before the work, which can take minutes
  const auto out = cgal_wm::run_attack(attack, in, r.args, r.seed);
  nlohmann::json j;
  j["attack"] = r.name;
  j["output"] = r.output;
  j["seed"] = r.seed;
  for (const auto& [name, v] : cgal_wm::complete_arguments(attack, r.args)) {
    const std::string& k = name; // a structured binding cannot be captured before C++20
    const auto& p = *std::find_if(attack.parameters.begin(), attack.parameters.end(),
                                  [&](const cgal_wm::Attack_parameter& q) { return q.name == k; });
    j["parameters"][k] = !p.choices.empty() ? nlohmann::json(p.choices[std::size_t(v)])
                         : p.integer       ? nlohmann::json(static_cast<long long>(v))
                                           : nlohmann::json(v);
  }
  j["soup"] = out.is_soup;
  if (out.is_soup) {
    write_soup_atomically(r.output, out.soup);
    j["vertices"] = out.soup.points.size();
    j["faces"] = out.soup.triangles.size();
  } else {
    cgal_wm::write_mesh_atomically(r.output, out.mesh);
    j["vertices"] = out.mesh.number_of_vertices();
    j["faces"] = out.mesh.number_of_faces();
  }
  if (r.json) {
    std::cout << j.dump() << std::endl;
  } else {
    std::cout << "wrote " << r.output << ": " << r.name << ", " << j["vertices"] << " vertices, " << j["faces"]
              << (out.is_soup ? " triangles (a triangle soup)\n" : " faces\n");
  }
  return 0;
}

// `cgal_wm attack ...`: 0 on success, 2 on a usage error, 3 on any other error, with one
// line on stderr; nothing is written on error.
inline int attack_command(const std::vector<std::string>& args)
{
  try {
    if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
      std::cout << attack_usage() << "\n";
      list_attacks(std::cout);
      return 0;
    }
    if (args.size() == 1 && args[0] == "--list") {
      list_attacks(std::cout);
      return 0;
    }
    return run_attack_request(parse_attack_request(args));
  } catch (const Attack_usage_error& e) {
    std::cerr << "cgal_wm " << e.what() << "\n";
    return 2;
  } catch (const cgal_wm::Error& e) {
    std::cerr << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "cgal_wm: " << e.what() << "\n";
    return 3;
  }
}

} // namespace cgal_wm_cli

#endif // CGAL_WM_EXAMPLES_ATTACK_COMMAND_H
