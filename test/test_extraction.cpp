// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// extraction.h: the sign and differential extractors, erasures, extractor names.

#include "test_util.h"

#include <cgal_wm/embedding.h>
#include <cgal_wm/extraction.h>

using test::K;
using test::Mesh;
using test::Point;

TEST_CASE("extractor names round-trip and unknown names are refused", "[extraction]")
{
  for (const auto e : {cgal_wm::Extractor::sign, cgal_wm::Extractor::differential})
    CHECK(cgal_wm::extractor_from_name(cgal_wm::extractor_name(e)) == e);
  CHECK(cgal_wm::extractor_name(cgal_wm::Extractor::differential) == "differential");
  CHECK_THROWS_AS(cgal_wm::extractor_from_name("median"), cgal_wm::Error);
}

TEST_CASE("the differential extractor cancels a coarse-scale shift that defeats the sign extractor",
          "[extraction]")
{
  const Mesh m = test::load("elephant");
  const cgal_wm::Watermark_embedder<K> e(m);
  const auto marked = e.embed("owner");
  const auto w = marked.watermark;
  // A translation by 5% of the diagonal along (1, -1, 1), far larger than any coarse offset:
  // every sign becomes that of the shift, while a vertex's offset relative to its 1-ring
  // keeps the mark.
  const double t = 0.05 * marked.record.diagonal;
  std::vector<Point> shifted;
  for (const auto& p : marked.positions) shifted.emplace_back(p.x() + t, p.y() - t, p.z() + t);
  cgal_wm::Watermark_record sign_record = marked.record, differential_record = marked.record;
  differential_record.extractor = "differential";
  const auto s = e.extract(shifted, sign_record);
  const auto d = e.extract(shifted, differential_record);
  std::size_t along_shift = 0;
  for (std::size_t k = 0, j = 0; j < marked.record.marked.size(); ++j)
    for (unsigned c = 0; c < marked.record.marked[j].bits; ++c, ++k) along_shift += s[k] == (c == 1 ? -1 : 1);
  CHECK(along_shift == s.size()); // the sign extractor reads the shift, not the mark
  const double cs = cgal_wm::linear_correlation(s, w).value, cd = cgal_wm::linear_correlation(d, w).value;
  INFO("sign correlation " << cs << ", differential " << cd);
  CHECK(std::abs(cs) < 0.2);
  CHECK(cd > 0.8);
  // unshifted, both read the mark
  CHECK(cgal_wm::linear_correlation(e.extract(marked.positions, differential_record), w).value > 0.8);
  CHECK(cgal_wm::linear_correlation(e.extract(marked.positions, sign_record), w).value ==
        Approx(marked.unattacked_correlation));
}

TEST_CASE("missing vertices are erasures, and a missing neighbour leaves the differential mean",
          "[extraction]")
{
  const Mesh m = test::load("head");
  const cgal_wm::Watermark_embedder<K> e(m);
  const auto marked = e.embed("owner");
  std::vector<char> missing(marked.positions.size(), 0);
  const auto first = marked.record.marked.front().vertex;
  missing[first] = 1;
  for (const char* name : {"sign", "differential"}) {
    cgal_wm::Watermark_record r = marked.record;
    r.extractor = name;
    const auto x = e.extract(marked.positions, r, &missing);
    REQUIRE(x.size() == r.bits);
    for (unsigned c = 0; c < r.marked.front().bits; ++c) CHECK(x[c] == 0);
    std::size_t erased = 0;
    for (int b : x) erased += b == 0;
    CHECK(erased == r.marked.front().bits);
  }
  // the unmarked original: every offset is exactly zero, so every bit is erased
  for (int b : e.extract(e.pyramid().original_positions(), marked.record)) CHECK(b == 0);
}
