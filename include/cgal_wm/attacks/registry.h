// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_ATTACKS_REGISTRY_H
#define CGAL_WM_ATTACKS_REGISTRY_H

/// \file attacks/registry.h
/// Every attack by name, with its parameters (default, range) and the function that runs it:
/// what `cgal_wm attack` and the robustness table share. Parameters are numbers; a choice
/// (crop side, subdivision scheme, format) is the index of one of its named values, and the
/// names are what the command line takes.

#include <cgal_wm/attacks.h>
#include <cgal_wm/metrics.h>
#include <cgal_wm/similarity.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_attacks
/// A parameter of a registered attack.
struct Attack_parameter {
  /// Name, as on the command line without the leading `--`.
  std::string name;
  /// One line of description.
  std::string description;
  /// Default value (for a choice: the index of the default name).
  double default_value = 0.;
  /// Closed range of accepted values: the smallest ...
  double min = 0.;
  /// ... and the largest.
  double max = 0.;
  /// The value must be an integer (always true for a choice).
  bool integer = false;
  /// The names of a choice's values, in index order; empty for a number.
  std::vector<std::string> choices;
};

/// \ingroup cgal_wm_attacks
/// Values of an attack's parameters by name.
using Attack_arguments = std::map<std::string, double>;

/// \ingroup cgal_wm_attacks
/// What an attack produced: a face graph, or (when `is_soup`) a triangle soup.
template <typename TriangleMesh>
struct Attack_outcome {
  /// The point type of the mesh.
  using Point = typename boost::property_traits<
      typename boost::property_map<TriangleMesh, CGAL::vertex_point_t>::const_type>::value_type;
  /// The attacked mesh (empty when `is_soup`).
  TriangleMesh mesh;
  /// The output is a triangle soup (vertex clustering, STL conversion).
  bool is_soup = false;
  /// The soup, when `is_soup`.
  Triangle_soup<Point> soup;
};

/// \ingroup cgal_wm_attacks
/// A registered attack.
template <typename TriangleMesh>
struct Attack {
  /// The name (`cgal_wm attack NAME`).
  std::string name;
  /// One line: what it does and where it comes from.
  std::string description;
  /// Its parameters, in display order.
  std::vector<Attack_parameter> parameters;
  /// It draws random numbers from the seed.
  bool seeded = false;
  /// Runs the attack on `mesh` (in place; a soup attack fills `out.soup` instead) with
  /// complete, checked arguments.
  std::function<void(TriangleMesh& mesh, const Attack_arguments& args, std::uint64_t seed, Attack_outcome<TriangleMesh>& out)>
      run;
};

