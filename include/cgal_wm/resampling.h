// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_RESAMPLING_H
#define CGAL_WM_RESAMPLING_H

/// \file resampling.h
/// Resampling of a registered suspect onto the original's connectivity (docs/algorithm.md §9):
/// matched vertices keep the suspect's positions, the others are projected onto the suspect's
/// surface and relaxed with springs of the original's edge vectors, and vertices too far from
/// the suspect (cropped away) are reported missing, so that their bits count as erasures.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/metrics.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Kernel_traits.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>

#include <Eigen/Sparse>

#include <cmath>
#include <map>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_resampling Resampling

/// \ingroup cgal_wm_resampling
/// Parameters of `resample_onto_original()`.
struct Resampling_options {
  /// An original vertex is matched to its nearest suspect vertex when it is closer than this
  /// fraction of the original vertex's mean edge length; a suspect vertex claimed by several
  /// original vertices goes to the closest. Default 0.5.
  double match_fraction = 0.5;
  /// An unmatched original vertex farther than this from the suspect surface, in mean original
  /// edge lengths, is missing (cropped away). Default 2.
  double missing_edges = 2.;
  /// Weight of the spring energy against the squared distances to the projections (the
  /// paper's c_d). Default 1e-3.
  double deformation_weight = 1e-3;
  /// Conjugate-gradient iterations at most. Default 500.
  int cg_iterations = 500;
};

/// \ingroup cgal_wm_resampling
/// One position per original vertex, and what happened to each.
template <typename Point>
struct Resampling_result {
  /// Positions in the original's vertex order.
  std::vector<Point> positions;
  /// 1 for a vertex with no counterpart on the suspect (it keeps the original position).
  std::vector<char> missing;
  std::size_t matched = 0;   ///< vertices taken from the suspect unchanged
  std::size_t projected = 0; ///< vertices projected onto the suspect and relaxed
  std::size_t missing_count = 0;
};

