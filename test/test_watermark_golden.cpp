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
    {"head", "closed", 0x80736bcfc0a55e5fULL, 371, 207, 0xea8be51afb3be1c9ULL, 0x1.c49a5fef2a83ep-1, 0x1.13f2989e941d3p-144, 0x1.459781f2830d4p-1, 0x1.1db5b443a953dp-70},
    {"head", "open", 0xc8c837477392652aULL, 371, 207, 0xdc19fc6e7b173fd0ULL, 0x1.669c4295e3b35p-1, 0x1.45f2831b47b77p-85, 0x1.2189f59ad27b4p-1, 0x1.4dcb1fd14c24cp-55},
    {"head", "message", 0xdf0da984e1680e44ULL, 371, 207, 0xea8be51afb3be1c9ULL, 0x1.bfe2ef94dcc21p-1, 0x1.d5b14ada62934p-142, 0x1.52f95dbb60186p-1, 0x1.de0ccc226c596p-76},
    {"head", "rms", 0xf3ac88f920b93951ULL, 371, 207, 0xea8be51afb3be1c9ULL, 0x1.08ad7550517c8p-1, 0x1.308e2275e9125p-46, 0x1.687a170ede2b3p-2, 0x1.a779541041fa2p-23},
    {"elephant", "closed", 0xea0861d121968d1cULL, 444, 186, 0xdfa43de2ce1ab651ULL, 0x1.978fcf0b14a32p-1, 0x1.39cc66418622p-102, 0x1.451e398a6d6eap-1, 0x1.4fbb2025189e9p-63},
    {"elephant", "open", 0x56cedbbbcf5a281fULL, 444, 192, 0xc97c7436db3ab43fULL, 0x1.40bb0009bca95p-1, 0x1.222bc9155d063p-63, 0x1.20af6bda0c92p-1, 0x1.1f15cb568f4adp-51},
    {"elephant", "message", 0x8519e5266bdf4a6cULL, 444, 186, 0xdfa43de2ce1ab651ULL, 0x1.7b0a8ae3181b6p-1, 0x1.21822c21dc68p-87, 0x1.02bfcc94aee6cp-1, 0x1.27ee21182ca74p-40},
    {"elephant", "rms", 0x6ba5534bff939f07ULL, 444, 186, 0xdfa43de2ce1ab651ULL, 0x1.2498ce5ddf943p-1, 0x1.39236dee8d2a6p-51, 0x1.e7ff6c7184f79p-2, 0x1.3fb666c639f5ep-36},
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
