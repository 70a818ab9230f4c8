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
