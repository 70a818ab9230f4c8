// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// The promises of docs/algorithm.md sections 4-5: embedding, extraction and decision.

#include "test_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/watermark.h>

#include <sstream>

using test::K;
using test::Mesh;
using test::Point;

namespace {

Mesh with_positions(const Mesh& m, const std::vector<Point>& p)
{
  Mesh out = m;
  cgal_wm::set_positions(out, p);
  return out;
}

} // namespace

TEST_CASE("closed loop carries every bit at no more distortion than the paper's open loop", "[watermark]")
{
  for (const auto& name : test::all_meshes()) {
    const Mesh m = test::load(name);
    cgal_wm::Embedding_options closed_o, open_o;
    open_o.closed_loop = false;
    const cgal_wm::Watermark_embedder<K> closed(m, closed_o), open(m, open_o);
    const auto c = closed.embed("owner key");
    const auto o = open.embed("owner key");
    INFO(name << ": " << c.record.bits << " bits at level " << c.record.level << ", closed corr "
              << c.unattacked_correlation << " rms " << c.record.rms << " max " << c.record.max << "; open corr "
              << o.unattacked_correlation << " rms " << o.record.rms << " max " << o.record.max);
    // As many bits as fit of the 250 requested, reported in the record; the closed loop gives
    // up the few vertices whose coarse edits barely reach the re-analysed level.
    CHECK(c.record.bits >= 150);
    CHECK(c.record.bits >= o.record.bits * 9 / 10);
    CHECK(c.record.requested_bits == 250);
    CHECK(c.unattacked_correlation >= 0.99);
    CHECK(c.record.rms <= o.record.rms * (1. + 1e-3));
    // no spikes: the largest displacement stays within 15 times the RMS one
    CHECK(c.record.max <= 15. * c.record.rms);
    // and the surface distance agrees with the vertex measure
    const auto d = cgal_wm::surface_distance(m, with_positions(m, c.positions));
    CHECK(d.rms <= c.record.rms * 1.5);
    CHECK(d.max <= c.record.max * 1.5);
    // detection through the record sees the same correlation
    const cgal_wm::Watermark_detector<K> det(m, c.record);
    const auto r = det.detect(c.positions, "owner key");
    CHECK(r.correlation == Approx(c.unattacked_correlation));
    CHECK(r.detected);
    CHECK(r.p_value < 1e-20);
  }
}

TEST_CASE("embedding is deterministic and depends on the key", "[watermark]")
{
  const Mesh m = test::load("elephant");
  const cgal_wm::Watermark_embedder<K> e(m);
  const auto a = e.embed("alpha"), b = e.embed("alpha"), c = e.embed("beta");
  CHECK(a.positions == b.positions);
  CHECK(a.watermark == b.watermark);
  CHECK(a.positions != c.positions);
  std::vector<std::uint32_t> va, vc;
  for (const auto& v : a.record.marked) va.push_back(v.vertex);
  for (const auto& v : c.record.marked) vc.push_back(v.vertex);
  CHECK(va != vc);
  // marked vertices are never neighbours on the watermark level
  CGAL::Surface_mesh<Point> level;
  auto an = e.pyramid().analyze(e.pyramid().original_positions(), a.record.level);
  const auto ids = cgal_wm::extract_level_mesh(e.pyramid(), an, level);
  std::set<std::uint32_t> marked(va.begin(), va.end());
  for (auto v : vertices(level))
    if (marked.count(ids[v.idx()]))
      for (auto u : CGAL::vertices_around_target(v, level)) CHECK(marked.count(ids[u.idx()]) == 0);
  // every marked vertex passes the threshold
  for (const auto& mv : a.record.marked) CHECK(mv.min_edge > 0.03 * a.record.largest_side);
}

