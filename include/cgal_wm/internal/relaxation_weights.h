// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_RELAXATION_WEIGHTS_H
#define CGAL_WM_INTERNAL_RELAXATION_WEIGHTS_H

// The arithmetic behind relaxation.h (docs/algorithm.md §1-2): divided differences and the
// relaxation weights of a vertex, on any FaceGraph and vertex point map. The pyramid records
// these weights at every collapse. Include relaxation.h, which defines Divided_difference.

#include <cgal_wm/internal/array3.h>
#include <cgal_wm/internal/named_parameters.h>

#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/boost/graph/iterator.h>

#include <array>
#include <cmath>
#include <utility>
#include <vector>

namespace cgal_wm {

template <typename VertexDescriptor>
struct Divided_difference;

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

// Weights of a border vertex v along its border polygon (border_in: a border halfedge
// pointing to v): 1-D non-uniform second differences centred at v and at its two border
// neighbours, coefficients 2/(La(La+Lb)), -2/(La Lb), 2/(Lb(La+Lb)). Accumulates the
// numerators into `row` and returns the denominator.
template <typename FaceGraph, typename VertexPointMap>
double border_relaxation_sums(typename boost::graph_traits<FaceGraph>::vertex_descriptor v,
                              typename boost::graph_traits<FaceGraph>::halfedge_descriptor border_in,
                              const FaceGraph& g, const VertexPointMap& vpm, bool uniform,
                              std::vector<std::pair<typename boost::graph_traits<FaceGraph>::vertex_descriptor,
                                                    double>>& row)
{
  using vertex_descriptor = typename boost::graph_traits<FaceGraph>::vertex_descriptor;
  using halfedge_descriptor = typename boost::graph_traits<FaceGraph>::halfedge_descriptor;
  double denominator = 0.;
  auto diff = [&](halfedge_descriptor in, std::array<vertex_descriptor, 3>& vs, std::array<double, 3>& cs) {
    const vertex_descriptor c = target(in, g), a = source(in, g);
    const vertex_descriptor b = target(next(in, g), g);
    vs = {{a, c, b}};
    if (uniform) {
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
  return denominator;
}

// Weights of an interior vertex v: every edge whose diamond contains v, i.e. the edges
// incident to v and the link edges opposite v. Walking the halfedges h_t = (u_t -> v) around
// v, the diamond of h_t is (l1, l2, j, k) = (u_{t+1}, u_{t-1}, u_t, v), and that of the link
// halfedge prev(h_t) = (u_{t+1} -> u_t) is (v, f_t, u_{t+1}, u_t) with f_t the flap vertex
// across it. Row slot t holds u_t, slot K + t holds f_t; duplicates (possible on tiny meshes)
// are merged and untouched slots dropped at the end. Writes the numerators into `row` and
// returns the denominator.
template <typename FaceGraph, typename VertexPointMap>
double interior_relaxation_sums(typename boost::graph_traits<FaceGraph>::vertex_descriptor v, const FaceGraph& g,
                                const VertexPointMap& vpm, bool uniform,
                                std::vector<std::pair<typename boost::graph_traits<FaceGraph>::vertex_descriptor,
                                                      double>>& row)
{
  using halfedge_descriptor = typename boost::graph_traits<FaceGraph>::halfedge_descriptor;
  double denominator = 0.;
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
    const auto e = divided_difference(h, g, vpm, uniform);
    if (e.defined) {
      const double cv = e.coefficients[3];
      denominator += cv * cv;
      row[next_t].second += cv * e.coefficients[0];
      row[prev_t].second += cv * e.coefficients[1];
      row[t].second += cv * e.coefficients[2];
      used[next_t] = used[prev_t] = used[t] = 1;
    }
    const auto l = divided_difference(prev(h, g), g, vpm, uniform);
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
  return denominator;
}

// Relaxation weights of vertex v (docs/algorithm.md §2), written into `row` (cleared first).
// On return `row` holds (neighbour, weight) pairs that sum to one; a vertex without any
// usable difference gets the single entry (v, 1), and so does a border vertex when
// !o.relax_boundary.
template <typename FaceGraph, typename VertexPointMap>
void relaxation_weights(typename boost::graph_traits<FaceGraph>::vertex_descriptor v,
                        const FaceGraph& g, const VertexPointMap& vpm,
                        const Relaxation_options& o,
                        std::vector<std::pair<typename boost::graph_traits<FaceGraph>::vertex_descriptor,
                                              double>>& row)
{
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
    if (o.relax_boundary) denominator = border_relaxation_sums(v, border_in, g, vpm, o.uniform, row);
  } else {
    denominator = interior_relaxation_sums(v, g, vpm, o.uniform, row);
  }

  if (!(denominator > 0.)) {
    row.clear();
    row.emplace_back(v, 1.);
    return;
  }
  for (auto& e : row) e.second = -e.second / denominator;
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_RELAXATION_WEIGHTS_H
