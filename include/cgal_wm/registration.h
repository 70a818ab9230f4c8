// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_REGISTRATION_H
#define CGAL_WM_REGISTRATION_H

/// \file registration.h
/// Automatic similarity registration of a suspect onto the original (docs/algorithm.md §8):
/// an initial alignment from surface moments, with every principal-axis sign and order
/// ambiguity tried, then a trimmed ICP whose step is the closed-form least-squares similarity.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/metrics.h>
#include <cgal_wm/random.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Kernel_traits.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_registration Registration

/// \ingroup cgal_wm_registration
/// `x -> scale * rotation * x + translation`.
struct Similarity {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.;

  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const { return scale * (rotation * x) + translation; }
  /// The inverse transform.
  Similarity inverse() const
  {
    Similarity s;
    s.rotation = rotation.transpose();
    s.scale = 1. / scale;
    s.translation = -(s.scale * (s.rotation * translation));
    return s;
  }
};

/// \ingroup cgal_wm_registration
/// Parameters of `register_suspect()`.
struct Registration_options {
  /// Fraction of the point pairs with the largest distances left out of the ICP steps and of
  /// the energy that rank the initial alignments, so that cropped or added parts do not bias
  /// them. Default 0.1.
  double trim = 0.1;
  /// The same for the final refinement, where it also keeps the watermark itself from biasing
  /// the fit (on a marked copy the farthest pairs are the marks). Default 0.5.
  double final_trim = 0.5;
  /// ICP iterations for each initial alignment that survives the screening. Default 8.
  unsigned trial_iterations = 8;
  /// ICP iterations from the best initial alignment. Default 100.
  unsigned iterations = 100;
  /// Stop when a step moves the kept points by less than this fraction of the original's
  /// bounding-box diagonal (RMS), or when it does not lower the energy. Default 1e-10.
  double tolerance = 1e-10;
  /// At most this many suspect vertices are used (an evenly strided subset). Default 20000.
  std::size_t max_points = 20000;
  /// At most this many of them are used to rank the initial alignments that survive the
  /// screening. Default 1500.
  std::size_t trial_points = 1500;
  /// Rotations drawn at random (from a fixed seed, so registration is deterministic) besides
  /// the 24 principal-axis alignments: when a quarter of the model is cropped, its principal
  /// axes no longer match the original's, and only a search over all rotations finds the
  /// pose. Default 512 (about one rotation per 20 degrees).
  std::size_t random_rotations = 512;
  /// Every initial alignment is first screened by `screening_iterations` ICP steps on
  /// `screening_points` points; the `candidates` best ones go on to the trial stage.
  /// Defaults 6, 100 and 8.
  unsigned screening_iterations = 6;
  std::size_t screening_points = 100;
  std::size_t candidates = 8;
};

/// \ingroup cgal_wm_registration
/// The result of a registration.
struct Registration_result {
  /// Maps suspect coordinates into the original's frame.
  Similarity transform;
  /// RMS distance of the kept (untrimmed) pairs after registration, relative to the
  /// original's bounding-box diagonal.
  double residual = 0.;
  /// ICP iterations run from the best initial alignment.
  unsigned iterations = 0;
};

/// \ingroup cgal_wm_registration
/// Applies `s` to every vertex of `tm`.
template <typename TriangleMesh>
void apply_similarity(TriangleMesh& tm, const Similarity& s)
{
  auto vpm = get(CGAL::vertex_point, tm);
  using Point = typename boost::property_traits<decltype(vpm)>::value_type;
  for (auto v : vertices(tm)) {
    const Point p = get(vpm, v);
    const Eigen::Vector3d x = s(Eigen::Vector3d(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())));
    put(vpm, v, Point(x.x(), x.y(), x.z()));
  }
}

