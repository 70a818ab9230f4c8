// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_RESAMPLING_STAGES_H
#define CGAL_WM_INTERNAL_RESAMPLING_STAGES_H

// The stages of resample_onto_original() (docs/algorithm.md §9): matching original vertices
// to their nearest suspect vertices, confirming the loose matches by their neighbourhoods,
// projecting the others onto the suspect's surface (or reporting them missing), and relaxing
// the projected vertices with springs of the original's edge vectors.

#include <cgal_wm/internal/geometry.h>
#include <cgal_wm/internal/parallel.h>

#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

namespace cgal_wm {
namespace internal {

constexpr std::size_t no_vertex = std::size_t(-1);

// Option values of a resampling, initialised to the defaults of the named parameters of
// resample_onto_original() (where they are documented; `resampling_defaults` is one of these).
struct Resampling_settings {
  double match_fraction = 0.1, neighborhood_match_fraction = 0.5, missing_edges = 2.;
  double deformation_weight = 100., tangential_weight = 0.01;
  int projection_rounds = 1, cg_iterations = 500;
  unsigned threads = 1;
};

// The original's edges by vertex index, with the mean length of the edges at each vertex and
// over the whole mesh.
struct Edge_lengths {
  std::vector<std::pair<std::size_t, std::size_t>> edges;
  std::vector<double> mean_incident;
  std::vector<int> degree;
  double mean = 0.;
};

template <typename TriangleMesh, typename VertexIndexMap, typename Point>
Edge_lengths edge_lengths(const TriangleMesh& tm, const VertexIndexMap& vim, const std::vector<Point>& p)
{
  Edge_lengths L;
  L.mean_incident.assign(p.size(), 0.);
  L.degree.assign(p.size(), 0);
  for (auto e : edges(tm)) {
    const std::size_t a = get(vim, source(e, tm)), b = get(vim, target(e, tm));
    const double l = std::sqrt(CGAL::to_double(CGAL::squared_distance(p[a], p[b])));
    L.mean_incident[a] += l;
    L.mean_incident[b] += l;
    ++L.degree[a];
    ++L.degree[b];
    L.edges.emplace_back(a, b);
    L.mean += l;
  }
  L.mean /= double(std::max<std::size_t>(1, L.edges.size()));
  for (std::size_t i = 0; i < p.size(); ++i) L.mean_incident[i] /= double(std::max(1, L.degree[i]));
  return L;
}

// Which suspect vertex each original vertex claims (`claim`, no_vertex for none) and which
// original vertex holds each suspect vertex (`owner`).
struct Vertex_matches {
  std::vector<std::size_t> claim, owner;
  std::vector<double> distance; // of each claim
};

// A suspect vertex as near to `q` as `k` (at distance `d`) that no original vertex holds:
// where suspect vertices coincide, the nearest-point query returns the same one for every
// original vertex at that spot. no_vertex if there is none.
template <typename Point>
std::size_t free_vertex_at_same_distance(const Indexed_point_tree<Point>& tree, const std::vector<Point>& ps,
                                         const Point& q, double d, const std::vector<std::size_t>& owner)
{
  constexpr std::size_t tie_candidates = 8;
  for (std::size_t c : tree.nearest(q, tie_candidates))
    if (owner[c] == no_vertex && std::sqrt(CGAL::to_double(CGAL::squared_distance(ps[c], q))) == d) return c;
  return no_vertex;
}

// Matching: every original vertex claims its nearest suspect vertex when it is closer than
// `reach` of its mean incident edge length; a suspect vertex claimed twice goes to the closer
// claim, unless a coincident copy of it is still free. The nearest vertices are found on
// `threads` threads, the claims then settled in vertex order.
template <typename Point>
Vertex_matches match_nearest_vertices(const std::vector<Point>& po, const std::vector<Point>& ps,
                                      const Edge_lengths& L, double reach, unsigned threads = 1)
{
  const Indexed_point_tree<Point> tree(ps);
  std::vector<std::size_t> nearest(po.size());
  parallel_for(po.size(), threads, [&](std::size_t i) { nearest[i] = tree.nearest(po[i]); });
  Vertex_matches m;
  m.claim.assign(po.size(), no_vertex);
  m.distance.assign(po.size(), 0.);
  m.owner.assign(ps.size(), no_vertex);
  for (std::size_t i = 0; i < po.size(); ++i) {
    std::size_t k = nearest[i];
    const double d = std::sqrt(CGAL::to_double(CGAL::squared_distance(ps[k], po[i])));
    if (!(d < reach * L.mean_incident[i])) continue;
    if (m.owner[k] != no_vertex && m.distance[m.owner[k]] <= d) {
      k = free_vertex_at_same_distance(tree, ps, po[i], d, m.owner);
      if (k == no_vertex) continue;
    }
    if (m.owner[k] != no_vertex) m.claim[m.owner[k]] = no_vertex;
    m.owner[k] = i;
    m.claim[i] = k;
    m.distance[i] = d;
  }
  return m;
}

// Confirmation: a claim farther than `match_fraction` of the mean incident edge length stands
// only when the neighbourhoods agree (same degree, and three quarters of the suspect vertex's
// neighbours claimed by neighbours of the original vertex). Decided on the tentative claims,
// then dropped together.
inline void confirm_loose_matches(Vertex_matches& m, const std::vector<std::vector<std::size_t>>& around_original,
                                  const std::vector<std::vector<std::size_t>>& around_suspect, const Edge_lengths& L,
                                  double match_fraction)
{
  std::vector<std::size_t> dropped;
  for (std::size_t i = 0; i < m.claim.size(); ++i) {
    if (m.claim[i] == no_vertex || m.distance[i] < match_fraction * L.mean_incident[i]) continue;
    const auto& ring = around_original[i];
    std::size_t agree = 0;
    for (std::size_t k2 : around_suspect[m.claim[i]])
      agree += m.owner[k2] != no_vertex && std::find(ring.begin(), ring.end(), m.owner[k2]) != ring.end();
    if (around_suspect[m.claim[i]].size() != ring.size() || 4 * agree < 3 * ring.size()) dropped.push_back(i);
  }
  for (std::size_t i : dropped) {
    m.owner[m.claim[i]] = no_vertex;
    m.claim[i] = no_vertex;
  }
}

// Projection: matched vertices take the suspect's position; the others go to their nearest
// point on the suspect, or are missing (original position kept) beyond `max_distance`.
// `fixed` flags the matched and missing ones. Returns the number of projected vertices. The
// nearest points are found on `threads` threads.
template <typename Point, typename Tree, typename Result>
std::size_t project_unmatched(const std::vector<Point>& po, const std::vector<Point>& ps, const Vertex_matches& m,
                              const Tree& surface, double max_distance, Result& r, std::vector<char>& fixed,
                              unsigned threads = 1)
{
  r.positions = po;
  r.missing.assign(po.size(), 0);
  fixed.assign(po.size(), 0);
  std::vector<Point> nearest(po.size());
  parallel_for(po.size(), threads, [&](std::size_t i) {
    if (m.claim[i] == no_vertex) nearest[i] = internal::closest_point_and_primitive(surface, po[i]).first;
  });
  for (std::size_t i = 0; i < po.size(); ++i) {
    if (m.claim[i] != no_vertex) {
      r.positions[i] = ps[m.claim[i]];
      fixed[i] = 1;
      ++r.matched;
      continue;
    }
    const Point& c = nearest[i];
    if (std::sqrt(CGAL::to_double(CGAL::squared_distance(c, po[i]))) > max_distance) {
      r.missing[i] = 1;
      fixed[i] = 1;
      ++r.missing_count;
      continue;
    }
    r.positions[i] = c;
    ++r.projected;
  }
  return r.projected;
}

// The data term of one relaxation round: for every free vertex (slot >= 0) at x, the weight
// N = n nᵀ + t (I − n nᵀ) of its offset from its nearest point c on the suspect (n the face
// normal there; N = I on a degenerate face), as triplets, and N c on the right-hand side.
// The nearest points are found on `threads` threads, the terms then added in vertex order.
template <typename Point, typename TriangleMesh, typename VertexPointMap, typename Tree>
void add_projection_terms(const Eigen::VectorXd& x, const std::vector<std::ptrdiff_t>& slot, const Tree& surface,
                          const TriangleMesh& suspect, const VertexPointMap& vpm, double t,
                          std::vector<Eigen::Triplet<double>>& trip, Eigen::VectorXd& rhs, unsigned threads = 1)
{
  std::vector<Eigen::Vector3d> near(slot.size()), normal(slot.size());
  parallel_for(slot.size(), threads, [&](std::size_t i) {
    if (slot[i] < 0) return;
    const Eigen::Index s = 3 * slot[i];
    const auto hit = internal::closest_point_and_primitive(surface, Point(x[s], x[s + 1], x[s + 2]));
    near[i] = to_eigen(hit.first);
    normal[i] = unit_face_normal(hit.second, suspect, vpm);
  });
  for (std::size_t i = 0; i < slot.size(); ++i) {
    if (slot[i] < 0) continue;
    const Eigen::Index s = 3 * slot[i];
    const Eigen::Vector3d& nrm = normal[i];
    Eigen::Matrix3d N = Eigen::Matrix3d::Identity();
    if (nrm.squaredNorm() > 0.) N = nrm * nrm.transpose() + t * (Eigen::Matrix3d::Identity() - nrm * nrm.transpose());
    const Eigen::Vector3d b = N * near[i];
    for (int u = 0; u < 3; ++u) {
      rhs[s + u] += b[u];
      for (int v = 0; v < 3; ++v)
        if (N(u, v) != 0.) trip.emplace_back(s + u, s + v, N(u, v));
    }
  }
}

// The spring term: c_d |(x_i − x_j) − (o_i − o_j)|² over the original's edges, with the
// positions of fixed vertices (slot < 0) on the right-hand side.
template <typename Point>
void add_spring_terms(const Edge_lengths& L, const std::vector<Point>& po, const std::vector<Point>& positions,
                      const std::vector<std::ptrdiff_t>& slot, double cd, std::vector<Eigen::Triplet<double>>& trip,
                      Eigen::VectorXd& rhs)
{
  for (const auto& [a, b] : L.edges)
    for (const auto& [i, j] : {std::make_pair(a, b), std::make_pair(b, a)}) {
      if (slot[i] < 0) continue;
      for (int c = 0; c < 3; ++c) {
        trip.emplace_back(3 * slot[i] + c, 3 * slot[i] + c, cd);
        rhs[3 * slot[i] + c] += cd * (CGAL::to_double(po[i][c]) - CGAL::to_double(po[j][c]));
        if (slot[j] >= 0) trip.emplace_back(3 * slot[i] + c, 3 * slot[j] + c, -cd);
        else rhs[3 * slot[i] + c] += cd * CGAL::to_double(positions[j][c]);
      }
    }
}

// Relaxation: minimises Σ |N_i (x_i − c_i)|² + c_d Σ_edges |(x_i − x_j) − (o_i − o_j)|² over the
// vertices not `fixed`, the others held; one 3m × 3m SPD system per round (CG), the nearest
// points recomputed between rounds. `positions` holds the projections on entry.
template <typename Point, typename TriangleMesh, typename VertexPointMap, typename Tree>
void relax_projected(const std::vector<Point>& po, const Edge_lengths& L, const std::vector<char>& fixed,
                     const Tree& surface, const TriangleMesh& suspect, const VertexPointMap& vpm,
                     const Resampling_settings& o, std::vector<Point>& positions)
{
  std::vector<std::ptrdiff_t> slot(po.size(), -1);
  std::size_t m = 0;
  for (std::size_t i = 0; i < po.size(); ++i)
    if (!fixed[i]) slot[i] = std::ptrdiff_t(m++);
  const Eigen::Index size = Eigen::Index(3 * m);
  Eigen::VectorXd x(size);
  for (std::size_t i = 0; i < po.size(); ++i)
    if (slot[i] >= 0)
      for (int c = 0; c < 3; ++c) x[3 * slot[i] + c] = CGAL::to_double(positions[i][c]);
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
  cg.setMaxIterations(o.cg_iterations);
  cg.setTolerance(1e-10);
  for (int round = 0; round < std::max(1, o.projection_rounds); ++round) {
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(size);
    add_projection_terms<Point>(x, slot, surface, suspect, vpm, o.tangential_weight, trip, rhs, o.threads);
    add_spring_terms(L, po, positions, slot, o.deformation_weight, trip, rhs);
    Eigen::SparseMatrix<double> A(size, size);
    A.setFromTriplets(trip.begin(), trip.end());
    cg.compute(A);
    x = cg.solveWithGuess(rhs, x);
  }
  for (std::size_t i = 0; i < po.size(); ++i)
    if (slot[i] >= 0) positions[i] = Point(x[3 * slot[i]], x[3 * slot[i] + 1], x[3 * slot[i] + 2]);
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_RESAMPLING_STAGES_H
