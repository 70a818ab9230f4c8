// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_REGISTRATION_STAGES_H
#define CGAL_WM_INTERNAL_REGISTRATION_STAGES_H

// The stages of register_suspect() (docs/algorithm.md §8): surface moments and the initial
// alignments they give, the pairing of suspect points with the original, one ICP step
// (closed-form point-to-point or linearised point-to-plane), the ICP loop, and the screening
// that ranks the initial alignments.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/geometry.h>
#include <cgal_wm/internal/parallel.h>
#include <cgal_wm/random.h>
#include <cgal_wm/similarity.h>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace cgal_wm {
namespace internal {

// Option values of a registration, initialised to the defaults of the named parameters of
// register_suspect() (where they are documented; `registration_defaults` is one of these).
struct Registration_settings {
  double trim = 0.1, final_trim = 0.5, tolerance = 1e-10;
  unsigned trial_iterations = 8, iterations = 100, screening_iterations = 6;
  std::size_t max_points = 20000, trial_points = 1500, random_rotations = 512, screening_points = 100, candidates = 8;
  unsigned threads = 1;
};

// Area-weighted centroid and covariance of a triangle soup: exact second moments of the
// surface, so that they do not depend on how the surface is sampled by vertices.
struct Surface_moments {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double area = 0.;
};

inline Surface_moments surface_moments(const std::vector<Eigen::Vector3d>& p, const std::vector<Face_indices>& f)
{
  Surface_moments m;
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (const auto& t : f) {
    const Eigen::Vector3d &a = p[t[0]], &b = p[t[1]], &c = p[t[2]];
    const double A = 0.5 * (b - a).cross(c - a).norm();
    m.area += A;
    m.centroid += A * (a + b + c) / 3.;
    // ∫ x xᵀ dA over a triangle = A/12 (Σ v vᵀ + (Σ v)(Σ v)ᵀ)
    const Eigen::Vector3d s = a + b + c;
    second += A / 12. * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (!(m.area > 0.)) throw Invalid_mesh_error("cgal_wm: a mesh of zero area cannot be registered");
  m.centroid /= m.area;
  m.covariance = second / m.area - m.centroid * m.centroid.transpose();
  return m;
}

// Centroid and covariance of a point set, every point weighing the same: the moments of a
// suspect that has no faces.
inline Surface_moments point_moments(const std::vector<Eigen::Vector3d>& p)
{
  Surface_moments m;
  if (p.empty()) throw Invalid_mesh_error("cgal_wm: cannot register an empty point set");
  for (const auto& x : p) m.centroid += x;
  m.centroid /= double(p.size());
  for (const auto& x : p) m.covariance += (x - m.centroid) * (x - m.centroid).transpose();
  m.covariance /= double(p.size());
  return m;
}

// At most `at_most` of `points`, evenly strided.
inline std::vector<Eigen::Vector3d> strided_subset(const std::vector<Eigen::Vector3d>& points, std::size_t at_most)
{
  std::vector<Eigen::Vector3d> out;
  const std::size_t stride =
      std::max<std::size_t>(1, (points.size() + at_most - 1) / std::max<std::size_t>(1, at_most));
  for (std::size_t i = 0; i < points.size(); i += stride) out.push_back(points[i]);
  return out;
}

// Initial alignments: the identity (scaled about the suspect centroid into the allowed scale
// range, no other motion: a suspect already in place stays there), the 24 rotations that map
// the suspect's principal axes onto the original's (every sign and order with determinant
// +1), and `random_rotations` rotations from a fixed seed; all but the identity about the
// centroids with scale `s0`.
inline std::vector<Similarity> initial_alignments(const Surface_moments& original, const Surface_moments& suspect,
                                                  double s0, std::size_t random_rotations)
{
  std::vector<Similarity> starts;
  Similarity identity;
  identity.scale = std::clamp(1., 0.5 * s0, 2. * s0);
  identity.translation = (1. - identity.scale) * suspect.centroid;
  starts.push_back(identity);
  auto about_centroids = [&](const Eigen::Matrix3d& R) {
    Similarity T;
    T.rotation = R;
    T.scale = s0;
    T.translation = original.centroid - s0 * (R * suspect.centroid);
    return T;
  };
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eo(original.covariance), es(suspect.covariance);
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
  for (std::size_t k = 0; k < random_rotations; ++k) starts.push_back(about_centroids(random_rotation(g)));
  return starts;
}

// How a suspect point finds its partner on the original.
enum class Pairing {
  nearest_vertex,         // screening: the nearest original vertex (k-d tree), rigid at fixed scale
  nearest_point,          // trials: the nearest surface point (AABB tree), point-to-point steps
  nearest_point_and_normal // refinement: the same with the face normal, point-to-plane steps
};

// Kept pairs: suspect points (in the suspect's frame), their partners and, for point-to-plane
// steps, the original's unit normals there; `energy` is their mean squared distance.
struct Point_pairs {
  std::vector<Eigen::Vector3d> x, y, n;
  double energy = 0.;
};

// The original as a registration target: its points, faces (AABB tree) and vertices (k-d tree).
template <typename TriangleMesh, typename VertexPointMap>
class Registration_target {
  using Point = typename boost::property_traits<VertexPointMap>::value_type;
  using Tree = Face_tree<TriangleMesh, VertexPointMap>;

public:
  // A closest point on the original and its face: the start of the next search of the same
  // suspect point. The search stays exact; a start near the answer only prunes it sooner.
  struct Hint {
    typename Tree::Point_and_primitive_id hit;
    bool known = false;
    std::size_t vertex = Nearest_point_tree::none; // the nearest-vertex mode's last answer
  };

  Registration_target(const TriangleMesh& tm, const VertexPointMap& vpm)
      : tm_(tm), vpm_(vpm), points_(point_vector(tm, vpm)), vertex_tree_(to_eigen(points_)),
        faces_tree_(faces(tm).first, faces(tm).second, tm, vpm)
  {
    finish_distance_tree(faces_tree_); // the k-d tree is finished by its own constructor
  }
  Registration_target(const Registration_target&) = delete; // the trees point into the members
  Registration_target& operator=(const Registration_target&) = delete;

  // The partner of `x` (in the original's frame) and, with normals, the face normal there;
  // `hint` starts the search when known and is set to the answer.
  void partner(const Eigen::Vector3d& x, Pairing mode, Eigen::Vector3d& y, Eigen::Vector3d& normal, Hint& hint) const
  {
    if (mode == Pairing::nearest_vertex) {
      hint.vertex = vertex_tree_.nearest(x, hint.vertex);
      y = to_eigen(points_[hint.vertex]);
      return;
    }
    const Point q = to_point<Point>(x);
    hint.hit = hint.known ? internal::closest_point_and_primitive(faces_tree_, q, hint.hit)
                           : internal::closest_point_and_primitive(faces_tree_, q);
    hint.known = true;
    y = to_eigen(hint.hit.first);
    if (mode == Pairing::nearest_point_and_normal) normal = unit_face_normal(hint.hit.second, tm_, vpm_);
  }

private:
  const TriangleMesh& tm_;
  VertexPointMap vpm_;
  std::vector<Point> points_;
  Nearest_point_tree vertex_tree_;
  Face_tree<TriangleMesh, VertexPointMap> faces_tree_;
};

// Pairs every point of `used` (moved by T) with its partner on the original and keeps all but
// the `trim` fraction farthest apart (at least 3).
// `hints`: one per point of `used`, the partners of the previous pairing (Registration_target::Hint).
// The searches run on `threads` threads; the pairs do not depend on it.
template <typename Target>
Point_pairs pair_up(const Target& target, const std::vector<Eigen::Vector3d>& used, const Similarity& T,
                    Pairing mode, double trim, std::vector<typename Target::Hint>& hints, unsigned threads = 1)
{
  const bool with_normals = mode == Pairing::nearest_point_and_normal;
  std::vector<Eigen::Vector3d> ys(used.size()), ns(with_normals ? used.size() : 0);
  std::vector<std::pair<double, std::size_t>> order(used.size());
  hints.resize(used.size());
  parallel_for(used.size(), threads, [&](std::size_t i) {
    const Eigen::Vector3d x = T(used[i]);
    Eigen::Vector3d unused_normal;
    target.partner(x, mode, ys[i], with_normals ? ns[i] : unused_normal, hints[i]);
    order[i] = {(x - ys[i]).squaredNorm(), i};
  });
  const std::size_t keep = std::min(order.size(), std::max<std::size_t>(3, std::size_t(double(used.size()) * (1. - trim))));
  std::nth_element(order.begin(), order.begin() + std::ptrdiff_t(keep - 1), order.end());
  Point_pairs p;
  double e = 0.;
  for (std::size_t k = 0; k < keep; ++k) {
    p.x.push_back(used[order[k].second]);
    p.y.push_back(ys[order[k].second]);
    if (with_normals) p.n.push_back(ns[order[k].second]);
    e += order[k].first;
  }
  p.energy = e / double(p.x.size());
  return p;
}

// A linearised point-to-plane step from T, x -> c + (1 + sigma) R(omega) (x - c) + tau about
// the centroid c of the moved points, with a 1% point-to-point term that keeps it well posed
// on flat parts; the scale stays in [min_scale, max_scale].
inline Similarity point_to_plane_step(const Similarity& T, const Point_pairs& p, double min_scale, double max_scale)
{
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& x : p.x) c += T(x);
  c /= double(p.x.size());
  Eigen::Matrix<double, 7, 7> A = Eigen::Matrix<double, 7, 7>::Zero();
  Eigen::Matrix<double, 7, 1> rhs = Eigen::Matrix<double, 7, 1>::Zero();
  const double point_weight = 0.01;
  for (std::size_t i = 0; i < p.x.size(); ++i) {
    const Eigen::Vector3d x = T(p.x[i]), u = x - c, d = x - p.y[i];
    Eigen::Matrix<double, 3, 7> J;
    J.block<3, 3>(0, 0) << 0., u.z(), -u.y(), -u.z(), 0., u.x(), u.y(), -u.x(), 0.; // omega x u
    J.col(3) = u;
    J.block<3, 3>(0, 4) = Eigen::Matrix3d::Identity();
    const Eigen::Matrix<double, 1, 7> a = p.n[i].transpose() * J;
    A += a.transpose() * a + point_weight * J.transpose() * J;
    rhs -= a.transpose() * p.n[i].dot(d) + point_weight * J.transpose() * d;
  }
  const Eigen::Matrix<double, 7, 1> z = A.ldlt().solve(rhs);
  if (!z.allFinite()) return T;
  const Eigen::Vector3d omega = z.head<3>();
  const Eigen::Matrix3d R = omega.norm() > 0. ? Eigen::AngleAxisd(omega.norm(), omega / omega.norm()).toRotationMatrix()
                                              : Eigen::Matrix3d::Identity();
  Similarity n;
  n.rotation = R * T.rotation;
  n.scale = std::clamp((1. + z[3]) * T.scale, min_scale, max_scale);
  n.translation = c + n.scale / T.scale * (R * (T.translation - c)) + z.tail<3>();
  return n;
}

// One ICP step from T on the pairs `p`. Screening keeps T's scale (free scale against nearest
// vertices shrinks the suspect); the other modes keep it within a factor 2 of `s0`.
inline Similarity icp_step(const Similarity& T, const Point_pairs& p, Pairing mode, double s0)
{
  if (mode == Pairing::nearest_vertex) return fit_similarity(p.x, p.y, T.scale, T.scale);
  if (mode == Pairing::nearest_point) return fit_similarity(p.x, p.y, 0.5 * s0, 2. * s0);
  return point_to_plane_step(T, p, 0.5 * s0, 2. * s0);
}

// What an ICP run needs besides its start: the points, how they pair, the trim, the scale
// estimate and the stopping rule (`min_motion`: RMS motion, in model units, below which a
// step ends the run), and the threads of its pairings.
struct Icp_stage {
  const std::vector<Eigen::Vector3d>* used;
  Pairing mode;
  double trim, s0, min_motion;
  unsigned iterations;
  unsigned threads = 1;
};

// At most `stage.iterations` ICP steps from T; a step that does not lower the energy, or
// moves the kept points by less than `min_motion` (RMS), ends the run. Reports the final
// energy and the steps run.
template <typename Target>
Similarity icp(const Target& target, Similarity T, const Icp_stage& stage, double& energy, unsigned& ran)
{
  // each pairing starts from the last one's partners: successive steps move points little
  std::vector<typename Target::Hint> hints;
  Point_pairs kept = pair_up(target, *stage.used, T, stage.mode, stage.trim, hints, stage.threads);
  energy = kept.energy;
  for (ran = 0; ran < stage.iterations; ++ran) {
    const Similarity next = icp_step(T, kept, stage.mode, stage.s0);
    double moved = 0.;
    for (const auto& x : kept.x) moved += (next(x) - T(x)).squaredNorm();
    Point_pairs np = pair_up(target, *stage.used, next, stage.mode, stage.trim, hints, stage.threads);
    const bool done = np.energy >= energy || std::sqrt(moved / double(kept.x.size())) < stage.min_motion;
    if (np.energy <= energy) {
      T = next;
      energy = np.energy;
      kept = std::move(np);
    }
    if (done) break;
  }
  return T;
}

// Screening: a few rigid steps against the original's vertices from every start (updated in
// place); returns the indices that go on, the identity (index 0) first and then the
// `candidates` - 1 of lowest energy. With no more starts than candidates, all go on. The
// starts are screened on `o.threads` threads.
template <typename Target>
std::vector<std::size_t> screen_alignments(const Target& target, std::vector<Similarity>& starts,
                                           const std::vector<Eigen::Vector3d>& used, const Registration_settings& o,
                                           double s0, double min_motion)
{
  std::vector<std::pair<double, std::size_t>> screened;
  if (starts.size() > o.candidates) {
    const Icp_stage stage{&used, Pairing::nearest_vertex, o.trim, s0, min_motion, o.screening_iterations};
    screened.resize(starts.size());
    parallel_for(starts.size(), o.threads, [&](std::size_t k) {
      unsigned ran;
      starts[k] = icp(target, starts[k], stage, screened[k].first, ran);
      screened[k].second = k;
    });
    // the identity always goes on (a copy in place must not lose to a lucky screening)
    std::sort(screened.begin() + 1, screened.end());
    screened.resize(std::max<std::size_t>(1, o.candidates));
  } else {
    for (std::size_t k = 0; k < starts.size(); ++k) screened.emplace_back(0., k);
  }
  std::vector<std::size_t> out;
  for (const auto& s : screened) out.push_back(s.second);
  return out;
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_REGISTRATION_STAGES_H