namespace internal {

// Area-weighted centroid and covariance of a triangle soup (exact second moments of the
// surface, so that they do not depend on how the surface is sampled by vertices).
inline void surface_moments(const std::vector<Eigen::Vector3d>& p, const std::vector<std::array<std::size_t, 3>>& f,
                            Eigen::Vector3d& centroid, Eigen::Matrix3d& covariance, double& area)
{
  area = 0.;
  centroid.setZero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (const auto& t : f) {
    const Eigen::Vector3d &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
    const double A = 0.5 * (b - a).cross(c - a).norm();
    area += A;
    centroid += A * (a + b + c) / 3.;
    // ∫ x xᵀ dA over a triangle = A/12 (Σ v vᵀ + (Σ v)(Σ v)ᵀ)
    const Eigen::Vector3d s = a + b + c;
    second += A / 12. * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (!(area > 0.)) throw Invalid_mesh_error("cgal_wm: a mesh of zero area cannot be registered");
  centroid /= area;
  covariance = second / area - centroid * centroid.transpose();
}

// Closed-form least-squares similarity mapping xs onto ys (Umeyama 1991), with the scale kept
// in [min_scale, max_scale]: nearest-point pairs from the suspect alone would otherwise let the
// fit shrink the suspect onto a point of the original.
inline Similarity fit_similarity(const std::vector<Eigen::Vector3d>& xs, const std::vector<Eigen::Vector3d>& ys,
                                 double min_scale = 0., double max_scale = std::numeric_limits<double>::infinity())
{
  const double n = double(xs.size());
  Eigen::Vector3d mx = Eigen::Vector3d::Zero(), my = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < xs.size(); ++i) {
    mx += xs[i];
    my += ys[i];
  }
  mx /= n;
  my /= n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double var = 0.;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    cov += (ys[i] - my) * (xs[i] - mx).transpose();
    var += (xs[i] - mx).squaredNorm();
  }
  cov /= n;
  var /= n;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.) D(2, 2) = -1.;
  Similarity s;
  s.rotation = svd.matrixU() * D * svd.matrixV().transpose();
  s.scale = var > 0. ? (svd.singularValues().asDiagonal() * D).trace() / var : 1.;
  s.scale = std::clamp(s.scale, min_scale, max_scale);
  s.translation = my - s.scale * (s.rotation * mx);
  return s;
}

} // namespace internal

