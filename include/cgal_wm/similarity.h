// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_SIMILARITY_H
#define CGAL_WM_SIMILARITY_H

/// \file similarity.h
/// Similarity transforms `x -> s R x + t`: applying one to a mesh, the closed-form least-squares
/// fit to point pairs (plain and trimmed), and random ones from a seed. Registration
/// (registration.h) estimates them; attacks (attacks.h) draw them.

#include <cgal_wm/internal/geometry.h>
#include <cgal_wm/random.h>

#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_similarity Similarity transforms

/// \ingroup cgal_wm_similarity
/// `x -> scale * rotation * x + translation`.
struct Similarity {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity(); ///< a rotation matrix
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< applied last
  double scale = 1.;                                      ///< uniform, positive

  /// The image of `x`.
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

/// \ingroup cgal_wm_similarity
/// Applies `s` to every vertex of `tm`.
/// \tparam TriangleMesh a model of `VertexListGraph`
/// \param tm the mesh, moved in place
/// \param s the transform
/// \param np optional named parameters:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{a read-write property map from vertices to points}
///     \cgalParamDefault{`get(CGAL::vertex_point\, tm)`}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void apply_similarity(TriangleMesh& tm, const Similarity& s, const NamedParameters& np = CGAL::parameters::default_values())
{
  auto vpm = CGAL::parameters::choose_parameter(CGAL::parameters::get_parameter(np, CGAL::internal_np::vertex_point),
                                                get_property_map(CGAL::vertex_point, tm));
  using Point = typename boost::property_traits<decltype(vpm)>::value_type;
  for (auto v : vertices(tm)) put(vpm, v, internal::to_point<Point>(s(internal::to_eigen(get(vpm, v)))));
}

namespace internal {

// Umeyama's closed form from the cross-covariance `cov` (of the targets against the sources,
// about their means) and the sources' variance `var`: the rotation (a reflection is turned
// into the nearest rotation) and the unclamped scale (1 when `var` is 0).
inline std::pair<Eigen::Matrix3d, double> umeyama_rotation_scale(const Eigen::Matrix3d& cov, double var)
{
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.) D(2, 2) = -1.;
  // The rotation is assigned rather than constructed from the product: Eigen evaluates the
  // two differently in the last bits, and fit_similarity()'s pinned results assume assignment.
  std::pair<Eigen::Matrix3d, double> out;
  out.first = svd.matrixU() * D * svd.matrixV().transpose();
  out.second = var > 0. ? (svd.singularValues().asDiagonal() * D).trace() / var : 1.;
  return out;
}

} // namespace internal

/// \ingroup cgal_wm_similarity
/// The least-squares similarity mapping `xs[i]` onto `ys[i]` in closed form (Umeyama 1991),
/// with the scale clamped to [`min_scale`, `max_scale`] (a fit to nearest-point pairs from one
/// side alone could otherwise shrink the points onto one spot).
/// \pre `xs.size() == ys.size()` and `xs` is not empty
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
  Similarity s;
  std::tie(s.rotation, s.scale) = internal::umeyama_rotation_scale(cov, var);
  s.scale = std::clamp(s.scale, min_scale, max_scale);
  s.translation = my - s.scale * (s.rotation * mx);
  return s;
}

/// \ingroup cgal_wm_similarity
/// Result of `fit_similarity_trimmed()`.
struct Trimmed_similarity_fit {
  Similarity transform;   ///< maps the `xs` onto the `ys`
  double rms = 0.;        ///< RMS distance of the kept pairs under `transform`, in model units
  std::size_t kept = 0;   ///< pairs kept in the last round
};

/// \ingroup cgal_wm_similarity
/// Rounds of `fit_similarity_trimmed()` by default.
constexpr unsigned default_trimmed_fit_rounds = 5;

/// \ingroup cgal_wm_similarity
/// The least-squares similarity of the pairs (`xs[i]`, `ys[i]`) that is not pulled by the
/// farthest ones: fitted to all pairs, then `rounds` times refitted to all but the `trim`
/// fraction of pairs farthest apart under the current fit (at least 3 pairs are kept). On a
/// marked copy whose vertices correspond to the original's, the farthest pairs are the marks.
/// \pre `xs.size() == ys.size() >= 3` and `0 <= trim < 1`
inline Trimmed_similarity_fit fit_similarity_trimmed(const std::vector<Eigen::Vector3d>& xs,
                                                     const std::vector<Eigen::Vector3d>& ys, double trim,
                                                     unsigned rounds = default_trimmed_fit_rounds)
{
  Trimmed_similarity_fit fit;
  fit.transform = fit_similarity(xs, ys);
  fit.kept = std::min(xs.size(), std::max<std::size_t>(3, std::size_t(double(xs.size()) * (1. - trim))));
  std::vector<std::pair<double, std::size_t>> order(xs.size());
  std::vector<Eigen::Vector3d> kx, ky;
  double sum = 0.;
  for (unsigned round = 0; round <= rounds; ++round) {
    for (std::size_t i = 0; i < xs.size(); ++i) order[i] = {(fit.transform(xs[i]) - ys[i]).squaredNorm(), i};
    std::nth_element(order.begin(), order.begin() + std::ptrdiff_t(fit.kept - 1), order.end());
    sum = 0.;
    for (std::size_t k = 0; k < fit.kept; ++k) sum += order[k].first;
    if (round == rounds) break;
    kx.clear();
    ky.clear();
    for (std::size_t k = 0; k < fit.kept; ++k) {
      kx.push_back(xs[order[k].second]);
      ky.push_back(ys[order[k].second]);
    }
    fit.transform = fit_similarity(kx, ky);
  }
  fit.rms = std::sqrt(sum / double(fit.kept));
  return fit;
}

/// \ingroup cgal_wm_similarity
/// A rotation uniformly distributed over SO(3): the unit quaternion of a point drawn uniformly
/// in the 4-ball by rejection (points within 0.1 of the centre are rejected too, so that the
/// normalisation is well conditioned), four `uniform01()` draws of `g` per trial.
inline Eigen::Matrix3d random_rotation(Keyed_generator& g)
{
  Eigen::Quaterniond q;
  do {
    q = Eigen::Quaterniond(2. * g.uniform01() - 1., 2. * g.uniform01() - 1., 2. * g.uniform01() - 1.,
                           2. * g.uniform01() - 1.);
  } while (q.norm() > 1. || q.norm() < 0.1);
  return q.normalized().toRotationMatrix();
}

/// \ingroup cgal_wm_similarity
/// A random similarity: rotation from `random_rotation()`, scale log-uniform in
/// [`min_scale`, `max_scale`], translation uniform in a cube of side `translation` about the
/// origin, all drawn from `Keyed_generator(seed)` in that order.
/// \pre `0 < min_scale <= max_scale`
inline Similarity random_similarity(std::uint64_t seed, double translation = 1., double min_scale = 0.1,
                                    double max_scale = 10.)
{
  Keyed_generator g(seed);
  Similarity s;
  s.rotation = random_rotation(g);
  s.scale = std::exp(std::log(min_scale) + g.uniform01() * (std::log(max_scale) - std::log(min_scale)));
  s.translation = Eigen::Vector3d(g.uniform01() - 0.5, g.uniform01() - 0.5, g.uniform01() - 0.5) * translation;
  return s;
}

} // namespace cgal_wm

#endif // CGAL_WM_SIMILARITY_H