namespace internal {

template <typename T>
auto collect_garbage_if_any(T& t, int) -> decltype(t.collect_garbage(), void())
{
  t.collect_garbage();
}
template <typename T>
void collect_garbage_if_any(T&, long)
{
}

inline Attack_parameter real_parameter(const std::string& name, const std::string& what, double def, double lo, double hi)
{
  return Attack_parameter{name, what, def, lo, hi, false, {}};
}
inline Attack_parameter integer_parameter(const std::string& name, const std::string& what, double def, double lo,
                                          double hi)
{
  return Attack_parameter{name, what, def, lo, hi, true, {}};
}
inline Attack_parameter choice_parameter(const std::string& name, const std::string& what, std::size_t def,
                                         std::vector<std::string> choices)
{
  return Attack_parameter{name, what, double(def), 0., double(choices.size() - 1), true, std::move(choices)};
}

// A seeded attack of the one number `p`: `apply(mesh, value, seed)`.
template <typename TM, typename Apply>
Attack<TM> seeded_attack(const std::string& name, const std::string& description, const Attack_parameter& p,
                         Apply apply)
{
  const std::string key = p.name;
  return {name, description, {p}, true,
          [key, apply](TM& m, const Attack_arguments& a, std::uint64_t s, Attack_outcome<TM>&) { apply(m, a.at(key), s); }};
}

// A deterministic filter of the number `p` and a detail factor (0 filters, 2 enhances):
// `apply(mesh, value, factor)`.
template <typename TM, typename Apply>
Attack<TM> detail_factor_attack(const std::string& name, const std::string& description, const Attack_parameter& p,
                                Apply apply)
{
  const std::string key = p.name;
  return {name, description, {p, real_parameter("factor", "detail factor", 0., 0., 10.)}, false,
          [key, apply](TM& m, const Attack_arguments& a, std::uint64_t, Attack_outcome<TM>&) {
            apply(m, a.at(key), a.at("factor"));
          }};
}

// The rows of the paper's Table 1 that are not also pipeline operations.
template <typename TM>
void register_paper_attacks(std::vector<Attack<TM>>& r)
{
  using A = Attack_arguments;
  using O = Attack_outcome<TM>;
  r.push_back({"reorder", "vertices stored in a random order (paper: vertex reorder)", {}, true,
               [](TM& m, const A&, std::uint64_t s, O&) { m = reorder_vertices(m, s); }});
  r.push_back(seeded_attack<TM>("noise", "uniform noise per coordinate, fraction of the largest bounding-box side (paper: 0.0045)",
                                 real_parameter("amplitude", "noise amplitude / largest side", 0.0045, 0., 1.),
                                 [](TM& m, double v, std::uint64_t s) { add_uniform_noise(m, v, s); }));
  r.push_back({"second-mark",
               "a second owner's mark by another key (paper: 250 bits, alpha 0.08, same level = type B; "
               "350 bits, alpha 0.04, level 0.0625 = type A)",
               {integer_parameter("bits", "bits of the second mark", 250, 16, 4096),
                real_parameter("strength", "its strength alpha", 0.08, 1e-4, 1.),
                real_parameter("level", "its level / vertex count (0: searched, as the owner's)", 0., 0., 0.5)},
               true, [](TM& m, const A& a, std::uint64_t s, O&) {
                 add_second_watermark(m, "second-owner-" + std::to_string(s), std::size_t(a.at("bits")),
                                      a.at("strength"), a.at("level"));
               }});
  r.push_back(detail_factor_attack<TM>(
      "relax", "Guskov relaxation sweeps, then details scaled (paper: 15 steps, factor 0 = single-resolution "
               "filtering, 2 = enhancement)",
      integer_parameter("steps", "relaxation sweeps", 15, 1, 1000),
      [](TM& m, double steps, double factor) { relaxation_filter(m, unsigned(steps), factor); }));
  r.push_back(detail_factor_attack<TM>(
      "multires", "details of the attacker's own pyramid scaled (paper: levels 0.1875 N < n <= N, factor 0 = "
                  "filtering, 2 = enhancement)",
      real_parameter("coarse", "coarsest level / vertex count", 0.1875, 0.01, 0.99),
      [](TM& m, double coarse, double factor) { multiresolution_filter(m, coarse, factor); }));
  r.push_back({"similarity", "random rotation, uniform scale and translation (paper: similarity transform)",
               {real_parameter("translation", "translation range / diagonal", 10., 0., 1e6),
                real_parameter("min-scale", "smallest scale", 0.1, 1e-6, 1e6),
                real_parameter("max-scale", "largest scale", 10., 1e-6, 1e6)},
               true, [](TM& m, const A& a, std::uint64_t s, O&) {
                 if (a.at("min-scale") > a.at("max-scale")) throw Error("cgal_wm: min-scale exceeds max-scale");
                 apply_similarity(m, random_similarity(s, a.at("translation") * bounding_box_diagonal(m),
                                                       a.at("min-scale"), a.at("max-scale")));
               }});
  r.push_back({"combined",
               "the paper's combined chain: second mark (250 bits, alpha 0.08), reorder, half-edge simplification "
               "to 1/2, noise 0.002 of the largest side, one relaxation step, crop of a quarter at x+, similarity",
               {}, true, [](TM& m, const A&, std::uint64_t s, O&) {
                 add_second_watermark(m, "second-owner-" + std::to_string(s), 250, 0.08);
                 m = reorder_vertices(m, s);
                 simplify(m, 0.5);
                 add_uniform_noise(m, 0.002, s + 1);
                 relaxation_filter(m, 1, 0.);
                 crop(m, Crop_side::x_max, 0.25);
                 collect_garbage_if_any(m, 0);
                 apply_similarity(m, random_similarity(s + 2, 10. * bounding_box_diagonal(m)));
               }});
}

// Wang, Lavoue, Denis and Baskurt's benchmark (SMI 2010), with its parameters as defaults.
template <typename TM>
void register_benchmark_attacks(std::vector<Attack<TM>>& r)
{
  using A = Attack_arguments;
  using O = Attack_outcome<TM>;
  r.push_back(seeded_attack<TM>("centroid-noise", "uniform noise per coordinate, fraction of the mean vertex-centroid "
                                                   "distance (benchmark: 0.0005 to 0.005)",
                                 real_parameter("amplitude", "noise amplitude / mean centroid distance", 0.005, 0., 1.),
                                 [](TM& m, double v, std::uint64_t s) { add_centroid_noise(m, v, s); }));
  r.push_back({"laplacian",
               "uniform Laplacian smoothing v += lambda (mean of neighbours - v) (benchmark: lambda 0.03, 5 to 50 "
               "iterations; pipelines: 0.5 x 15)",
               {real_parameter("lambda", "step", 0.03, 0., 1.), integer_parameter("iterations", "steps", 10, 1, 10000)},
               false, [](TM& m, const A& a, std::uint64_t, O&) {
                 laplacian_smooth(m, a.at("lambda"), unsigned(a.at("iterations")));
               }});
  r.push_back({"quantize", "coordinates rounded on a 2^bits grid over the bounding box (benchmark: 11 to 7 bits)",
               {integer_parameter("bits", "bits per coordinate", 8, 1, 30)}, false,
               [](TM& m, const A& a, std::uint64_t, O&) { quantize_coordinates(m, unsigned(a.at("bits"))); }});
  r.push_back({"subdivide", "subdivision steps (benchmark: one step of midpoint, sqrt3 and loop)",
               {choice_parameter("scheme", "subdivision scheme", 2, {"midpoint", "sqrt3", "loop"}),
                integer_parameter("steps", "steps", 1, 1, 4)},
               false, [](TM& m, const A& a, std::uint64_t, O&) {
                 subdivide(m, Subdivision_scheme(int(a.at("scheme"))), unsigned(a.at("steps")));
               }});
  r.push_back({"simplify", "QEM half-edge collapses keeping a fraction of the vertices (paper: type A, 0.125)",
               {real_parameter("keep", "fraction of the vertices kept", 0.125, 0.001, 1.)}, false,
               [](TM& m, const A& a, std::uint64_t, O&) { simplify(m, a.at("keep")); }});
  r.push_back({"simplify-lt",
               "full-edge collapses to Lindstrom-Turk points (paper: type B, 0.23 kept; benchmark: 0.9 to 0.1 kept)",
               {real_parameter("keep", "fraction of the vertices kept", 0.23, 0.001, 1.)}, false,
               [](TM& m, const A& a, std::uint64_t, O&) {
                 simplify(m, a.at("keep"), Simplification_placement::lindstrom_turk);
               }});
}

// What modelling and processing pipelines do to a mesh.
template <typename TM>
void register_pipeline_attacks(std::vector<Attack<TM>>& r)
{
  using A = Attack_arguments;
  using O = Attack_outcome<TM>;
  r.push_back({"taubin", "Taubin lambda|mu smoothing, uniform weights (10 and 30 steps)",
               {integer_parameter("steps", "lambda-mu pairs", 10, 1, 10000), real_parameter("lambda", "lambda", 0.5, 1e-3, 1.),
                real_parameter("mu", "mu (negative, |mu| > lambda)", -0.53, -1., -1e-3)},
               false, [](TM& m, const A& a, std::uint64_t, O&) {
                 taubin_smooth(m, unsigned(a.at("steps")), a.at("lambda"), a.at("mu"));
               }});
  r.push_back({"cotangent",
               "cotangent-weighted Laplacian smoothing, weights recomputed every step (MeshLab's cotangent "
               "smoothing: about lambda 0.9, 3 steps)",
               {real_parameter("lambda", "step", 0.9, 0., 1.), integer_parameter("iterations", "steps", 3, 1, 10000)},
               false, [](TM& m, const A& a, std::uint64_t, O&) {
                 cotangent_smooth(m, a.at("lambda"), unsigned(a.at("iterations")));
               }});
  r.push_back({"remesh", "isotropic remeshing (CGAL) to a multiple of the mean edge length",
               {real_parameter("edge-length", "target / mean edge length", 1., 0.1, 10.),
                integer_parameter("iterations", "remeshing iterations", 3, 1, 20)},
               false, [](TM& m, const A& a, std::uint64_t, O&) {
                 remesh_isotropically(m, a.at("edge-length"), unsigned(a.at("iterations")));
               }});
  r.push_back({"cluster", "vertex-clustering decimation; the output is a (non-manifold) triangle soup",
               {real_parameter("cell", "cell side / diagonal", 0.01, 1e-4, 0.5)}, false,
               [](TM& m, const A& a, std::uint64_t, O& o) {
                 o.soup = cluster_vertices(m, a.at("cell"));
                 o.is_soup = true;
               }});
  r.push_back({"crop", "removes a slab of the bounding box from one side (paper: a quarter)",
               {choice_parameter("side", "side of the bounding box", 1, {"x-", "x+", "y-", "y+", "z-", "z+"}),
                real_parameter("fraction", "fraction of the extent removed", 0.25, 0., 0.99)},
               false, [](TM& m, const A& a, std::uint64_t, O&) {
                 crop(m, Crop_side(int(a.at("side"))), a.at("fraction"));
               }});
  r.push_back(seeded_attack<TM>("crop-ball", "removes a ball around a random vertex holding a fraction of the vertices",
                                 real_parameter("fraction", "fraction of the vertices inside the ball", 0.25, 0., 0.99),
                                 [](TM& m, double v, std::uint64_t s) { crop_ball(m, v, s); }));
  r.push_back(seeded_attack<TM>("gaussian-noise", "Gaussian noise per coordinate, sigma as a fraction of the diagonal",
                                 real_parameter("sigma", "standard deviation / diagonal", 0.001, 0., 1.),
                                 [](TM& m, double v, std::uint64_t s) { add_gaussian_noise(m, v, s); }));
  r.push_back({"convert", "round trip through a file format (stl: binary floats, vertices welded again, a soup)",
               {choice_parameter("format", "format", 0, {"obj", "ply", "stl"}),
                integer_parameter("digits", "significant digits (obj, ply)", 6, 1, 17)},
               false, [](TM& m, const A& a, std::uint64_t, O& o) {
                 const int f = int(a.at("format"));
                 if (f == 2) {
                   o.soup = convert_through_stl(m);
                   o.is_soup = true;
                 } else {
                   convert_through_format(m, f == 0 ? Text_mesh_format::obj : Text_mesh_format::ply, int(a.at("digits")));
                 }
               }});
}

} // namespace internal