TEST_CASE("wrong keys, unmarked copies and other models are not detected, and p-values are calibrated",
          "[watermark]")
{
  const Mesh m = test::load("head");
  const cgal_wm::Watermark_embedder<K> e(m);
  const auto marked = e.embed("owner");
  const cgal_wm::Watermark_detector<K> det(m, marked.record);
  CHECK(det.detect(marked.positions, "owner").detected);
  CHECK_FALSE(det.detect(marked.positions, "someone else").detected);
  // the unmarked original: every offset is exactly zero, so every bit is an erasure
  const auto plain = det.detect(m, "owner");
  CHECK_FALSE(plain.detected);
  CHECK(plain.erased == marked.record.bits);
  // an unmarked but perturbed copy (noise instead of a mark)
  Mesh noisy = m;
  cgal_wm::add_uniform_noise(noisy, 0.002, 99);
  CHECK_FALSE(det.detect(noisy, "owner").detected);
  // another model entirely: the record refuses it
  const Mesh other = test::load("elephant");
  CHECK_THROWS_AS(cgal_wm::Watermark_detector<K>(other, marked.record), cgal_wm::Record_error);

  // Calibration: 1,000 random keys against the marked copy and against the noisy copy.
  for (const auto* positions : {&marked.positions}) {
    std::size_t low = 0;
    const std::size_t trials = 1000;
    cgal_wm::Keyed_generator g(std::uint64_t(2026));
    for (std::size_t t = 0; t < trials; ++t) {
      const auto r = det.detect(*positions, "random key " + std::to_string(g.next()));
      low += r.p_value <= 0.01;
    }
    const double rate = double(low) / double(trials);
    INFO("empirical rate of p <= 0.01: " << rate);
    CHECK(rate >= 0.005);
    CHECK(rate <= 0.02);
  }
  {
    std::size_t low = 0;
    const std::size_t trials = 1000;
    const auto noisy_positions = cgal_wm::get_positions(noisy);
    std::vector<K::Point_3> pts(noisy_positions.begin(), noisy_positions.end());
    cgal_wm::Keyed_generator g(std::uint64_t(7));
    for (std::size_t t = 0; t < trials; ++t) low += det.detect(pts, "k" + std::to_string(g.next())).p_value <= 0.01;
    const double rate = double(low) / double(trials);
    INFO("unmarked noisy copy, empirical rate of p <= 0.01: " << rate);
    CHECK(rate >= 0.005);
    CHECK(rate <= 0.02);
  }
}

TEST_CASE("a message survives an unattacked round trip and is reported unreadable when damaged",
          "[watermark][payload]")
{
  const Mesh m = test::load("camel");
  const cgal_wm::Watermark_embedder<K> e(m);
  const std::string text = "(c) ACME"; // 8 bytes: 204 coded bits, camel carries about 230
  const auto marked = e.embed_message("shop key", text);
  CHECK(marked.record.message_bytes == text.size());
  CHECK(marked.record.bits >= cgal_wm::message_coded_bits(text.size()));
  const cgal_wm::Watermark_detector<K> det(m, marked.record);
  const auto r = det.detect(marked.positions, "shop key");
  CHECK(r.message_valid);
  CHECK(r.message == text);
  CHECK(r.detected);
  // heavy noise destroys the mark: the message must be unreadable, never a different text
  Mesh wrecked = with_positions(m, marked.positions);
  cgal_wm::add_uniform_noise(wrecked, 0.05, 3);
  const auto w = det.detect(wrecked, "shop key");
  CHECK_FALSE(w.message_valid);
  CHECK(w.message.empty());
  CHECK_FALSE(w.detected);
  // moderate noise: the message may be lost, but the correlation still proves the mark, and
  // a message is either read exactly or reported unreadable
  Mesh noisy = with_positions(m, marked.positions);
  cgal_wm::add_uniform_noise(noisy, 0.0015, 4);
  const auto n = det.detect(noisy, "shop key");
  CHECK(n.detected);
  CHECK((n.message_valid ? n.message == text : n.message.empty()));
  // the wrong key cannot read it either
  const auto k = det.detect(marked.positions, "other key");
  CHECK_FALSE(k.message_valid);
  CHECK_FALSE(k.detected);
  // a message too long for the mesh is refused with a clear error
  CHECK_THROWS_AS(e.embed_message("shop key", std::string(200, 'x')), cgal_wm::Message_error);
}

