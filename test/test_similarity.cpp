// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Similarity transforms (similarity.h): closed-form and trimmed fits, inverse, random ones,
// application through a vertex point map.

#include "test_util.h"

#include <cgal_wm/similarity.h>

#include <vector>

using test::Mesh;
using test::Point;

namespace {

double transform_distance(const cgal_wm::Similarity& a, const cgal_wm::Similarity& b)
{
  return (a.rotation - b.rotation).norm() + std::abs(a.scale - b.scale) + (a.translation - b.translation).norm();
}

std::vector<Eigen::Vector3d> vertex_points(const Mesh& m)
{
  std::vector<Eigen::Vector3d> out;
  for (auto v : m.vertices()) out.emplace_back(m.point(v).x(), m.point(v).y(), m.point(v).z());
  return out;
}

std::vector<Eigen::Vector3d> image(const cgal_wm::Similarity& s, const std::vector<Eigen::Vector3d>& xs)
{
  std::vector<Eigen::Vector3d> out;
  for (const auto& x : xs) out.push_back(s(x));
  return out;
}

} // namespace

TEST_CASE("random similarities are proper, varied and recovered by the closed-form fit", "[similarity]")
{
  const auto xs = vertex_points(test::load("head"));
  double smallest_scale = 10., largest_scale = 0.1;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const cgal_wm::Similarity s = cgal_wm::random_similarity(seed, 50.);
    INFO("seed " << seed << ", scale " << s.scale);
    CHECK((s.rotation * s.rotation.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-12);
    CHECK(s.rotation.determinant() == Approx(1.).epsilon(1e-12));
    CHECK(s.scale >= 0.1);
    CHECK(s.scale <= 10.);
    CHECK(s.translation.cwiseAbs().maxCoeff() <= 25.);
    smallest_scale = std::min(smallest_scale, s.scale);
    largest_scale = std::max(largest_scale, s.scale);
    const cgal_wm::Similarity fit = cgal_wm::fit_similarity(xs, image(s, xs));
    CHECK(transform_distance(fit, s) < 1e-9 * (1. + s.translation.norm()));
    // the inverse undoes it
    const cgal_wm::Similarity inv = s.inverse();
    double worst = 0.;
    for (const auto& x : xs) worst = std::max(worst, (inv(s(x)) - x).norm());
    CHECK(worst < 1e-10 * (1. + s.translation.norm() / s.scale));
  }
  // log-uniform over two decades: twenty draws do not all fall in one of them
  CHECK(smallest_scale < 1.);
  CHECK(largest_scale > 1.);
  // the same seed gives the same similarity, another seed another one
  CHECK(transform_distance(cgal_wm::random_similarity(3, 50.), cgal_wm::random_similarity(3, 50.)) == 0.);
  CHECK(transform_distance(cgal_wm::random_similarity(3, 50.), cgal_wm::random_similarity(4, 50.)) > 0.1);
}

TEST_CASE("the scale of a fit is clamped to the range asked for", "[similarity]")
{
  const auto xs = vertex_points(test::load("head"));
  cgal_wm::Similarity s = cgal_wm::random_similarity(5);
  s.scale = 3.;
  const auto fit = cgal_wm::fit_similarity(xs, image(s, xs), 0.5, 2.);
  CHECK(fit.scale == 2.);
  CHECK((fit.rotation - s.rotation).norm() < 1e-9);
}

TEST_CASE("the trimmed fit ignores the farthest pairs, which pull the plain fit", "[similarity]")
{
  const auto xs = vertex_points(test::load("head"));
  const cgal_wm::Similarity s = cgal_wm::random_similarity(9, 10.);
  auto ys = image(s, xs);
  // a fifth of the pairs moved far away, in one direction, so that they pull a plain fit
  cgal_wm::Keyed_generator g(std::uint64_t(77));
  std::size_t outliers = 0;
  for (auto& y : ys)
    if (g.uniform01() < 0.2) {
      y += Eigen::Vector3d(5., 2. * g.uniform01(), 0.);
      ++outliers;
    }
  REQUIRE(outliers > xs.size() / 10);
  const cgal_wm::Similarity plain = cgal_wm::fit_similarity(xs, ys);
  const auto trimmed = cgal_wm::fit_similarity_trimmed(xs, ys, 0.5);
  INFO("plain fit off by " << transform_distance(plain, s) << ", trimmed by " << transform_distance(trimmed.transform, s));
  CHECK(transform_distance(plain, s) > 0.1);
  CHECK(transform_distance(trimmed.transform, s) < 1e-9);
  CHECK(trimmed.rms < 1e-9);
  CHECK(trimmed.kept == xs.size() / 2);
  // no rounds: the plain fit, with the RMS of its closest half
  const auto none = cgal_wm::fit_similarity_trimmed(xs, ys, 0.5, 0);
  CHECK(transform_distance(none.transform, plain) == 0.);
  CHECK(none.rms > trimmed.rms);
}

TEST_CASE("apply_similarity moves the points of a vertex point map", "[similarity]")
{
  const Mesh m = test::load("head");
  const cgal_wm::Similarity s = cgal_wm::random_similarity(13, 4.);
  // internal map
  Mesh a = m;
  cgal_wm::apply_similarity(a, s);
  // another point map of the same mesh: the mesh's own points stay
  Mesh b = m;
  auto other = b.add_property_map<Mesh::Vertex_index, Point>("v:other_points", Point(0., 0., 0.)).first;
  for (auto v : b.vertices()) other[v] = b.point(v);
  cgal_wm::apply_similarity(b, s, CGAL::parameters::vertex_point_map(other));
  for (auto v : m.vertices()) {
    const Point& p = m.point(v);
    const Eigen::Vector3d x = s(Eigen::Vector3d(p.x(), p.y(), p.z()));
    CHECK(a.point(v) == Point(x.x(), x.y(), x.z()));
    CHECK(other[v] == a.point(v));
    CHECK(b.point(v) == p);
  }
}
