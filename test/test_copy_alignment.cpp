// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// copy_alignment.h: align_copy() (the trimmed fit itself is tested in test_similarity.cpp).

#include "test_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/copy_alignment.h>

using test::K;
using test::Mesh;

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

TEST_CASE("align_copy runs registration and resampling with the parameters of its options", "[copy_alignment]")
{
  const Mesh m = test::load("head");
  const auto pyr = cgal_wm::build_pyramid(m, 300);
  const double diag = test::diagonal(m);
  Mesh suspect = m;
  cgal_wm::simplify(suspect, 0.5);
  cgal_wm::apply_similarity(suspect, cgal_wm::random_similarity(7, 2. * diag));
  cgal_wm::Copy_detection_options o;
  o.registration_parameters.trim = 0.3;
  o.registration_parameters.random_rotations = 64;
  o.resampling_parameters.missing_edges = 0.5;
  const auto a = cgal_wm::align_copy(pyr, m, suspect, diag, o);
  REQUIRE(a.registered);
  REQUIRE(a.resampled);
  // the same stages called directly with those named parameters
  namespace p = cgal_wm::parameters;
  const auto reg = cgal_wm::register_suspect(m, suspect, p::trim(0.3, p::random_rotations(64)));
  Mesh work = suspect;
  cgal_wm::apply_similarity(work, reg.transform);
  const auto rs = cgal_wm::resample_onto_original(m, work, p::missing_edges(0.5));
  CHECK(a.registration_residual == reg.residual);
  CHECK(a.positions == rs.positions);
  CHECK(a.missing_count == rs.missing_count);
  // with the defaults the stages do something else: the parameters did reach them
  const auto d = cgal_wm::align_copy(pyr, m, suspect, diag);
  CHECK((d.registration_residual != a.registration_residual || d.missing_count != a.missing_count));
}
