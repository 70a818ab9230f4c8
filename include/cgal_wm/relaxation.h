// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_RELAXATION_H
#define CGAL_WM_RELAXATION_H

/// \file relaxation.h
/// Guskov's non-uniform relaxation operator: second-order divided differences across interior
/// edges, the relaxation weights they induce at a vertex, and relaxation steps on a mesh
/// (single-resolution filtering). See docs/algorithm.md, sections 1 and 2.

#include <cgal_wm/internal/named_parameters.h>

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

namespace internal {

/// Relative height below which a flap is considered degenerate (docs/algorithm.md §1).
constexpr double degenerate_flap_ratio = 1e-8;

struct Relaxation_options {
  bool uniform = false;
  bool relax_boundary = true;
  bool may_have_border = true; // false: the caller knows the mesh is closed
};

template <typename NamedParameters>
Relaxation_options relaxation_options(const NamedParameters& np)
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  Relaxation_options o;
  o.uniform = choose_parameter(get_parameter(np, internal_np::uniform_weights), false);
  o.relax_boundary = choose_parameter(get_parameter(np, internal_np::relax_boundary), true);
  return o;
}

template <typename Point>
inline std::array<double, 3> to_array(const Point& p)
{
  return {{CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())}};
}

inline double dot(const std::array<double, 3>& a, const std::array<double, 3>& b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

inline std::array<double, 3> sub(const std::array<double, 3>& a, const std::array<double, 3>& b)
{
  return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}};
}

inline double norm(const std::array<double, 3>& a) { return std::sqrt(dot(a, a)); }

// Closed form of docs/algorithm.md §1: with t the unit vector along jk, s_a the abscissa and
// h_a the height of l_a over the hinge, c_l = 2/h, c_j = -4 H_k / (L h1 h2),
// c_k = -4 H_j / (L h1 h2). No explicit unfolding is needed.
template <typename FaceGraph, typename VertexPointMap>
Divided_difference<typename boost::graph_traits<FaceGraph>::vertex_descriptor>
divided_difference(typename boost::graph_traits<FaceGraph>::halfedge_descriptor h,
                   const FaceGraph& g, const VertexPointMap& vpm, bool uniform)
{
  Divided_difference<typename boost::graph_traits<FaceGraph>::vertex_descriptor> dd;
  if (CGAL::is_border_edge(h, g)) return dd;
  const auto j = source(h, g), k = target(h, g);
  const auto l1 = target(next(h, g), g);
  const auto l2 = target(next(opposite(h, g), g), g);
  dd.vertices = {{l1, l2, j, k}};

  const auto pj = to_array(get(vpm, j)), pk = to_array(get(vpm, k));
  const auto jk = sub(pk, pj);
  const double L = norm(jk);
  if (!(L > 0.)) return dd;
  const std::array<double, 3> t{{jk[0] / L, jk[1] / L, jk[2] / L}};
  auto abscissa_height = [&](const std::array<double, 3>& pl) {
    const auto d = sub(pl, pj);
    const double s = dot(d, t);
    const std::array<double, 3> perp{{d[0] - s * t[0], d[1] - s * t[1], d[2] - s * t[2]}};
    return std::make_pair(s, norm(perp));
  };
  const auto [s1, h1] = abscissa_height(to_array(get(vpm, l1)));
  const auto [s2, h2] = abscissa_height(to_array(get(vpm, l2)));
  if (!(std::min(h1, h2) >= degenerate_flap_ratio * L)) return dd;

  dd.defined = true;
  if (uniform) {
    dd.coefficients = {{1., 1., -1., -1.}};
    return dd;
  }
  const double Hj = 0.5 * (s1 * h2 + s2 * h1);
  const double Hk = 0.5 * ((L - s1) * h2 + (L - s2) * h1);
  const double f = -4. / (L * h1 * h2);
  dd.coefficients = {{2. / h1, 2. / h2, f * Hk, f * Hj}};
  return dd;
}

// Accumulates `value` into the (vertex, value) list `row`, merging repeated vertices.
template <typename V>
inline void accumulate(std::vector<std::pair<V, double>>& row, V v, double value)
{
  for (auto& e : row)
    if (e.first == v) {
      e.second += value;
      return;
    }
  row.emplace_back(v, value);
}

