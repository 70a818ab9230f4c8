// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// copy_alignment.h: the trimmed correspondence fit and align_copy().

#include "test_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/copy_alignment.h>

using test::K;
using test::Mesh;

TEST_CASE("the trimmed correspondence fit recovers a similarity despite a fifth of outliers", "[copy_alignment]")
{
  const auto s = cgal_wm::random_similarity(3, 5.);
  cgal_wm::Keyed_generator g(std::uint64_t(17));
  std::vector<Eigen::Vector3d> xs, ys;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d x(g.uniform01(), g.uniform01(), g.uniform01());
    xs.push_back(x);
    Eigen::Vector3d outlier = Eigen::Vector3d::Zero();
    if (i % 5 == 0) outlier = Eigen::Vector3d(g.uniform01(), g.uniform01(), 1.) * s.scale;
    ys.push_back(s(x) + outlier);
  }
  const auto fit = cgal_wm::fit_corresponding_similarity(xs, ys, 0.5);
  CHECK(fit.residual < 1e-9 * s.scale);
  CHECK((fit.transform.rotation - s.rotation).norm() < 1e-9);
  CHECK(fit.transform.scale == Approx(s.scale).epsilon(1e-9));
  CHECK((fit.transform.translation - s.translation).norm() < 1e-9 * (1. + s.translation.norm()));
  // untrimmed, the outliers pull the fit
  const auto plain = cgal_wm::fit_corresponding_similarity(xs, ys, 0., 0);
  CHECK(plain.residual > 1e-3 * s.scale);
}

TEST_CASE("align_copy leaves a copy in the frame alone and registers a moved one", "[copy_alignment]")
{
  const Mesh m = test::load("head");
  const auto pyr = cgal_wm::build_pyramid(m, 300);
  const double diag = test::diagonal(m);
  const auto same = cgal_wm::align_copy(pyr, m, m, diag);
  CHECK_FALSE(same.registered);
  CHECK_FALSE(same.resampled);
  CHECK(same.positions == pyr.original_positions());
  Mesh moved = m;
  cgal_wm::apply_similarity(moved, cgal_wm::random_similarity(5, 3. * diag));
  const auto back = cgal_wm::align_copy(pyr, m, moved, diag);
  CHECK(back.registered);
  CHECK_FALSE(back.resampled);
  CHECK(back.registration_residual < 1e-9);
  CHECK(test::max_distance(back.positions, pyr.original_positions()) < 1e-9 * diag);
  cgal_wm::Copy_detection_options off;
  off.resampling = false;
  CHECK_THROWS_AS(cgal_wm::align_copy(pyr, m, cgal_wm::reorder_vertices(m, 2), diag, off), cgal_wm::Mismatch_error);
}
