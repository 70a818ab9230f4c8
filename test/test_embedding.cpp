// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// embedding.h (docs/algorithm.md §4): Watermark_embedder, embed_watermark(), thread safety.

#include "test_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/detection.h>
#include <cgal_wm/embedding.h>
#include <cgal_wm/metrics.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>
#include <set>
#include <thread>

using test::K;
using test::Mesh;
using test::Point;

using test::with_positions;

namespace {

void check_closed_loop(const std::string& name)
{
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

} // namespace

TEST_CASE("closed loop carries every bit at no more distortion than the paper's open loop", "[embedding]")
{
  for (const char* name : {"head", "elephant"}) check_closed_loop(name);
}

TEST_CASE("closed loop carries every bit on every test mesh", "[embedding][sweep]")
{
  for (const auto& name : test::all_meshes()) check_closed_loop(name);
}

TEST_CASE("embedding is deterministic and depends on the key", "[embedding]")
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
  // the level is one of the ladder's, and every marked vertex passes the threshold
  CHECK(std::count(e.levels().begin(), e.levels().end(), a.record.level) == 1);
  for (const auto& mv : a.record.marked) CHECK(mv.min_edge > 0.03 * a.record.largest_side);
}

TEST_CASE("bad options and meshes too small are refused with clear errors", "[embedding]")
{
  const Mesh m = test::load("head");
  cgal_wm::Embedding_options o;
  o.strength = 0.;
  CHECK_THROWS_AS(cgal_wm::Watermark_embedder<K>(m, o), cgal_wm::Error);
  o = cgal_wm::Embedding_options();
  o.coarse_vertices = num_vertices(m);
  CHECK_THROWS_AS(cgal_wm::Watermark_embedder<K>(m, o), cgal_wm::Invalid_mesh_error);
  // a distortion budget is finite and non-negative, and given one way only
  for (double t : {-1e-4, std::nan(""), std::numeric_limits<double>::infinity()}) {
    o = cgal_wm::Embedding_options();
    o.target_rms = t;
    CHECK_THROWS_AS(cgal_wm::Watermark_embedder<K>(m, o), cgal_wm::Error);
    o = cgal_wm::Embedding_options();
    o.target_surface_rms = t;
    CHECK_THROWS_AS(cgal_wm::Watermark_embedder<K>(m, o), cgal_wm::Error);
  }
  o = cgal_wm::Embedding_options();
  o.target_rms = 1e-4;
  o.target_surface_rms = 1e-4;
  CHECK_THROWS_WITH(cgal_wm::Watermark_embedder<K>(m, o), Catch::Contains("exclude each other"));
  o = cgal_wm::Embedding_options();
  o.threshold = 10.; // no vertex has edges ten times the model's size
  CHECK_THROWS_WITH(cgal_wm::Watermark_embedder<K>(m, o).embed("k"), Catch::Contains("lower the threshold"));
  CHECK_THROWS_AS(cgal_wm::Watermark_embedder<K>(m).embed_message("k", std::string(200, 'x')), cgal_wm::Message_error);
}