/// \ingroup cgal_wm_resampling
/// Resamples `suspect` (already registered into the original's frame) onto the connectivity
/// of `original`.
/// \tparam TriangleMesh a model of `FaceListGraph` with an internal point map
template <typename TriangleMesh>
auto resample_onto_original(const TriangleMesh& original, const TriangleMesh& suspect,
                            const Resampling_options& o = Resampling_options())
{
  using Point = typename boost::property_traits<
      typename boost::property_map<TriangleMesh, CGAL::vertex_point_t>::const_type>::value_type;
  using K = typename CGAL::Kernel_traits<Point>::Kernel;
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<TriangleMesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
  using Search_traits = CGAL::Search_traits_3<K>;
  using Search = CGAL::Orthogonal_k_neighbor_search<Search_traits>;

  internal::check_input_mesh(original);
  if (faces(suspect).first == faces(suspect).second) throw Invalid_mesh_error("cgal_wm: the suspect has no faces");
  const auto vim = internal::make_vertex_indices(original);
  std::vector<Point> po;
  for (auto v : vertices(original)) po.push_back(get(CGAL::vertex_point, original, v));
  std::vector<Point> ps;
  for (auto v : vertices(suspect)) ps.push_back(get(CGAL::vertex_point, suspect, v));
  const std::size_t n = po.size();

  // shortest incident edge per original vertex, mean edge length, adjacency
  std::vector<double> shortest(n, 0.);
  std::vector<int> degree(n, 0);
  std::vector<std::pair<std::size_t, std::size_t>> edge_list;
  double mean_edge = 0.;
  for (auto e : edges(original)) {
    const std::size_t a = get(vim, source(e, original)), b = get(vim, target(e, original));
    const double l = std::sqrt(CGAL::to_double(CGAL::squared_distance(po[a], po[b])));
    shortest[a] += l;
    shortest[b] += l;
    ++degree[a];
    ++degree[b];
    edge_list.emplace_back(a, b);
    mean_edge += l;
  }
  mean_edge /= double(std::max<std::size_t>(1, edge_list.size()));
  for (std::size_t i = 0; i < n; ++i) shortest[i] /= double(std::max(1, degree[i])); // now the mean incident edge

  // nearest suspect vertex of every original vertex; a suspect vertex claimed by several
  // original vertices goes to the closest claim
  typename Search::Tree suspect_tree(ps.begin(), ps.end());
  std::map<std::pair<double, std::pair<double, double>>, std::size_t> index_of_point;
  for (std::size_t k = 0; k < ps.size(); ++k)
    index_of_point[{CGAL::to_double(ps[k].x()), {CGAL::to_double(ps[k].y()), CGAL::to_double(ps[k].z())}}] = k;
  std::vector<std::size_t> claim(n, std::size_t(-1));
  std::vector<double> claim_distance(n, 0.);
  std::vector<std::size_t> owner(ps.size(), std::size_t(-1));
  for (std::size_t i = 0; i < n; ++i) {
    Search s(suspect_tree, po[i], 1);
    const Point q = s.begin()->first;
    const double d = std::sqrt(CGAL::to_double(CGAL::squared_distance(q, po[i])));
    if (!(d < o.match_fraction * shortest[i])) continue;
    const std::size_t k = index_of_point[{CGAL::to_double(q.x()), {CGAL::to_double(q.y()), CGAL::to_double(q.z())}}];
    if (owner[k] != std::size_t(-1) && claim_distance[owner[k]] <= d) continue;
    if (owner[k] != std::size_t(-1)) claim[owner[k]] = std::size_t(-1);
    owner[k] = i;
    claim[i] = k;
    claim_distance[i] = d;
  }

  Tree surface(faces(suspect).first, faces(suspect).second, suspect);
  surface.accelerate_distance_queries();

  Resampling_result<Point> r;
  r.positions = po;
  r.missing.assign(n, 0);
  std::vector<char> fixed(n, 0);
  std::vector<Point> target(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (claim[i] != std::size_t(-1)) {
      r.positions[i] = ps[claim[i]];
      fixed[i] = 1;
      ++r.matched;
      continue;
    }
    const Point c = surface.closest_point(po[i]);
    if (std::sqrt(CGAL::to_double(CGAL::squared_distance(c, po[i]))) > o.missing_edges * mean_edge) {
      r.missing[i] = 1;
      fixed[i] = 1;
      ++r.missing_count;
      continue;
    }
    target[i] = c;
    r.positions[i] = c;
    ++r.projected;
  }
  if (r.projected == 0) return r;

  // Minimise sum |x_i - c_i|^2 + c_d * sum_edges |(x_i - x_j) - (o_i - o_j)|^2 over the projected
  // vertices, the others held fixed: one sparse SPD system per coordinate, solved by CG.
  std::vector<std::ptrdiff_t> slot(n, -1);
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!fixed[i]) slot[i] = std::ptrdiff_t(m++);
  const double cd = o.deformation_weight;
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::MatrixXd rhs(static_cast<Eigen::Index>(m), 3);
  for (std::size_t i = 0; i < n; ++i)
    if (slot[i] >= 0) {
      trip.emplace_back(slot[i], slot[i], 1.);
      for (int c = 0; c < 3; ++c) rhs(slot[i], c) = CGAL::to_double(target[i][c]);
    }
  for (const auto& [a, b] : edge_list) {
    for (const auto [i, j] : {std::make_pair(a, b), std::make_pair(b, a)}) {
      if (slot[i] < 0) continue;
      trip.emplace_back(slot[i], slot[i], cd);
      for (int c = 0; c < 3; ++c) rhs(slot[i], c) += cd * (CGAL::to_double(po[i][c]) - CGAL::to_double(po[j][c]));
      if (slot[j] >= 0) trip.emplace_back(slot[i], slot[j], -cd);
      else
        for (int c = 0; c < 3; ++c) rhs(slot[i], c) += cd * CGAL::to_double(r.positions[j][c]);
    }
  }
  const Eigen::Index size = Eigen::Index(m);
  Eigen::SparseMatrix<double> A(size, size);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
  cg.setMaxIterations(o.cg_iterations);
  cg.setTolerance(1e-10);
  cg.compute(A);
  Eigen::MatrixXd x0(static_cast<Eigen::Index>(m), 3);
  for (std::size_t i = 0; i < n; ++i)
    if (slot[i] >= 0)
      for (int c = 0; c < 3; ++c) x0(slot[i], c) = CGAL::to_double(target[i][c]);
  for (int c = 0; c < 3; ++c) {
    const Eigen::VectorXd x = cg.solveWithGuess(rhs.col(c), x0.col(c));
    for (std::size_t i = 0; i < n; ++i)
      if (slot[i] >= 0) x0(slot[i], c) = x[slot[i]];
  }
  for (std::size_t i = 0; i < n; ++i)
    if (slot[i] >= 0) r.positions[i] = Point(x0(slot[i], 0), x0(slot[i], 1), x0(slot[i], 2));
  return r;
}

} // namespace cgal_wm

#endif // CGAL_WM_RESAMPLING_H