/// \ingroup cgal_wm_attacks
/// Every registered attack: the paper's Table 1, Wang et al.'s benchmark and the pipelines'
/// operations, in that order. Built once per mesh type.
/// \tparam TriangleMesh a model of `MutableFaceGraph` with an internal point map, copyable
template <typename TriangleMesh>
const std::vector<Attack<TriangleMesh>>& attack_registry()
{
  static const std::vector<Attack<TriangleMesh>> r = [] {
    std::vector<Attack<TriangleMesh>> v;
    internal::register_paper_attacks(v);
    internal::register_benchmark_attacks(v);
    internal::register_pipeline_attacks(v);
    return v;
  }();
  return r;
}

/// \ingroup cgal_wm_attacks
/// The attack called `name`.
/// \throws Error if there is none.
template <typename TriangleMesh>
const Attack<TriangleMesh>& find_attack(const std::string& name)
{
  for (const auto& a : attack_registry<TriangleMesh>())
    if (a.name == name) return a;
  throw Error("cgal_wm: unknown attack '" + name + "' (see cgal_wm attack --list)");
}

/// \ingroup cgal_wm_attacks
/// `given` checked against the parameters of `attack` and completed with their defaults.
/// \throws Error on an unknown parameter, a value that is not finite, outside its range, or
///   not an integer where one is required.
template <typename TriangleMesh>
Attack_arguments complete_arguments(const Attack<TriangleMesh>& attack, const Attack_arguments& given)
{
  Attack_arguments out;
  for (const auto& p : attack.parameters) out[p.name] = p.default_value;
  for (const auto& [given_name, value] : given) {
    const std::string& name = given_name; // a structured binding cannot be captured before C++20
    const auto it = std::find_if(attack.parameters.begin(), attack.parameters.end(),
                                 [&](const Attack_parameter& p) { return p.name == name; });
    if (it == attack.parameters.end())
      throw Error("cgal_wm: attack '" + attack.name + "' has no parameter '" + name + "'");
    if (!std::isfinite(value) || value < it->min || value > it->max || (it->integer && value != std::floor(value))) {
      std::ostringstream os;
      os << "cgal_wm: " << attack.name << " --" << name << " takes " << (it->integer ? "an integer" : "a number")
         << " in [" << it->min << ", " << it->max << "]";
      throw Error(os.str());
    }
    out[name] = value;
  }
  return out;
}

/// \ingroup cgal_wm_attacks
/// Runs `attack` on a copy of `input` with `given` (checked and completed by
/// `complete_arguments()`) and `seed`. A mesh result has its removed elements collected.
/// \throws Error on bad arguments or when the attack fails.
template <typename TriangleMesh>
Attack_outcome<TriangleMesh> run_attack(const Attack<TriangleMesh>& attack, const TriangleMesh& input,
                                        const Attack_arguments& given, std::uint64_t seed)
{
  const Attack_arguments args = complete_arguments(attack, given);
  Attack_outcome<TriangleMesh> out;
  out.mesh = input;
  attack.run(out.mesh, args, seed, out);
  if (out.is_soup) {
    clear(out.mesh);
  } else {
    internal::collect_garbage_if_any(out.mesh, 0);
    if (faces(out.mesh).first == faces(out.mesh).second) throw Error("cgal_wm: nothing is left of the mesh");
  }
  return out;
}

} // namespace cgal_wm

#endif // CGAL_WM_ATTACKS_REGISTRY_H
