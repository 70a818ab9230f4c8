// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_RELAXATION_H
#define CGAL_WM_RELAXATION_H

/// \file relaxation.h
/// Guskov's non-uniform relaxation operator: second-order divided differences across interior
/// edges, the relaxation weights they induce at a vertex, and relaxation steps on a mesh
/// (single-resolution filtering). See docs/algorithm.md, sections 1 and 2.

#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/internal/named_parameters.h>
#include <cgal_wm/internal/relaxation_weights.h>

#include <CGAL/Kernel_traits.h>
#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>
#include <CGAL/boost/graph/named_params_helper.h>
#include <CGAL/number_utils.h>

#include <array>
#include <cmath>
#include <utility>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_relaxation Relaxation
/// The relaxation operator of the pyramid, usable on its own as a smoothing filter.

/// \ingroup cgal_wm_relaxation
/// The second-order divided difference across one interior edge.
///
/// For the halfedge `h` from `j` to `k`, with `l1` the third vertex of `face(h)` and `l2` the
/// third vertex of `face(opposite(h))`, `vertices` is `{l1, l2, j, k}` and `coefficients` holds
/// the matching coefficients `c_{e,v}`: the difference of a vertex function `g` is
/// `sum_v c_{e,v} g(v)`. The coefficients sum to zero and annihilate every function that is
/// affine on the diamond unfolded into a plane.
template <typename VertexDescriptor>
struct Divided_difference {
  /// `{l1, l2, j, k}`.
  std::array<VertexDescriptor, 4> vertices;
  /// The coefficients of `vertices`, in the same order; all zero when `!defined`.
  std::array<double, 4> coefficients{{0., 0., 0., 0.}};
  /// `false` for a border edge (a single flap) and for a degenerate diamond (zero length or a
  /// flap whose height is below `1e-8` times the edge length); such an edge takes no part in
  /// any relaxation sum.
  bool defined = false;
};

/// \ingroup cgal_wm_relaxation
/// Computes the second-order divided difference across the edge of `h`.
///
/// \tparam FaceGraph a model of `FaceGraph`
/// \param h a halfedge of `g`; its source is `j` and its target `k`
/// \param g the mesh
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{a readable property map from the vertices of `g` to `Point_3`}
///     \cgalParamDefault{the internal point map of `g`}
///   \cgalParamNEnd
///   \cgalParamNBegin{cgal_wm::parameters::uniform_weights}
///     \cgalParamDescription{`bool`: return the connectivity-only coefficients (+1\, +1\, -1\, -1) for every non-degenerate edge}
///     \cgalParamDefault{`false`}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \return the diamond and its coefficients; `defined` is `false` on border and degenerate edges.
/// \pre `g` is triangulated around the edge of `h`
template <typename FaceGraph, typename NamedParameters = CGAL::parameters::Default_named_parameters>
Divided_difference<typename boost::graph_traits<FaceGraph>::vertex_descriptor>
divided_difference(typename boost::graph_traits<FaceGraph>::halfedge_descriptor h, const FaceGraph& g,
                   const NamedParameters& np = CGAL::parameters::default_values())
{
  const auto vpm = internal::point_map_of(g, np);
  return internal::divided_difference(h, g, vpm, internal::relaxation_options(np).uniform);
}

/// \ingroup cgal_wm_relaxation
/// Computes the relaxation weights of vertex `v`: `R p_v = sum_j w_j p_j` is the position of
/// `v` that minimises the sum of squared divided differences of all edges whose diamond
/// contains `v`, every other vertex held fixed (docs/algorithm.md §2).
///
/// Interior vertices use the divided differences of their incident edges and of their link
/// edges; the weights reach the 1-ring and one flap vertex across each link edge. A border
/// vertex is relaxed along its border polygon with the 1-D non-uniform second difference
/// (weights on the two border neighbours on each side) or, with `relax_boundary(false)`, kept
/// fixed. A vertex all of whose differences are degenerate keeps its position: the result is
/// then the single pair `(v, 1)`.
///
/// \tparam FaceGraph a model of `FaceGraph`
/// \param v a vertex of `g`
/// \param g the mesh
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the points of `g`}
///     \cgalParamDefault{the internal point map of `g`}
///   \cgalParamNEnd
///   \cgalParamNBegin{cgal_wm::parameters::uniform_weights}
///     \cgalParamDescription{`bool`: the connectivity-only divided differences (+1\, +1\, -1\, -1) instead of the geometric ones}
///     \cgalParamDefault{`false`}
///   \cgalParamNEnd
///   \cgalParamNBegin{cgal_wm::parameters::relax_boundary}
///     \cgalParamDescription{`bool`: relax border vertices along their border polygon (`true`) or keep them fixed}
///     \cgalParamDefault{`true`}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \return (vertex, weight) pairs, each vertex once; the weights sum to 1.
/// \pre `g` is a triangle mesh around `v`, and `v` is a manifold vertex
template <typename FaceGraph, typename NamedParameters = CGAL::parameters::Default_named_parameters>
std::vector<std::pair<typename boost::graph_traits<FaceGraph>::vertex_descriptor, double>>
relaxation_weights(typename boost::graph_traits<FaceGraph>::vertex_descriptor v, const FaceGraph& g,
                   const NamedParameters& np = CGAL::parameters::default_values())
{
  const auto vpm = internal::point_map_of(g, np);
  std::vector<std::pair<typename boost::graph_traits<FaceGraph>::vertex_descriptor, double>> row;
  internal::relaxation_weights(v, g, vpm, internal::relaxation_options(np), row);
  return row;
}