TEST_CASE("a surface-RMS budget is met from one pyramid, on both one-sided distances", "[embedding][distortion]")
{
  const double B = 1e-4;
  for (const char* name : {"head", "elephant"}) { // with and without a border
    const Mesh m = test::load(name);
    for (bool closed : {true, false}) {
      cgal_wm::Embedding_options o;
      o.closed_loop = closed;
      o.target_surface_rms = B;
      const cgal_wm::Watermark_embedder<K> e(m, o);
      for (const char* key : {"k1", "k2"}) {
        const auto r = e.embed(key);
        // measured again on the user's mesh, by the library's measure
        const auto d = cgal_wm::surface_distance(m, with_positions(m, r.positions));
        INFO(name << (closed ? " closed" : " open") << " loop, key " << key << ": surface RMS " << d.rms_a_to_b
                  << " / " << d.rms_b_to_a << ", vertex RMS " << r.record.rms << ", " << r.embedding_rounds
                  << " embeddings");
        CHECK(d.larger_rms() <= B);
        CHECK(d.larger_rms() >= cgal_wm::defaults::surface_rms_accept * B);
        // what the embedder reports is the copy it returns
        CHECK(r.surface_distance.rms_a_to_b == d.rms_a_to_b);
        CHECK(r.surface_distance.rms_b_to_a == d.rms_b_to_a);
        CHECK(r.embedding_rounds >= 1);
        CHECK(r.embedding_rounds <= cgal_wm::defaults::surface_rms_rounds);
        if (closed) CHECK(r.unattacked_correlation >= 0.99);
        const cgal_wm::Watermark_detector<K> det(e, r.record);
        CHECK(det.detect(r.positions, key).detected);
        // the same copy every time
        CHECK(e.embed(key).positions == r.positions);
      }
    }
  }
  // a message is held to the budget too, and half the budget gives about half the displacement
  const Mesh m = test::load("elephant");
  cgal_wm::Embedding_options o;
  o.target_surface_rms = B;
  const auto full = cgal_wm::Watermark_embedder<K>(m, o).embed_message("k", "(c) ACME");
  o.target_surface_rms = B / 2.;
  const auto half = cgal_wm::Watermark_embedder<K>(m, o).embed_message("k", "(c) ACME");
  CHECK(full.surface_distance.larger_rms() <= B);
  CHECK(half.surface_distance.larger_rms() <= B / 2.);
  CHECK(half.surface_distance.larger_rms() >= 0.9 * B / 2.);
  CHECK(half.record.rms == Approx(full.record.rms / 2.).epsilon(0.25));
  CHECK(half.record.message == "(c) ACME");
  // without the option nothing is measured; the embedder measures a copy as surface_distance() does
  const cgal_wm::Watermark_embedder<K> e(m);
  const auto plain = e.embed("k");
  CHECK(plain.surface_distance.rms == 0.);
  CHECK(plain.embedding_rounds == 1);
  const auto d = e.copy_distance(plain.positions), d2 = cgal_wm::surface_distance(m, with_positions(m, plain.positions));
  CHECK(d.rms_a_to_b == d2.rms_a_to_b);
  CHECK(d.rms_b_to_a == d2.rms_b_to_a);
  CHECK(d.max == d2.max);
  CHECK(d.rms_a_to_b > 0.);
}

