// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_ATTACKS_H
#define CGAL_WM_ATTACKS_H

/// \file attacks.h
/// Attacks a watermark has to survive, as library functions with explicit parameters and a
/// seed, so that robustness figures can be reproduced. Single-resolution filtering is
/// `relax_mesh()` (relaxation.h) and multiresolution filtering `scale_details()` (pyramid.h).

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/collapse_policies.h>
#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/random.h>
#include <cgal_wm/similarity.h>

#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_ratio_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/boost/graph/Euler_operations.h>

#include <CGAL/Bbox_3.h>
#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_attacks Attacks

/// \ingroup cgal_wm_attacks
/// Adds independent uniform noise in `[-amplitude, amplitude] * largest_side` to every
/// coordinate of every vertex, where `largest_side` is the largest side of the mesh's
/// bounding box (the paper's noise attack uses `amplitude = 0.0045`). The noise is drawn from
/// `Keyed_generator(seed)`, vertex by vertex in the order of `vertices(tm)`, x then y then z.
/// \param np optional named parameters: `vertex_point_map` (default: internal point map).
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void add_uniform_noise(TriangleMesh& tm, double amplitude, std::uint64_t seed,
                       const NamedParameters& np = CGAL::parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                              get_property_map(CGAL::vertex_point, tm));
  using Point = typename boost::property_traits<decltype(vpm)>::value_type;
  CGAL::Bbox_3 bb;
  for (auto v : vertices(tm)) bb += get(vpm, v).bbox();
  const double a = amplitude * std::max({bb.xmax() - bb.xmin(), bb.ymax() - bb.ymin(), bb.zmax() - bb.zmin()});
  Keyed_generator g(seed);
  for (auto v : vertices(tm)) {
    const Point p = get(vpm, v);
    const double dx = a * (2. * g.uniform01() - 1.), dy = a * (2. * g.uniform01() - 1.),
                 dz = a * (2. * g.uniform01() - 1.);
    put(vpm, v, Point(CGAL::to_double(p.x()) + dx, CGAL::to_double(p.y()) + dy, CGAL::to_double(p.z()) + dz));
  }
}

/// \ingroup cgal_wm_attacks
/// A copy of `tm` whose vertices are stored in a random order (Fisher–Yates with
/// `Keyed_generator(seed)`); the surface is unchanged.
/// \tparam TriangleMesh a model of `MutableFaceGraph` with an internal point map
template <typename TriangleMesh>
TriangleMesh reorder_vertices(const TriangleMesh& tm, std::uint64_t seed)
{
  using vd = typename boost::graph_traits<TriangleMesh>::vertex_descriptor;
  const auto vim = internal::make_vertex_indices(tm);
  std::vector<vd> old;
  for (auto v : vertices(tm)) old.push_back(v);
  std::vector<std::size_t> perm(old.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  Keyed_generator g(seed);
  g.shuffle(perm);
  TriangleMesh out;
  std::vector<vd> fresh(old.size());
  for (std::size_t k = 0; k < perm.size(); ++k) {
    fresh[perm[k]] = add_vertex(out);
    put(get(CGAL::vertex_point, out), fresh[perm[k]], get(CGAL::vertex_point, tm, old[perm[k]]));
  }
  for (const auto& f : internal::read_faces(tm, vim)) {
    const std::array<vd, 3> t{{fresh[f[0]], fresh[f[1]], fresh[f[2]]}};
    CGAL::Euler::add_face(t, out);
  }
  return out;
}

/// \ingroup cgal_wm_attacks
/// Removes the part of `tm` beyond a plane perpendicular to axis `axis` (0, 1, 2 for x, y, z)
/// that cuts `fraction` of the bounding box's extent away from its `from_max` (or minimum)
/// side: every face whose centroid lies beyond the plane is deleted, with the vertices left
/// isolated, and vertices pinched between two remaining fans are split, so the result is a
/// valid manifold mesh with a jagged open border along the cut. (The paper's cropping removes
/// a quarter.) Faces are never cut, so this works on any input, including self-intersecting
/// or very thin meshes.
/// \tparam TriangleMesh a model of `MutableFaceGraph` with an internal point map
/// \pre `0 <= axis <= 2` and `0 <= fraction <= 1`
template <typename TriangleMesh>
void crop(TriangleMesh& tm, int axis, double fraction, bool from_max)
{
  if (axis < 0 || axis > 2 || !(fraction >= 0. && fraction <= 1.))
    throw Error("cgal_wm: crop() takes an axis in 0..2 and a fraction in [0, 1]");
  using fd = typename boost::graph_traits<TriangleMesh>::face_descriptor;
  const auto b = CGAL::Polygon_mesh_processing::bbox(tm);
  const double lo = b.min(axis), hi = b.max(axis);
  const double cut = from_max ? hi - fraction * (hi - lo) : lo + fraction * (hi - lo);
  std::vector<fd> doomed;
  for (auto f : faces(tm)) {
    double c = 0.;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(halfedge(f, tm), tm)) {
      c += CGAL::to_double(get(CGAL::vertex_point, tm, v)[axis]);
      ++k;
    }
    c /= double(k);
    if (from_max ? c > cut : c < cut) doomed.push_back(f);
  }
  for (auto f : doomed) CGAL::Euler::remove_face(halfedge(f, tm), tm);
  CGAL::Polygon_mesh_processing::duplicate_non_manifold_vertices(tm);
}