// Per-thread reusable flag buffer of relaxation_weights (avoids an allocation per call).
inline std::vector<char>& scratch_flags()
{
  thread_local std::vector<char> flags;
  return flags;
}

// Relaxation weights of vertex v (docs/algorithm.md §2), written into `row` (cleared first).
// `scratch` is reused storage for the per-vertex numerators. On return `row` holds
// (neighbour, weight) pairs that sum to one; a vertex without any usable difference gets the
// single entry (v, 1), and so does a border vertex when !o.relax_boundary.
template <typename FaceGraph, typename VertexPointMap>
void relaxation_weights(typename boost::graph_traits<FaceGraph>::vertex_descriptor v,
                        const FaceGraph& g, const VertexPointMap& vpm,
                        const Relaxation_options& o,
                        std::vector<std::pair<typename boost::graph_traits<FaceGraph>::vertex_descriptor,
                                              double>>& row)
{
  using vertex_descriptor = typename boost::graph_traits<FaceGraph>::vertex_descriptor;
  using halfedge_descriptor = typename boost::graph_traits<FaceGraph>::halfedge_descriptor;
  row.clear();
  double denominator = 0.;
  if (halfedge(v, g) == boost::graph_traits<FaceGraph>::null_halfedge()) { // isolated vertex
    row.emplace_back(v, 1.);
    return;
  }

  // Find a border halfedge pointing to v, if v is on the border.
  halfedge_descriptor border_in = boost::graph_traits<FaceGraph>::null_halfedge();
  if (o.may_have_border)
    for (halfedge_descriptor h : CGAL::halfedges_around_target(v, g))
      if (CGAL::is_border(h, g)) {
        border_in = h;
        break;
      }

  if (border_in != boost::graph_traits<FaceGraph>::null_halfedge()) {
    if (o.relax_boundary) {
      // 1-D non-uniform second differences along the border polygon, centred at v and at its
      // two border neighbours: coefficients 2/(La(La+Lb)), -2/(La Lb), 2/(Lb(La+Lb)).
      auto diff = [&](halfedge_descriptor in, std::array<vertex_descriptor, 3>& vs,
                      std::array<double, 3>& cs) {
        const vertex_descriptor c = target(in, g), a = source(in, g);
        const vertex_descriptor b = target(next(in, g), g);
        vs = {{a, c, b}};
        if (o.uniform) {
          cs = {{1., -2., 1.}};
          return a != b;
        }
        const auto pc = to_array(get(vpm, c));
        const double La = norm(sub(to_array(get(vpm, a)), pc));
        const double Lb = norm(sub(to_array(get(vpm, b)), pc));
        if (!(La > 0. && Lb > 0.) || a == b) return false;
        cs = {{2. / (La * (La + Lb)), -2. / (La * Lb), 2. / (Lb * (La + Lb))}};
        return true;
      };
      const halfedge_descriptor centred[3] = {prev(border_in, g), border_in, next(border_in, g)};
      for (halfedge_descriptor in : centred) {
        std::array<vertex_descriptor, 3> vs;
        std::array<double, 3> cs;
        if (!diff(in, vs, cs)) continue;
        double cv = 0.;
        for (int i = 0; i < 3; ++i)
          if (vs[i] == v) cv += cs[i];
        if (cv == 0.) continue;
        denominator += cv * cv;
        for (int i = 0; i < 3; ++i)
          if (vs[i] != v) accumulate(row, vs[i], cv * cs[i]);
      }
    }
  } else {
    // Interior vertex: every edge whose diamond contains v, i.e. the edges incident to v and
    // the link edges opposite v. Walking the halfedges h_t = (u_t -> v) around v, the diamond
    // of h_t is (l1, l2, j, k) = (u_{t+1}, u_{t-1}, u_t, v), and that of the link halfedge
    // prev(h_t) = (u_{t+1} -> u_t) is (v, f_t, u_{t+1}, u_t) with f_t the flap vertex across it.
    // Row slot t holds u_t, slot K + t holds f_t; duplicates (possible on tiny meshes) are
    // merged and untouched slots dropped at the end.
    std::size_t K = 0;
    for (halfedge_descriptor h : CGAL::halfedges_around_target(v, g)) {
      (void)h;
      ++K;
    }
    row.assign(2 * K, {v, 0.});
    std::vector<char>& used = scratch_flags();
    used.assign(2 * K, 0);
    std::size_t t = 0;
    for (halfedge_descriptor h : CGAL::halfedges_around_target(v, g)) {
      const std::size_t next_t = (t + 1) % K, prev_t = (t + K - 1) % K;
      row[t].first = source(h, g);
      const auto e = divided_difference(h, g, vpm, o.uniform);
      if (e.defined) {
        const double cv = e.coefficients[3];
        denominator += cv * cv;
        row[next_t].second += cv * e.coefficients[0];
        row[prev_t].second += cv * e.coefficients[1];
        row[t].second += cv * e.coefficients[2];
        used[next_t] = used[prev_t] = used[t] = 1;
      }
      const auto l = divided_difference(prev(h, g), g, vpm, o.uniform);
      if (l.defined) {
        const double cv = l.coefficients[0];
        denominator += cv * cv;
        row[K + t] = {l.vertices[1], row[K + t].second + cv * l.coefficients[1]};
        row[next_t].second += cv * l.coefficients[2];
        row[t].second += cv * l.coefficients[3];
        used[K + t] = used[next_t] = used[t] = 1;
      }
      ++t;
    }
    std::size_t kept = 0;
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (!used[i]) continue;
      std::size_t j = 0;
      while (j < kept && row[j].first != row[i].first) ++j;
      if (j < kept) row[j].second += row[i].second;
      else row[kept++] = row[i];
    }
    row.resize(kept);
  }

  if (!(denominator > 0.)) {
    row.clear();
    row.emplace_back(v, 1.);
    return;
  }
  for (auto& e : row) e.second = -e.second / denominator;
}

} // namespace internal

