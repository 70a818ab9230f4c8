// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Golden values: the watermark of fixed keys on two shared meshes, pinned bit for bit. The
// marked positions (a 64-bit digest of the exact doubles), the record's level, bit count and
// marked vertices, and the detection of a fixed perturbed copy (correlation and p-value,
// compared exactly) must not change when the code is reorganised. A deliberate change of the
// method changes these numbers, and the change must say so.

#include "test_util.h"

#include <cgal_wm/watermark.h>

#include <array>
#include <cinttypes>
#include <cstdio>

using test::K;
using test::Mesh;
using test::Point;

namespace {

struct Golden {
  const char* mesh;
  const char* embedding; // closed, open, message, rms
  std::uint64_t positions;
  std::size_t level, bits;
  std::uint64_t marked;
  double correlation, p_value;                           // sign extractor, sign test, perturbed copy
  double differential_correlation, differential_p_value; // differential extractor, same copy
};

std::uint64_t digest(const std::vector<Point>& p)
{
  return cgal_wm::mesh_digest(p, std::vector<std::array<std::uint32_t, 3>>());
}

std::uint64_t digest(const std::vector<cgal_wm::Marked_vertex>& marked)
{
  std::vector<std::uint32_t> ids;
  for (const auto& m : marked) ids.push_back(m.vertex);
  return cgal_wm::mesh_digest(std::vector<Point>(), std::vector<std::vector<std::uint32_t>>{ids});
}

// A fixed perturbation of every coordinate, uniform in +-0.001 of the diagonal, drawn from the
// library's bit-specified generator (not from an attack, whose definition may evolve).
std::vector<Point> perturbed(const std::vector<Point>& p, double diagonal)
{
  cgal_wm::Keyed_generator g(std::uint64_t(20260101));
  std::vector<Point> out;
  for (const auto& q : p) {
    double d[3];
    for (double& x : d) x = (2. * g.uniform01() - 1.) * 1e-3 * diagonal;
    out.emplace_back(q.x() + d[0], q.y() + d[1], q.z() + d[2]);
  }
  return out;
}

cgal_wm::Embedding_result<K> embed(const Mesh& m, const std::string& how)
{
  cgal_wm::Embedding_options o;
  if (how == "open") o.closed_loop = false;
  if (how == "rms") o.target_rms = 4e-4;
  const cgal_wm::Watermark_embedder<K> e(m, o);
  return how == "message" ? e.embed_message("golden key", "ACME") : e.embed("golden key");
}

} // namespace

TEST_CASE("golden: the watermark of a fixed key is bit-identical to the pinned one", "[watermark][golden]")
{
  // clang-format off
  const Golden expected[] = {
    {"head", "closed", 0x33251a0095b95ed9ULL, 371, 207, 0xea8be51afb3be1c9ULL, 0x1.c49a5fef2a83ep-1, 0x1.13f2989e941d3p-144, 0x1.459781f2830d4p-1, 0x1.1db5b443a953dp-70},
    {"head", "open", 0xb764e9e80618f1e4ULL, 371, 207, 0xdc19fc6e7b173fd0ULL, 0x1.669c4295e3b35p-1, 0x1.45f2831b47b77p-85, 0x1.2189f59ad27b4p-1, 0x1.4dcb1fd14c24cp-55},
    {"head", "message", 0x735487417b79272fULL, 371, 207, 0xea8be51afb3be1c9ULL, 0x1.c4b9f299fe0f6p-1, 0x1.4a4f8a27f7226p-145, 0x1.4df462adb5fb8p-1, 0x1.4ada8eb3f0c2fp-73},
    {"head", "rms", 0x322cbbe714a5a4a6ULL, 371, 207, 0xea8be51afb3be1c9ULL, 0x1.129304eff220fp-1, 0x1.ca0cf708ae2ap-50, 0x1.7c39e29cc8dc9p-2, 0x1.8bbef32449766p-25},
    {"elephant", "closed", 0x5b4b671187ee3603ULL, 444, 186, 0xdfa43de2ce1ab651ULL, 0x1.98092a2cf6bc7p-1, 0x1.94d819880bb43p-103, 0x1.4fbe1de6f89d2p-1, 0x1.3461c2ea678f8p-67},
    {"elephant", "open", 0x59790139586d843aULL, 444, 192, 0xc97c7436db3ab43fULL, 0x1.40bb0009bca95p-1, 0x1.222bc9155d063p-63, 0x1.20af6bda0c92p-1, 0x1.1f15cb568f4adp-51},
    {"elephant", "message", 0x4c4012021c58e801ULL, 444, 186, 0xdfa43de2ce1ab651ULL, 0x1.749d5b5d66ab9p-1, 0x1.5278b1dc74584p-84, 0x1.18f01d2691492p-1, 0x1.37622cf59d631p-47},
    {"elephant", "rms", 0x5f1d477a92d6b9daULL, 444, 186, 0xdfa43de2ce1ab651ULL, 0x1.2f137f6702376p-1, 0x1.a6cea2c00d823p-55, 0x1.e698df45612p-2, 0x1.6b2ece32a06d4p-36},
  };
  // clang-format on
  std::string mesh_name;
  Mesh m;
  for (const Golden& g : expected) {
    if (mesh_name != g.mesh) m = test::load(mesh_name = g.mesh);
    const auto r = embed(m, g.embedding);
    const auto suspect = perturbed(r.positions, r.record.diagonal);
    const auto d = cgal_wm::Watermark_detector<K>(m, r.record).detect(suspect, "golden key");
    cgal_wm::Watermark_record differential_record = r.record;
    differential_record.extractor = "differential";
    const auto dd = cgal_wm::Watermark_detector<K>(m, differential_record).detect(suspect, "golden key");
    char line[400];
    std::snprintf(line, sizeof line,
                  "{\"%s\", \"%s\", 0x%016" PRIx64 "ULL, %zu, %zu, 0x%016" PRIx64 "ULL, %a, %a, %a, %a},", g.mesh,
                  g.embedding, digest(r.positions), r.record.level, r.record.bits, digest(r.record.marked),
                  d.correlation, d.sign_p_value, dd.correlation, dd.sign_p_value);
    const bool same = digest(r.positions) == g.positions && r.record.level == g.level && r.record.bits == g.bits &&
                      digest(r.record.marked) == g.marked && d.correlation == g.correlation &&
                      d.sign_p_value == g.p_value && dd.correlation == g.differential_correlation &&
                      dd.sign_p_value == g.differential_p_value;
    if (!same) std::printf("measured: %s\n", line); // the line to pin, after review
    CHECK(digest(r.positions) == g.positions);
    CHECK(r.record.level == g.level);
    CHECK(r.record.bits == g.bits);
    CHECK(digest(r.record.marked) == g.marked);
    CHECK(d.correlation == g.correlation);
    CHECK(d.sign_p_value == g.p_value);
    CHECK(dd.correlation == g.differential_correlation);
    CHECK(dd.sign_p_value == g.differential_p_value);
  }
}