/// \ingroup cgal_wm_attacks
/// Uniform ("umbrella") Laplacian smoothing: `iterations` simultaneous steps
/// `p_i <- p_i + lambda * (mean of the neighbours of i - p_i)` on every vertex, border
/// vertices included. It shrinks the mesh, unlike `relax_mesh()`, which follows the
/// non-uniform relaxation of the pyramid. (Wang et al.'s benchmark uses `lambda = 0.1` with 5 to
/// 50 iterations.)
/// \tparam TriangleMesh a model of `FaceGraph` with an internal point map
/// \pre `0 <= lambda <= 1`
template <typename TriangleMesh>
void laplacian_smooth(TriangleMesh& tm, double lambda, unsigned iterations)
{
  if (!(lambda >= 0. && lambda <= 1.)) throw Error("cgal_wm: laplacian_smooth() takes lambda in [0, 1]");
  const auto vim = internal::make_vertex_indices(tm);
  std::vector<std::array<double, 3>> p;
  for (auto v : vertices(tm)) {
    const auto& q = get(CGAL::vertex_point, tm, v);
    p.push_back({{CGAL::to_double(q.x()), CGAL::to_double(q.y()), CGAL::to_double(q.z())}});
  }
  std::vector<std::pair<std::size_t, std::size_t>> edge_list;
  for (auto e : edges(tm)) edge_list.emplace_back(get(vim, source(e, tm)), get(vim, target(e, tm)));
  std::vector<int> degree(p.size(), 0);
  for (const auto& [a, b] : edge_list) {
    ++degree[a];
    ++degree[b];
  }
  std::vector<std::array<double, 3>> sum(p.size());
  for (unsigned it = 0; it < iterations; ++it) {
    std::fill(sum.begin(), sum.end(), std::array<double, 3>{{0., 0., 0.}});
    for (const auto& [a, b] : edge_list)
      for (int c = 0; c < 3; ++c) {
        sum[a][c] += p[b][c];
        sum[b][c] += p[a][c];
      }
    for (std::size_t i = 0; i < p.size(); ++i)
      if (degree[i] > 0)
        for (int c = 0; c < 3; ++c) p[i][c] += lambda * (sum[i][c] / double(degree[i]) - p[i][c]);
  }
  using Point = typename boost::property_traits<
      typename boost::property_map<TriangleMesh, CGAL::vertex_point_t>::type>::value_type;
  for (auto v : vertices(tm)) {
    const auto& q = p[get(vim, v)];
    put(get(CGAL::vertex_point, tm), v, Point(q[0], q[1], q[2]));
  }
}

/// \ingroup cgal_wm_attacks
/// Where `simplify()` puts the vertex that replaces a collapsed edge.
enum class Simplification_placement {
  /// Half-edge collapse: the vertex is one of the edge's endpoints (the one of smaller
  /// Lindstrom–Turk cost), so the simplified mesh keeps a subset of the input's vertices at
  /// their positions. This is the paper's "simplification A".
  half_edge,
  /// Full-edge collapse to CGAL's Lindstrom–Turk optimal point: every surviving vertex moves.
  lindstrom_turk
};

/// \ingroup cgal_wm_attacks
/// QEM simplification with CGAL's `edge_collapse()`, Lindstrom–Turk costs, until about `keep`
/// of the edges (hence of the vertices) are left. The paper's "simplification A" is
/// `simplify(tm, 0.125)` with the default half-edge placement.
/// \pre `0 < keep <= 1`
template <typename TriangleMesh>
void simplify(TriangleMesh& tm, double keep,
              Simplification_placement placement = Simplification_placement::half_edge)
{
  namespace SMS = CGAL::Surface_mesh_simplification;
  if (!(keep > 0. && keep <= 1.)) throw Error("cgal_wm: simplify() keeps a fraction in (0, 1]");
  SMS::Count_ratio_stop_predicate<TriangleMesh> stop(keep);
  if (placement == Simplification_placement::lindstrom_turk) {
    SMS::edge_collapse(tm, stop);
    return;
  }
  const SMS::LindstromTurk_cost<TriangleMesh> cost;
  internal::Half_edge_placement<SMS::LindstromTurk_cost<TriangleMesh>> place{&cost, !CGAL::is_closed(tm)};
  SMS::edge_collapse(tm, stop, CGAL::parameters::get_cost(cost).get_placement(place));
}

} // namespace cgal_wm

#endif // CGAL_WM_ATTACKS_H