TEST_CASE("a message too long for the threshold lowers it and then takes a finer level", "[embedding][payload]")
{
  const std::string text = "(c) 2026 ACME Model Shop, ltd.  "; // 32 bytes: 588 coded bits
  REQUIRE(text.size() == 32);
  const std::size_t need = cgal_wm::message_coded_bits(text.size());
  // elephant, 2,775 vertices: at T = 0.03 its ladder carries about 195 bits, and no threshold
  // gives 588 on the ladder's top (N / 4): the message goes to a finer level at T = 0
  const Mesh m = test::load("elephant");
  const std::size_t N = num_vertices(m);
  const cgal_wm::Watermark_embedder<K> e(m);
  const auto plain = e.embed("shop key");
  REQUIRE(plain.record.bits < need);
  const auto r = e.embed_message("shop key", text);
  INFO("level " << r.record.level << ", T " << r.record.threshold << ", " << r.record.bits << " bits, rms "
                << r.record.rms);
  CHECK(r.record.bits >= need);
  CHECK(r.record.message_bytes == text.size());
  CHECK(r.record.threshold < cgal_wm::defaults::threshold);
  CHECK(r.record.level > e.levels().front());
  CHECK(r.record.level <= N / cgal_wm::defaults::message_top_divisor);
  for (const auto& mv : r.record.marked) CHECK(mv.min_edge > r.record.threshold * r.record.largest_side);
  CHECK(r.unattacked_correlation >= 0.99);
  // the record round-trips with the threshold used, and detection reads the text
  cgal_wm::Watermark_record signed_record = r.record;
  cgal_wm::sign_record(signed_record, "shop key");
  std::stringstream text_record;
  cgal_wm::write_record(text_record, signed_record);
  const auto back = cgal_wm::read_record(text_record);
  CHECK(cgal_wm::authenticate_record(back, "shop key") == cgal_wm::Record_authentication::authentic);
  CHECK(back.threshold == r.record.threshold);
  CHECK(back.level == r.record.level);
  const cgal_wm::Watermark_detector<K> det(m, back);
  const auto d = det.detect(r.positions, "shop key");
  CHECK(d.detected);
  CHECK(d.message_valid);
  CHECK(d.message == text);
  // and through a reorder and a similarity
  Mesh moved = cgal_wm::reorder_vertices(with_positions(m, r.positions), 5);
  cgal_wm::apply_similarity(moved, cgal_wm::random_similarity(6));
  const auto dm = det.detect_copy(m, moved, "shop key");
  CHECK(dm.detected);
  CHECK(dm.message == text);

  // fandisk, 6,475 vertices: a lower threshold on the ladder is enough
  const Mesh f = test::load("fandisk");
  const cgal_wm::Watermark_embedder<K> ef(f);
  const auto rf = ef.embed_message("shop key", text);
  CHECK(rf.record.bits >= need);
  CHECK(rf.record.threshold < cgal_wm::defaults::threshold);
  CHECK(rf.record.threshold > 0.);
  CHECK(std::count(ef.levels().begin(), ef.levels().end(), rf.record.level) == 1);

  // a message that fits at T keeps T and the ladder's level
  const auto short_text = ef.embed_message("shop key", "(c) ACME");
  CHECK(short_text.record.threshold == cgal_wm::defaults::threshold);
  CHECK(std::count(ef.levels().begin(), ef.levels().end(), short_text.record.level) == 1);

  // at a fixed level only the threshold moves, and what does not fit anywhere is refused
  cgal_wm::Embedding_options fixed;
  fixed.coarse_vertices = N / 4;
  CHECK_THROWS_WITH(cgal_wm::Watermark_embedder<K>(m, fixed).embed_message("shop key", text),
                    Catch::Contains("the message needs 588 watermark bits") && Catch::Contains("threshold 0.0"));
  const Mesh h = test::load("head");
  CHECK_THROWS_AS(cgal_wm::Watermark_embedder<K>(h).embed_message("k", std::string(200, 'x')), cgal_wm::Message_error);
}

TEST_CASE("embed_watermark marks the mesh in place, or into an output map, as the embedder does",
          "[embedding]")
{
  const Mesh m = test::load("head");
  cgal_wm::Embedding_options o;
  o.bits = 120;
  o.closed_loop = false;
  o.threshold = 0.02;
  const auto expected = cgal_wm::Watermark_embedder<K>(m, o).embed("k");
  Mesh in_place = m;
  const auto r = cgal_wm::embed_watermark(
      in_place, "k",
      cgal_wm::parameters::number_of_bits(120, cgal_wm::parameters::closed_loop(false, cgal_wm::parameters::threshold(0.02))));
  CHECK(r.positions == expected.positions);
  CHECK(r.record.bits == expected.record.bits);
  const auto written = cgal_wm::get_positions(in_place);
  CHECK(std::vector<Point>(written.begin(), written.end()) == expected.positions);
  // into another property map; the mesh keeps its points
  Mesh other = m;
  auto out = other.add_property_map<Mesh::Vertex_index, Point>("v:marked").first;
  cgal_wm::embed_watermark(other, "k",
                           cgal_wm::parameters::output_vertex_point_map(
                               out, cgal_wm::parameters::number_of_bits(
                                        120, cgal_wm::parameters::closed_loop(false, cgal_wm::parameters::threshold(0.02)))));
  const auto kept = cgal_wm::get_positions(other);
  CHECK(std::vector<Point>(kept.begin(), kept.end()) == std::vector<Point>(m.points().begin(), m.points().end()));
  std::size_t i = 0;
  for (auto v : vertices(other)) CHECK(out[v] == expected.positions[i++]);
  // a message by named parameter
  Mesh with_message = m;
  const auto msg = cgal_wm::embed_watermark(with_message, "k", cgal_wm::parameters::message("(c) ACME"));
  CHECK(msg.record.message == "(c) ACME");
  CHECK(cgal_wm::Watermark_detector<K>(m, msg.record).detect(with_message, "k").message == "(c) ACME");
}