/// \ingroup cgal_wm_registration
/// Registers `suspect` onto `original` with a similarity (rotation, translation, uniform
/// scale), with no user input.
///
/// Initial alignment: the identity (for a suspect already in place), then, about the surface
/// centroids and with the ratio of the surfaces' RMS radii as scale, the 24 rotations that map
/// the suspect's principal axes onto the original's (every sign and order) and
/// `random_rotations` more drawn from a fixed seed, for suspects whose axes moved with a crop.
/// Each is screened by a few ICP steps on a small subset of points; the identity and the
/// `candidates` best go on to `trial_iterations` steps on more points, and the lowest trimmed
/// energy wins and is refined to convergence on all of them. An ICP step pairs every used
/// suspect vertex with its nearest point on the original (AABB tree), drops the `trim`
/// fraction of pairs with the largest distances, and fits the least-squares similarity in
/// closed form; the refinement replaces that fit by a linearised point-to-plane step (with a
/// 1% point-to-point term), which does not crawl where the surfaces slide along each other.
/// The energy is the mean squared distance of the kept pairs.
///
/// \tparam TriangleMesh a model of `FaceListGraph` with an internal point map (both meshes)
/// \throws Invalid_mesh_error for empty or zero-area meshes
template <typename TriangleMesh>
Registration_result register_suspect(const TriangleMesh& original, const TriangleMesh& suspect,
                                     const Registration_options& o = Registration_options())
{
  using Point = typename boost::property_traits<
      typename boost::property_map<TriangleMesh, CGAL::vertex_point_t>::const_type>::value_type;
  using K = typename CGAL::Kernel_traits<Point>::Kernel;
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<TriangleMesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

  auto read = [](const TriangleMesh& m, std::vector<Eigen::Vector3d>& p, std::vector<std::array<std::size_t, 3>>& f) {
    auto vim = internal::make_vertex_indices(m);
    for (auto v : vertices(m)) {
      const auto& q = get(CGAL::vertex_point, m, v);
      p.emplace_back(CGAL::to_double(q.x()), CGAL::to_double(q.y()), CGAL::to_double(q.z()));
    }
    for (const auto& t : internal::read_faces(m, vim)) f.push_back({t[0], t[1], t[2]});
  };
  std::vector<Eigen::Vector3d> po, ps;
  std::vector<std::array<std::size_t, 3>> fo, fs;
  const auto vim_original = internal::make_vertex_indices(original);
  read(original, po, fo);
  read(suspect, ps, fs);
  if (po.empty() || ps.empty()) throw Invalid_mesh_error("cgal_wm: cannot register an empty mesh");
  Eigen::Vector3d co, cs;
  Eigen::Matrix3d Co, Cs;
  double ao, as;
  internal::surface_moments(po, fo, co, Co, ao);
  internal::surface_moments(ps, fs, cs, Cs, as);
  const double diag = bounding_box_diagonal(original);

  // scale estimate from the RMS radii of the surfaces; ICP may move it by a factor 2 at most
  const double s0 = std::sqrt(Co.trace() / std::max(Cs.trace(), std::numeric_limits<double>::min()));

  Tree tree(faces(original).first, faces(original).second, original);
  tree.accelerate_distance_queries();

  std::vector<Eigen::Vector3d> all_used, trial_used, used;
  auto subsample = [&](std::size_t at_most, std::vector<Eigen::Vector3d>& out) {
    const std::size_t stride = std::max<std::size_t>(1, (ps.size() + at_most - 1) / std::max<std::size_t>(1, at_most));
    for (std::size_t i = 0; i < ps.size(); i += stride) out.push_back(ps[i]);
  };
  subsample(o.max_points, all_used);
  subsample(std::min(o.trial_points, o.max_points), trial_used);

  std::vector<Eigen::Vector3d> xs, ys, ns;
  std::vector<std::pair<double, std::size_t>> order;
  double trim = o.trim;
  bool with_normals = false;
  // The screening of the initial alignments pairs points with the nearest original vertex (a
  // k-d tree) instead of the nearest surface point, far cheaper from the poor poses most
  // candidates start in, and fits rigid motions at the moment scale.
  bool to_vertices = false;
  using Search_traits = CGAL::Search_traits_3<K>;
  using Search = CGAL::Orthogonal_k_neighbor_search<Search_traits>;
  std::vector<Point> original_points;
  for (const auto& p : po) original_points.emplace_back(p.x(), p.y(), p.z());
  const typename Search::Tree vertex_tree(original_points.begin(), original_points.end());
  // Pairs every used point (under T) with its nearest point on the original, keeps all but
  // the `trim` farthest; kx are the suspect points, ky their partners, kn the original's
  // normals there (when `with_normals`). Returns the mean squared distance of the kept pairs.
  auto pair_up = [&](const Similarity& T, std::vector<Eigen::Vector3d>& kx, std::vector<Eigen::Vector3d>& ky,
                     std::vector<Eigen::Vector3d>& kn) {
    xs.resize(used.size());
    ys.resize(used.size());
    ns.resize(with_normals ? used.size() : 0);
    order.resize(used.size());
    for (std::size_t i = 0; i < used.size(); ++i) {
      xs[i] = T(used[i]);
      const Point q(xs[i].x(), xs[i].y(), xs[i].z());
      if (to_vertices) {
        const Search nearest(vertex_tree, q, 1);
        const Point c = nearest.begin()->first; // a copy: the iterator hands out a temporary
        ys[i] = Eigen::Vector3d(CGAL::to_double(c.x()), CGAL::to_double(c.y()), CGAL::to_double(c.z()));
      } else if (with_normals) {
        const auto hit = tree.closest_point_and_primitive(q);
        ys[i] = Eigen::Vector3d(CGAL::to_double(hit.first.x()), CGAL::to_double(hit.first.y()),
                                CGAL::to_double(hit.first.z()));
        const auto h = halfedge(hit.second, original);
        const auto& a = po[get(vim_original, source(h, original))];
        const auto& b = po[get(vim_original, target(h, original))];
        const auto& c = po[get(vim_original, target(next(h, original), original))];
        const Eigen::Vector3d n = (b - a).cross(c - a);
        ns[i] = n.norm() > 0. ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
      } else {
        const auto c = tree.closest_point(q);
        ys[i] = Eigen::Vector3d(CGAL::to_double(c.x()), CGAL::to_double(c.y()), CGAL::to_double(c.z()));
      }
      order[i] = {(xs[i] - ys[i]).squaredNorm(), i};
    }
    const std::size_t keep = std::max<std::size_t>(3, std::size_t(double(used.size()) * (1. - trim)));
    std::nth_element(order.begin(), order.begin() + std::ptrdiff_t(std::min(keep, order.size()) - 1), order.end());
    kx.clear();
    ky.clear();
    kn.clear();
    double e = 0.;
    for (std::size_t k = 0; k < std::min(keep, order.size()); ++k) {
      kx.push_back(used[order[k].second]);
      ky.push_back(ys[order[k].second]);
      if (with_normals) kn.push_back(ns[order[k].second]);
      e += order[k].first;
    }
    return e / double(kx.size());
  };
  // One ICP step: the closed-form point-to-point similarity, or (with normals) a linearised
  // point-to-plane step, which converges in far fewer steps where surfaces slide along each
  // other; a 1% point-to-point term keeps it well posed on flat parts.
  auto step = [&](const Similarity& T, const std::vector<Eigen::Vector3d>& kx, const std::vector<Eigen::Vector3d>& ky,
                  const std::vector<Eigen::Vector3d>& kn) {
    // screening keeps the moment scale: free scale against nearest vertices shrinks the suspect
    if (to_vertices) return internal::fit_similarity(kx, ky, T.scale, T.scale);
    if (!with_normals) return internal::fit_similarity(kx, ky, 0.5 * s0, 2. * s0);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& x : kx) c += T(x);
    c /= double(kx.size());
    Eigen::Matrix<double, 7, 7> A = Eigen::Matrix<double, 7, 7>::Zero();
    Eigen::Matrix<double, 7, 1> rhs = Eigen::Matrix<double, 7, 1>::Zero();
    const double point_weight = 0.01;
    for (std::size_t i = 0; i < kx.size(); ++i) {
      const Eigen::Vector3d x = T(kx[i]), u = x - c, d = x - ky[i];
      // unknowns (omega, sigma, tau): x -> c + (1 + sigma) R(omega) (x - c) + tau, linearised
      Eigen::Matrix<double, 3, 7> J;
      J.block<3, 3>(0, 0) << 0., u.z(), -u.y(), -u.z(), 0., u.x(), u.y(), -u.x(), 0.; // omega x u
      J.col(3) = u;
      J.block<3, 3>(0, 4) = Eigen::Matrix3d::Identity();
      const Eigen::Matrix<double, 1, 7> a = kn[i].transpose() * J;
      A += a.transpose() * a + point_weight * J.transpose() * J;
      rhs -= a.transpose() * kn[i].dot(d) + point_weight * J.transpose() * d;
    }
    const Eigen::Matrix<double, 7, 1> z = A.ldlt().solve(rhs);
    if (!z.allFinite()) return T;
    const Eigen::Vector3d omega = z.head<3>();
    const Eigen::Matrix3d R =
        omega.norm() > 0. ? Eigen::AngleAxisd(omega.norm(), omega / omega.norm()).toRotationMatrix()
                          : Eigen::Matrix3d::Identity();
    const double f = 1. + z[3];
    Similarity n;
    n.rotation = R * T.rotation;
    n.scale = std::clamp(f * T.scale, 0.5 * s0, 2. * s0);
    const double fs = n.scale / T.scale;
    n.translation = c + fs * (R * (T.translation - c)) + z.tail<3>();
    return n;
  };
  auto icp = [&](Similarity T, unsigned iterations, double& energy, unsigned& ran) {
    std::vector<Eigen::Vector3d> kx, ky, kn;
    energy = pair_up(T, kx, ky, kn);
    for (ran = 0; ran < iterations; ++ran) {
      const Similarity next = step(T, kx, ky, kn);
      double moved = 0.;
      for (const auto& x : kx) moved += (next(x) - T(x)).squaredNorm();
      std::vector<Eigen::Vector3d> nx, ny, nn;
      const double e = pair_up(next, nx, ny, nn);
      const bool done = e >= energy || std::sqrt(moved / double(kx.size())) < o.tolerance * diag;
      if (e <= energy) {
        T = next;
        energy = e;
        kx.swap(nx);
        ky.swap(ny);
        kn.swap(nn);
      }
      if (done) break;
    }
    return T;
  };

  // Initial alignments: the identity (a suspect that is already in place stays there), the 24
  // rotations that map the suspect's principal axes onto the original's, and random rotations
  // about the centroids; all are screened cheaply, the best few refined further.
  std::vector<Similarity> starts;
  {
    Similarity I;
    I.scale = std::clamp(1., 0.5 * s0, 2. * s0);
    I.translation = (1. - I.scale) * cs; // scale about the suspect centroid, no other motion
    starts.push_back(I);
  }
  auto about_centroids = [&](const Eigen::Matrix3d& R) {
    Similarity T;
    T.rotation = R;
    T.scale = s0;
    T.translation = co - s0 * (R * cs);
    return T;
  };
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eo(Co), es(Cs);
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& perm : perms)
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) P(r, perm[r]) = (signs >> r & 1) ? -1. : 1.;
      const Eigen::Matrix3d R = eo.eigenvectors() * P * es.eigenvectors().transpose();
      if (R.determinant() < 0.) continue; // rotations only: 24 of the 48
      starts.push_back(about_centroids(R));
    }
  Keyed_generator g("cgal_wm registration", "rotations");
  for (std::size_t k = 0; k < o.random_rotations; ++k) {
    Eigen::Quaterniond q;
    do {
      q = Eigen::Quaterniond(2. * g.uniform01() - 1., 2. * g.uniform01() - 1., 2. * g.uniform01() - 1.,
                             2. * g.uniform01() - 1.);
    } while (q.norm() > 1. || q.norm() < 0.1);
    starts.push_back(about_centroids(q.normalized().toRotationMatrix()));
  }
  std::vector<std::pair<double, std::size_t>> screened;
  if (starts.size() > o.candidates) {
    used.clear();
    subsample(std::min(o.screening_points, o.trial_points), used);
    to_vertices = true;
    for (std::size_t k = 0; k < starts.size(); ++k) {
      double e;
      unsigned ran;
      starts[k] = icp(starts[k], o.screening_iterations, e, ran);
      screened.emplace_back(e, k);
    }
    // the identity always goes on (a copy in place must not lose to a lucky screening)
    std::sort(screened.begin() + 1, screened.end());
    screened.resize(std::max<std::size_t>(1, o.candidates));
    to_vertices = false;
  } else {
    for (std::size_t k = 0; k < starts.size(); ++k) screened.emplace_back(0., k);
  }
  Similarity best;
  double best_e = std::numeric_limits<double>::infinity();
  used = trial_used;
  for (const auto& [ignored, k] : screened) {
    double e;
    unsigned ran;
    const Similarity T = icp(starts[k], o.trial_iterations, e, ran);
    if (e < best_e) {
      best_e = e;
      best = T;
    }
  }
  Registration_result r;
  double e;
  used = all_used;
  unsigned first = 0;
  with_normals = true;                       // point-to-plane steps from here on:
  best = icp(best, o.iterations, e, first); // converge with the ranking trim first,
  trim = o.final_trim;                       // then refine without the farthest half
  r.transform = icp(best, o.iterations, e, r.iterations);
  r.iterations += first;
  r.residual = std::sqrt(e) / diag;
  return r;
}

} // namespace cgal_wm

#endif // CGAL_WM_REGISTRATION_H
