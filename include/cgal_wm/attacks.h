// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_ATTACKS_H
#define CGAL_WM_ATTACKS_H

/// \file attacks.h
/// Attacks a watermark has to survive, as library functions with explicit parameters and a
/// seed, so that robustness figures can be reproduced; the umbrella of the attack headers:
/// attacks/noise.h (the paper's and the benchmark's uniform noise, Gaussian noise, quantization), attacks/smoothing.h
/// (Laplacian, Taubin, single- and multiresolution filtering and enhancement),
/// attacks/remeshing.h (subdivision, isotropic remeshing, vertex clustering),
/// attacks/cropping.h, attacks/conversion.h (OBJ, PLY, STL), attacks/remarking.h (a second
/// owner's mark), attacks/soup.h (triangle soups) and attacks/registry.h (every attack by
/// name, with its parameters). This header itself holds the vertex reorder, the axis crop and edge-collapse simplification.

#include <cgal_wm/attacks/conversion.h>
#include <cgal_wm/attacks/cropping.h>
#include <cgal_wm/attacks/noise.h>
#include <cgal_wm/attacks/remarking.h>
#include <cgal_wm/attacks/remeshing.h>
#include <cgal_wm/attacks/smoothing.h>
#include <cgal_wm/attacks/soup.h>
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
/// `crop()` with the side given as an axis (0, 1, 2 for x, y, z) and `from_max`; see the
/// typed `crop()` in attacks/cropping.h.
/// \pre `0 <= axis <= 2` and `0 <= fraction <= 1`
/// \throws Error otherwise.
template <typename TriangleMesh>
void crop(TriangleMesh& tm, int axis, double fraction, bool from_max)
{
  if (axis < 0 || axis > 2 || !(fraction >= 0. && fraction <= 1.))
    throw Error("cgal_wm: crop() takes an axis in 0..2 and a fraction in [0, 1]");
  crop(tm, Crop_side(2 * axis + (from_max ? 1 : 0)), fraction);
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
/// `simplify(tm, 0.125)` with the default half-edge placement; its "simplification B" (which
/// merged near-coplanar faces, 23 % of the vertices left) is approximated by
/// `simplify(tm, 0.23, Simplification_placement::lindstrom_turk)`, and Wang et al.'s
/// benchmark removes 10 % to 90 % of the vertices with full-edge Lindstrom–Turk collapses
/// (`keep` = 0.9 to 0.1). Deterministic.
/// \throws Error unless `0 < keep <= 1`.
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