TEST_CASE("multiple watermarking: a second mark on a marked copy leaves both detectable", "[watermark]")
{
  const Mesh m = test::load("fandisk");
  const cgal_wm::Watermark_embedder<K> first(m);
  const auto a = first.embed("first owner");
  const Mesh ma = with_positions(m, a.positions);
  for (const bool same_level : {true, false}) {
    cgal_wm::Embedding_options o;
    if (same_level) o.coarse_vertices = a.record.level;
    else {
      o.bits = 350;
      o.strength = 0.04;
      o.coarse_vertices = a.record.level / 2;
    }
    const cgal_wm::Watermark_embedder<K> second(ma, o);
    const auto b = second.embed("second owner");
    INFO((same_level ? "same level" : "other level") << ": second mark at level " << b.record.level);
    const auto ra = cgal_wm::Watermark_detector<K>(m, a.record).detect(b.positions, "first owner");
    const auto rb = cgal_wm::Watermark_detector<K>(ma, b.record).detect(b.positions, "second owner");
    INFO("first " << ra.correlation << ", second " << rb.correlation);
    CHECK(ra.detected);
    CHECK(rb.detected);
  }
}

TEST_CASE("one pyramid fingerprints many buyers", "[watermark]")
{
  const Mesh m = test::load("elephant");
  const cgal_wm::Watermark_embedder<K> e(m);
  std::vector<cgal_wm::Embedding_result<K>> copies;
  for (int i = 0; i < 4; ++i) copies.push_back(e.embed("buyer " + std::to_string(i)));
  for (int i = 0; i < 4; ++i) {
    const cgal_wm::Watermark_detector<K> det(m, copies[std::size_t(i)].record);
    for (int j = 0; j < 4; ++j) {
      const auto r = det.detect(copies[std::size_t(j)].positions, "buyer " + std::to_string(i));
      CHECK(r.detected == (i == j));
    }
  }
}

TEST_CASE("records round-trip through text and reject malformed input", "[watermark][record]")
{
  const Mesh m = test::load("head");
  const auto rec = cgal_wm::Watermark_embedder<K>(m).embed("k").record;
  std::stringstream ss;
  cgal_wm::write_record(ss, rec);
  const auto back = cgal_wm::read_record(ss);
  CHECK(back.level == rec.level);
  CHECK(back.bits == rec.bits);
  CHECK(back.original_digest == rec.original_digest);
  CHECK(back.marked.size() == rec.marked.size());
  for (std::size_t i = 0; i < rec.marked.size(); ++i) {
    CHECK(back.marked[i].vertex == rec.marked[i].vertex);
    CHECK(back.marked[i].min_edge == rec.marked[i].min_edge);
  }
  std::stringstream bad1("not a record\n");
  CHECK_THROWS_AS(cgal_wm::read_record(bad1), cgal_wm::Record_error);
  std::stringstream bad2("cgal_wm-record 99\nend\n");
  CHECK_THROWS_WITH(cgal_wm::read_record(bad2), Catch::Contains("version 99"));
  std::string text = ss.str();
  std::stringstream truncated(text.substr(0, text.size() / 2));
  CHECK_THROWS_AS(cgal_wm::read_record(truncated), cgal_wm::Record_error);
  // a suspect with another vertex count says what is missing
  const cgal_wm::Watermark_detector<K> det(m, rec);
  CHECK_THROWS_WITH(det.detect(std::vector<Point>(10), "k"), Catch::Contains("connectivity"));
}

TEST_CASE("embedding is generic: Polyhedron_3 gives the Surface_mesh result", "[watermark][generic]")
{
  const Mesh sm = test::load("head");
  const test::Polyhedron poly = test::load<test::Polyhedron>("head");
  const auto a = cgal_wm::Watermark_embedder<K>(sm).embed("k");
  const auto b = cgal_wm::Watermark_embedder<K>(poly).embed("k");
  CHECK(a.positions == b.positions);
  CHECK(a.record.original_digest == b.record.original_digest);
  test::Polyhedron marked = poly;
  cgal_wm::set_positions(marked, b.positions);
  CHECK(cgal_wm::Watermark_detector<K>(poly, b.record).detect(marked, "k").detected);
}