/// \ingroup cgal_wm_relaxation
/// Applies relaxation steps to the vertices of `vertex_range` (single-resolution filtering).
///
/// Each step is a Jacobi sweep: the weights and the relaxed positions of all vertices of the
/// range are computed from the positions at the start of the step, then every vertex moves
/// by `relaxation_factor` of the way to its relaxed position, all at once. The weights are
/// recomputed from the current geometry at every step. Vertices outside the range keep their
/// positions.
///
/// Why the factor defaults to 0.5: the relaxation weights include negative flap weights, and
/// the plain step (factor 1) amplifies the highest frequencies when it is repeated — on the
/// regular grid its symbol reaches -5/4, along a border -5/3 — so that repeated plain sweeps
/// blow a mesh up (border vertices first). With factor 1/2 every such symbol stays in
/// (-1, 1]. One plain step, as the pyramid's presmoothing uses, is stable.
///
/// \tparam FaceGraph a model of `FaceGraph`
/// \tparam VertexRange a range of vertex descriptors of `g`
/// \param vertex_range the vertices to relax
/// \param g the mesh; its vertex point map must be writable
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the writable point map of `g`}
///     \cgalParamDefault{the internal point map of `g`}
///   \cgalParamNEnd
///   \cgalParamNBegin{number_of_iterations}
///     \cgalParamDescription{relaxation steps}
///     \cgalParamDefault{1}
///   \cgalParamNEnd
///   \cgalParamNBegin{cgal_wm::parameters::relaxation_factor}
///     \cgalParamDescription{`double`: the fraction of the way to its relaxed position a vertex moves in a step}
///     \cgalParamDefault{0.5}
///   \cgalParamNEnd
///   \cgalParamNBegin{cgal_wm::parameters::uniform_weights}
///     \cgalParamDescription{`bool`: the connectivity-only divided differences (+1\, +1\, -1\, -1) instead of the geometric ones}
///     \cgalParamDefault{`false`}
///   \cgalParamNEnd
///   \cgalParamNBegin{cgal_wm::parameters::relax_boundary}
///     \cgalParamDescription{`bool`: relax border vertices along their border polygon (`true`) or keep them fixed}
///     \cgalParamDefault{`true`}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \pre `CGAL::is_triangle_mesh(g)`
template <typename VertexRange, typename FaceGraph,
          typename NamedParameters = CGAL::parameters::Default_named_parameters>
void relax(const VertexRange& vertex_range, FaceGraph& g,
           const NamedParameters& np = CGAL::parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  using vertex_descriptor = typename boost::graph_traits<FaceGraph>::vertex_descriptor;
  CGAL_precondition(CGAL::is_triangle_mesh(g));
  auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                              get_property_map(CGAL::vertex_point, g));
  using Point = typename boost::property_traits<decltype(vpm)>::value_type;
  const unsigned int iterations =
      choose_parameter(get_parameter(np, CGAL::internal_np::number_of_iterations), 1u);
  const internal::Relaxation_options o = internal::relaxation_options(np);
  const double factor = choose_parameter(get_parameter(np, internal_np::relaxation_factor), 0.5);

  std::vector<vertex_descriptor> vs(std::begin(vertex_range), std::end(vertex_range));
  std::vector<Point> relaxed(vs.size());
  std::vector<std::pair<vertex_descriptor, double>> row;
  for (unsigned int it = 0; it < iterations; ++it) {
    for (std::size_t i = 0; i < vs.size(); ++i) {
      internal::relaxation_weights(vs[i], g, vpm, o, row);
      double x = 0., y = 0., z = 0.;
      for (const auto& [u, w] : row) {
        const auto p = internal::to_array(get(vpm, u));
        x += w * p[0];
        y += w * p[1];
        z += w * p[2];
      }
      const auto p = internal::to_array(get(vpm, vs[i]));
      relaxed[i] = Point(p[0] + factor * (x - p[0]), p[1] + factor * (y - p[1]), p[2] + factor * (z - p[2]));
    }
    for (std::size_t i = 0; i < vs.size(); ++i) put(vpm, vs[i], relaxed[i]);
  }
}

/// \ingroup cgal_wm_relaxation
/// Applies relaxation steps to every vertex of `g`; see `relax()` for the named parameters.
/// This is the "single-resolution filtering" of the paper (and, as `g + k (g - relaxed g)`,
/// the base of its single-resolution enhancement).
template <typename FaceGraph, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void relax_mesh(FaceGraph& g, const NamedParameters& np = CGAL::parameters::default_values())
{
  relax(vertices(g), g, np);
}

} // namespace cgal_wm

#endif // CGAL_WM_RELAXATION_H
