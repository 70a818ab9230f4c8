// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// defaults.h: the defaults are the documented values, and the record agrees with them; and
// heap.h, the opt-in allocator setting the command makes at start.

// heap.h first, as a program may include it: it must find out on its own that it is on glibc
#include <cgal_wm/heap.h>

#include <cgal_wm/defaults.h>
#include <cgal_wm/record.h>

#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>

#if defined(__GLIBC__)
#include <unistd.h>
#endif

TEST_CASE("defaults are the documented values and the record's defaults agree", "[defaults]")
{
  namespace d = cgal_wm::defaults;
  CHECK(d::bits == 250);
  CHECK(d::strength == 0.08);
  CHECK(d::threshold == 0.03);
  CHECK(d::max_false_positive_rate == 1e-6);
  CHECK(d::min_triangle_angle == 10.);
  CHECK(d::max_normal_change == 60.);
  CHECK(d::statistic == cgal_wm::Detection_statistic::combined);
  const cgal_wm::Watermark_record r;
  CHECK(r.min_triangle_angle == d::min_triangle_angle);
  CHECK(r.max_normal_change == d::max_normal_change);
  CHECK(r.strength == d::strength);
  CHECK(r.threshold == d::threshold);
  CHECK(r.extractor == "sign");
}

TEST_CASE("reuse_freed_memory() serves large blocks from the heap on glibc", "[defaults][heap]")
{
#if defined(__GLIBC__)
  REQUIRE(cgal_wm::reuse_freed_memory());
  // 64 MiB is above glibc's largest default mapping threshold (32 MiB): after the setting the
  // block comes from the heap, so the program break moves past it
  constexpr std::size_t size = std::size_t(64) << 20;
  void* block = std::malloc(size);
  REQUIRE(block != nullptr);
  const auto top = reinterpret_cast<std::uintptr_t>(sbrk(0));
  CHECK(reinterpret_cast<std::uintptr_t>(block) + size <= top);
  std::free(block);
#else
  CHECK_FALSE(cgal_wm::reuse_freed_memory());
#endif
}