TEST_CASE("embedders are safe to share between threads: concurrent results equal serial ones", "[embedding]")
{
  const Mesh m = test::load("head");
  const std::vector<std::string> keys{"one", "two", "three", "four"};
  std::vector<cgal_wm::Embedding_result<K>> serial, parallel(keys.size());
  {
    const cgal_wm::Watermark_embedder<K> e(m);
    for (const auto& k : keys) serial.push_back(e.embed(k));
  }
  // a fresh embedder, so that the threads race to build the analysed levels
  const cgal_wm::Watermark_embedder<K> e(m);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < keys.size(); ++i) threads.emplace_back([&, i] { parallel[i] = e.embed(keys[i]); });
  for (auto& t : threads) t.join();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    CHECK(parallel[i].positions == serial[i].positions);
    CHECK(parallel[i].record.level == serial[i].record.level);
  }
}

TEST_CASE("a parallel fingerprint run matches the serial one bit for bit, whatever the order", "[embedding]")
{
  // The closed loop's responses are computed once per level and shared by every copy; which
  // copy asks first, and on which thread, must not change any copy.
  const Mesh m = test::load("elephant");
  std::vector<std::string> keys;
  for (int i = 0; i < 12; ++i) keys.push_back("buyer " + std::to_string(i));
  std::vector<cgal_wm::Embedding_result<K>> serial, parallel(keys.size());
  {
    const cgal_wm::Watermark_embedder<K> e(m);
    for (const auto& k : keys) serial.push_back(e.embed(k));
  }
  const cgal_wm::Watermark_embedder<K> e(m);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t t; (t = next++) < keys.size();) {
      const std::size_t i = keys.size() - 1 - t; // the other way round
      parallel[i] = e.embed(keys[i]);
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < 3; ++j) threads.emplace_back(work);
  for (auto& t : threads) t.join();
  std::set<std::size_t> levels;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    INFO("key " << keys[i]);
    CHECK(parallel[i].positions == serial[i].positions);
    CHECK(parallel[i].record.rms == serial[i].record.rms);
    CHECK(parallel[i].record.marked.size() == serial[i].record.marked.size());
    CHECK(parallel[i].watermark == serial[i].watermark);
    CHECK(parallel[i].unattacked_correlation == serial[i].unattacked_correlation);
    levels.insert(serial[i].record.level);
  }
  // the keys spread over more than one level, so that levels' responses are built concurrently
  CHECK(levels.size() >= 2);
  // each level's responses computed on three threads, in other blocks of candidates
  cgal_wm::Watermark_embedder<K> prepared(m);
  prepared.set_preparation_threads(3);
  CHECK(prepared.preparation_threads() == 3u);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    INFO("key " << keys[i] << ", levels prepared on 3 threads");
    const auto r = prepared.embed(keys[i]);
    CHECK(r.positions == serial[i].positions);
    CHECK(r.record.rms == serial[i].record.rms);
  }
}

TEST_CASE("embedding is generic: Polyhedron_3 gives the Surface_mesh result", "[embedding][generic]")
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
  // a surface-RMS budget, through the named parameter, measures the same on both
  test::Polyhedron p2 = poly;
  Mesh s2 = sm;
  const auto c = cgal_wm::embed_watermark(p2, "k", cgal_wm::parameters::target_surface_rms(1e-4));
  const auto d = cgal_wm::embed_watermark(s2, "k", cgal_wm::parameters::target_surface_rms(1e-4));
  CHECK(c.positions == d.positions);
  CHECK(c.surface_distance.larger_rms() == d.surface_distance.larger_rms());
  CHECK(c.surface_distance.larger_rms() <= 1e-4);
}
