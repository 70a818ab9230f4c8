// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// watermark_record.h: the digest that ties a record to its original (the record's text form
// is tested in test_record.cpp).

#include "test_util.h"

#include <cgal_wm/watermark_record.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

using test::Point;

namespace {

const std::vector<Point> tetrahedron_points{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const std::vector<std::array<std::uint32_t, 3>> tetrahedron_faces{{{0, 2, 1}}, {{0, 1, 3}}, {{0, 3, 2}}, {{1, 2, 3}}};

} // namespace

TEST_CASE("mesh_digest sees every bit of every coordinate and the faces", "[watermark_record]")
{
  const std::uint64_t d = cgal_wm::mesh_digest(tetrahedron_points, tetrahedron_faces);
  // one ulp on one coordinate
  auto moved = tetrahedron_points;
  moved[3] = Point(0, 0, std::nextafter(1., 2.));
  CHECK(cgal_wm::mesh_digest(moved, tetrahedron_faces) != d);
  // -0 and +0 are different bit patterns
  moved = tetrahedron_points;
  moved[0] = Point(-0., 0, 0);
  CHECK(cgal_wm::mesh_digest(moved, tetrahedron_faces) != d);
  // the same faces in another order, or one face turned around
  auto faces = tetrahedron_faces;
  std::swap(faces[0], faces[1]);
  CHECK(cgal_wm::mesh_digest(tetrahedron_points, faces) != d);
  faces = tetrahedron_faces;
  std::swap(faces[0][1], faces[0][2]);
  CHECK(cgal_wm::mesh_digest(tetrahedron_points, faces) != d);
}

TEST_CASE("mesh_digest is FNV-1a of the little-endian doubles, then the 32-bit indices", "[watermark_record]")
{
  // computed by an independent implementation of the documented byte stream
  CHECK(cgal_wm::mesh_digest(tetrahedron_points, tetrahedron_faces) == 0x05e1be634f03e8b8ULL);
}
