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

#include <algorithm>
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
  /// original vertices goes to the closest. Default 0.1.
  double match_fraction = 0.1;
  /// A pair farther apart than `match_fraction` but closer than this fraction is matched too
  /// when the neighbourhoods agree: both vertices have the same degree and at least three
  /// quarters of the suspect vertex's neighbours are claimed by neighbours of the original vertex. This keeps noisy copies of a vertex and
  /// rejects the relocated vertices of a full-edge-collapse simplification. Default 0.5.
  double neighborhood_match_fraction = 0.5;
  /// An unmatched original vertex farther than this from the suspect surface, in mean original
  /// edge lengths, is missing (cropped away). Default 2.
  double missing_edges = 2.;
  /// Weight of the spring energy against the squared distances to the projections (the
  /// paper's c_d). The default, 100, is much stiffer than the paper's 1e-3: with the
  /// tangential freedom below, the springs carry the matched vertices' displacement, watermark
  /// included, to the projected vertices around them, while the normal term keeps them on the
  /// suspect's surface. Default 100.
  double deformation_weight = 100.;
  /// Weight of the tangential part of a vertex's offset from its nearest point on the suspect,
  /// relative to the normal part: 1 is the plain squared distance to the projection, smaller
  /// values let the springs place a vertex along the surface. Default 0.01.
  double tangential_weight = 0.01;
  /// Rounds of projection and solve (the nearest points are recomputed each round). Default 1.
  int projection_rounds = 1;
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

  // mean incident edge length per original vertex, mean edge length, edges
  std::vector<double> mean_incident(n, 0.);
  std::vector<int> degree(n, 0);
  std::vector<std::pair<std::size_t, std::size_t>> edge_list;
  double mean_edge = 0.;
  for (auto e : edges(original)) {
    const std::size_t a = get(vim, source(e, original)), b = get(vim, target(e, original));
    const double l = std::sqrt(CGAL::to_double(CGAL::squared_distance(po[a], po[b])));
    mean_incident[a] += l;
    mean_incident[b] += l;
    ++degree[a];
    ++degree[b];
    edge_list.emplace_back(a, b);
    mean_edge += l;
  }
  mean_edge /= double(std::max<std::size_t>(1, edge_list.size()));
  for (std::size_t i = 0; i < n; ++i) mean_incident[i] /= double(std::max(1, degree[i]));

  // nearest suspect vertex of every original vertex; a suspect vertex claimed by several
  // original vertices goes to the closest claim
  typename Search::Tree suspect_tree(ps.begin(), ps.end());
  std::map<std::pair<double, std::pair<double, double>>, std::size_t> index_of_point;
  for (std::size_t k = 0; k < ps.size(); ++k)
    index_of_point[{CGAL::to_double(ps[k].x()), {CGAL::to_double(ps[k].y()), CGAL::to_double(ps[k].z())}}] = k;
  const double reach = std::max(o.match_fraction, o.neighborhood_match_fraction);
  std::vector<std::size_t> claim(n, std::size_t(-1));
  std::vector<double> claim_distance(n, 0.);
  std::vector<std::size_t> owner(ps.size(), std::size_t(-1));
  for (std::size_t i = 0; i < n; ++i) {
    Search s(suspect_tree, po[i], 1);
    const Point q = s.begin()->first;
    const double d = std::sqrt(CGAL::to_double(CGAL::squared_distance(q, po[i])));
    if (!(d < reach * mean_incident[i])) continue;
    const std::size_t k = index_of_point[{CGAL::to_double(q.x()), {CGAL::to_double(q.y()), CGAL::to_double(q.z())}}];
    if (owner[k] != std::size_t(-1) && claim_distance[owner[k]] <= d) continue;
    if (owner[k] != std::size_t(-1)) claim[owner[k]] = std::size_t(-1);
    owner[k] = i;
    claim[i] = k;
    claim_distance[i] = d;
  }
  // the looser pairs must be confirmed by their neighbourhoods (decided on the tentative
  // claims, then dropped together)
  if (o.neighborhood_match_fraction > o.match_fraction) {
    std::vector<std::vector<std::size_t>> around_original(n), around_suspect(ps.size());
    for (const auto& [a, b] : edge_list) {
      around_original[a].push_back(b);
      around_original[b].push_back(a);
    }
    const auto sim = internal::make_vertex_indices(suspect);
    for (auto e : edges(suspect)) {
      const std::size_t a = get(sim, source(e, suspect)), b = get(sim, target(e, suspect));
      around_suspect[a].push_back(b);
      around_suspect[b].push_back(a);
    }
    std::vector<std::size_t> dropped;
    for (std::size_t i = 0; i < n; ++i) {
      if (claim[i] == std::size_t(-1) || claim_distance[i] < o.match_fraction * mean_incident[i]) continue;
      const auto& ring = around_original[i];
      std::size_t agree = 0;
      for (std::size_t k2 : around_suspect[claim[i]])
        agree += owner[k2] != std::size_t(-1) && std::find(ring.begin(), ring.end(), owner[k2]) != ring.end();
      if (around_suspect[claim[i]].size() != ring.size() || 4 * agree < 3 * ring.size()) dropped.push_back(i);
    }
    for (std::size_t i : dropped) {
      owner[claim[i]] = std::size_t(-1);
      claim[i] = std::size_t(-1);
    }
  }

  Tree surface(faces(suspect).first, faces(suspect).second, suspect);
  surface.accelerate_distance_queries();

  Resampling_result<Point> r;
  r.positions = po;
  r.missing.assign(n, 0);
  std::vector<char> fixed(n, 0);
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
    r.positions[i] = c;
    ++r.projected;
  }
  if (r.projected == 0) return r;

  // Minimise  sum_i |N_i (x_i - c_i)|^2 + c_d * sum_edges |(x_i - x_j) - (o_i - o_j)|^2  over the
  // projected vertices x_i, the others held fixed, where c_i is the nearest point of the suspect
  // to x_i and N_i = n n^T + t (I - n n^T) weighs the distance along the suspect's normal n
  // fully and the tangential offset by t: the distance to the surface is linearised as a
  // distance to its tangent plane, so the springs (rest vectors from the original) carry the
  // matched vertices' tangential displacement to their projected neighbours. One 3m x 3m SPD
  // system per round, solved by CG; the nearest points are recomputed between rounds.
  std::vector<std::ptrdiff_t> slot(n, -1);
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!fixed[i]) slot[i] = std::ptrdiff_t(m++);
  const double cd = o.deformation_weight, t = o.tangential_weight;
  const Eigen::Index size = Eigen::Index(3 * m);
  Eigen::VectorXd x(size);
  for (std::size_t i = 0; i < n; ++i)
    if (slot[i] >= 0)
      for (int c = 0; c < 3; ++c) x[3 * slot[i] + c] = CGAL::to_double(r.positions[i][c]);
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
  cg.setMaxIterations(o.cg_iterations);
  cg.setTolerance(1e-10);
  for (int round = 0; round < std::max(1, o.projection_rounds); ++round) {
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(size);
    for (std::size_t i = 0; i < n; ++i) {
      if (slot[i] < 0) continue;
      const Point xi(x[3 * slot[i]], x[3 * slot[i] + 1], x[3 * slot[i] + 2]);
      const auto hit = surface.closest_point_and_primitive(xi);
      const auto h = halfedge(hit.second, suspect);
      const Point& p0 = get(CGAL::vertex_point, suspect, source(h, suspect));
      const Point& p1 = get(CGAL::vertex_point, suspect, target(h, suspect));
      const Point& p2 = get(CGAL::vertex_point, suspect, target(next(h, suspect), suspect));
      const auto fn = CGAL::cross_product(p1 - p0, p2 - p0);
      Eigen::Vector3d nrm(CGAL::to_double(fn.x()), CGAL::to_double(fn.y()), CGAL::to_double(fn.z()));
      const double len = nrm.norm();
      Eigen::Matrix3d N = Eigen::Matrix3d::Identity();
      if (len > 0.) {
        nrm /= len;
        N = nrm * nrm.transpose() + t * (Eigen::Matrix3d::Identity() - nrm * nrm.transpose());
      }
      const Eigen::Vector3d ci(CGAL::to_double(hit.first.x()), CGAL::to_double(hit.first.y()),
                               CGAL::to_double(hit.first.z()));
      const Eigen::Vector3d b = N * ci;
      for (int u = 0; u < 3; ++u) {
        rhs[3 * slot[i] + u] += b[u];
        for (int v = 0; v < 3; ++v)
          if (N(u, v) != 0.) trip.emplace_back(3 * slot[i] + u, 3 * slot[i] + v, N(u, v));
      }
    }
    for (const auto& [a, b] : edge_list) {
      for (const auto& [i, j] : {std::make_pair(a, b), std::make_pair(b, a)}) {
        if (slot[i] < 0) continue;
        for (int c = 0; c < 3; ++c) {
          trip.emplace_back(3 * slot[i] + c, 3 * slot[i] + c, cd);
          rhs[3 * slot[i] + c] += cd * (CGAL::to_double(po[i][c]) - CGAL::to_double(po[j][c]));
          if (slot[j] >= 0) trip.emplace_back(3 * slot[i] + c, 3 * slot[j] + c, -cd);
          else rhs[3 * slot[i] + c] += cd * CGAL::to_double(r.positions[j][c]);
        }
      }
    }
    Eigen::SparseMatrix<double> A(size, size);
    A.setFromTriplets(trip.begin(), trip.end());
    cg.compute(A);
    x = cg.solveWithGuess(rhs, x);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (slot[i] >= 0) r.positions[i] = Point(x[3 * slot[i]], x[3 * slot[i] + 1], x[3 * slot[i] + 2]);
  return r;
}

} // namespace cgal_wm

#endif // CGAL_WM_RESAMPLING_H