/// \ingroup cgal_wm_relaxation
/// Computes the second-order divided difference across the edge of `h`.
///
/// \tparam FaceGraph a model of `FaceGraph`
/// \param h a halfedge of `g`; its source is `j` and its target `k`
/// \param g the mesh
/// \param np optional named parameters:
///   - `vertex_point_map`: a readable property map from vertices to `Point_3`;
///     default: the internal point map of `g`;
///   - `cgal_wm::parameters::uniform_weights(bool)`: when `true`, the connectivity-only
///     coefficients (+1, +1, -1, -1) are returned for every non-degenerate edge; default `false`.
/// \return the diamond and its coefficients; `defined` is `false` on border and degenerate edges.
/// \pre `g` is triangulated around the edge of `h`
template <typename FaceGraph, typename NamedParameters = CGAL::parameters::Default_named_parameters>
Divided_difference<typename boost::graph_traits<FaceGraph>::vertex_descriptor>
divided_difference(typename boost::graph_traits<FaceGraph>::halfedge_descriptor h, const FaceGraph& g,
                   const NamedParameters& np = CGAL::parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  const auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                                    get_const_property_map(CGAL::vertex_point, g));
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
/// \param np optional named parameters: `vertex_point_map` (default: internal point map),
///   `cgal_wm::parameters::uniform_weights(bool)` (default `false`),
///   `cgal_wm::parameters::relax_boundary(bool)` (default `true`).
/// \return (vertex, weight) pairs, each vertex once; the weights sum to 1.
/// \pre `g` is a triangle mesh around `v`, and `v` is a manifold vertex
template <typename FaceGraph, typename NamedParameters = CGAL::parameters::Default_named_parameters>
std::vector<std::pair<typename boost::graph_traits<FaceGraph>::vertex_descriptor, double>>
relaxation_weights(typename boost::graph_traits<FaceGraph>::vertex_descriptor v, const FaceGraph& g,
                   const NamedParameters& np = CGAL::parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  const auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                                    get_const_property_map(CGAL::vertex_point, g));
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
/// \param np optional named parameters: `vertex_point_map` (default: internal point map),
///   `number_of_iterations` (default 1), `cgal_wm::parameters::relaxation_factor(double)`
///   (default 0.5), `cgal_wm::parameters::uniform_weights(bool)` (default `false`),
///   `cgal_wm::parameters::relax_boundary(bool)` (default `true`).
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
