// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// detection.h (docs/algorithm.md §5): Watermark_detector, the decision, detect_watermark().

#include "test_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/detection.h>
#include <cgal_wm/embedding.h>
#include <cgal_wm/pyramid_io.h>

#include <sstream>
#include <thread>

using test::K;
using test::Mesh;
using test::Point;

using test::with_positions;

namespace {

// The fraction of 20,000 random keys whose p-value against `positions` is at most 0.01. The
// extracted bits do not depend on the key, so they are extracted once and only the decision
// is repeated.
double low_p_rate(const cgal_wm::Watermark_detector<K>& det, const std::vector<Point>& positions, std::uint64_t seed)
{
  const std::size_t trials = 20000;
  const auto extracted = det.detect(positions, "any key").extracted;
  std::size_t low = 0;
  cgal_wm::Keyed_generator g(seed);
  for (std::size_t t = 0; t < trials; ++t)
    low += cgal_wm::decide_watermark(extracted, det.record(), "k" + std::to_string(g.next())).p_value <= 0.01;
  return double(low) / double(trials);
}

} // namespace

TEST_CASE("wrong keys, unmarked copies and other models are not detected, and p-values are calibrated",
          "[detection]")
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

  // Calibration: random keys against the marked copy and against the noisy copy; the rate of
  // p <= 0.01 must be 0.01 (at most, the statistic being discrete). 20,000 keys put the
  // binomial standard deviation at 0.0007: the bounds are four of them. (1,000 keys, as
  // before, gave 0.003 on the marked copy: 3 of an expected 10, a 1% tail of chance.)
  const double on_marked = low_p_rate(det, marked.positions, 2026);
  const auto noisy_positions = cgal_wm::get_positions(noisy);
  const double on_noisy = low_p_rate(det, std::vector<Point>(noisy_positions.begin(), noisy_positions.end()), 7);
  INFO("empirical rate of p <= 0.01: marked copy " << on_marked << ", unmarked noisy copy " << on_noisy);
  CHECK(on_marked >= 0.007);
  CHECK(on_marked <= 0.013);
  CHECK(on_noisy >= 0.007);
  CHECK(on_noisy <= 0.013);
}

TEST_CASE("a message survives an unattacked round trip and is reported unreadable when damaged",
          "[detection][payload]")
{
  const Mesh m = test::load("head");
  const cgal_wm::Watermark_embedder<K> e(m);
  const std::string text = "(c) ACME"; // 8 bytes: 204 coded bits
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
}

TEST_CASE("multiple watermarking: a second mark on a marked copy leaves both detectable", "[detection]")
{
  const Mesh m = test::load("elephant");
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

TEST_CASE("one pyramid fingerprints many buyers, and detectors share it across threads", "[detection]")
{
  const Mesh m = test::load("head");
  const cgal_wm::Watermark_embedder<K> e(m);
  std::vector<cgal_wm::Embedding_result<K>> copies;
  for (int i = 0; i < 4; ++i) copies.push_back(e.embed("buyer " + std::to_string(i)));
  std::vector<cgal_wm::Watermark_detector<K>> detectors;
  for (int i = 0; i < 4; ++i) {
    detectors.emplace_back(e, copies[std::size_t(i)].record);
    detectors.back().set_extractor(cgal_wm::Extractor::differential);
  }
  std::vector<double> serial, parallel(16);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const auto r = detectors[std::size_t(i)].detect(copies[std::size_t(j)].positions, "buyer " + std::to_string(i));
      CHECK(r.detected == (i == j));
      serial.push_back(r.correlation);
    }
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int j = 0; j < 4; ++j)
        parallel[std::size_t(4 * t + j)] =
            detectors[std::size_t(t)].detect(copies[std::size_t(j)].positions, "buyer " + std::to_string(t)).correlation;
    });
  for (auto& t : threads) t.join();
  CHECK(parallel == serial);
  // a detector built from the mesh agrees with one sharing the embedder's pyramid
  const cgal_wm::Watermark_detector<K> rebuilt(m, copies[0].record);
  CHECK(rebuilt.detect(copies[0].positions, "buyer 0").correlation ==
        cgal_wm::Watermark_detector<K>(e, copies[0].record).detect(copies[0].positions, "buyer 0").correlation);
}

TEST_CASE("records round-trip through text, and detection says what a suspect lacks", "[detection][record]")
{
  const Mesh m = test::load("head");
  const auto rec = cgal_wm::Watermark_embedder<K>(m).embed("k").record;
  std::stringstream ss;
  cgal_wm::write_record(ss, rec);
  const auto back = cgal_wm::read_record(ss);
  CHECK(back.level == rec.level);
  CHECK(back.bits == rec.bits);
  CHECK(back.original_digest == rec.original_digest);
  REQUIRE(back.marked.size() == rec.marked.size());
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

TEST_CASE("detect_watermark and detect_copy use the record's original, and another original is refused",
          "[detection]")
{
  const Mesh m = test::load("head");
  const auto marked = cgal_wm::Watermark_embedder<K>(m).embed("owner");
  Mesh suspect = cgal_wm::reorder_vertices(with_positions(m, marked.positions), 12);
  cgal_wm::apply_similarity(suspect, cgal_wm::random_similarity(11));
  const cgal_wm::Watermark_detector<K> det(m, marked.record);
  const auto own = det.detect_copy(suspect, "owner");
  const auto given = det.detect_copy(m, suspect, "owner");
  CHECK(own.detected);
  CHECK(own.registered);
  CHECK(own.resampled);
  CHECK(own.correlation == given.correlation);
  const auto free = cgal_wm::detect_watermark(m, suspect, marked.record, "owner");
  CHECK(free.correlation == own.correlation);
  CHECK_FALSE(cgal_wm::detect_watermark(m, suspect, marked.record, "someone else").detected);
  // switches by named parameter
  CHECK_THROWS_AS(cgal_wm::detect_watermark(m, suspect, marked.record, "owner", cgal_wm::parameters::resampling(false)),
                  cgal_wm::Mismatch_error);
  const auto strict = cgal_wm::detect_watermark(m, suspect, marked.record, "owner",
                                                cgal_wm::parameters::max_false_positive_rate(1e-300));
  CHECK(strict.max_false_positive_rate == 1e-300);
  CHECK(strict.p_value == own.p_value);
  // an original that is not the record's
  Mesh moved = m;
  cgal_wm::add_uniform_noise(moved, 1e-4, 1);
  CHECK_THROWS_AS(det.detect_copy(moved, suspect, "owner"), cgal_wm::Record_error);
  CHECK_THROWS_AS(cgal_wm::detect_watermark(moved, suspect, marked.record, "owner"), cgal_wm::Record_error);
}

TEST_CASE("a detector or embedder from a saved pyramid works as one that builds it, and only for its original",
          "[detection][pyramid_io]")
{
  const Mesh m = test::load("head");
  cgal_wm::Watermark_embedder<K> embedder(m);
  const auto copy = embedder.embed("owner");
  Mesh suspect = with_positions(m, copy.positions);
  cgal_wm::add_uniform_noise(suspect, 2e-3, 4);
  suspect = cgal_wm::reorder_vertices(suspect, 9);
  cgal_wm::apply_similarity(suspect, cgal_wm::random_similarity(3));

  std::stringstream saved;
  cgal_wm::write_pyramid(saved, embedder.pyramid());
  const std::string bytes = saved.str();
  auto load = [&] {
    std::istringstream is(bytes);
    return cgal_wm::read_pyramid<K>(is);
  };
  const cgal_wm::Watermark_detector<K> built(m, copy.record), loaded(m, copy.record, load());
  for (const std::string key : {"owner", "someone else"}) {
    const auto a = built.detect_copy(m, suspect, key), b = loaded.detect_copy(m, suspect, key);
    CHECK(a.detected == (key == "owner"));
    CHECK(b.detected == a.detected);
    CHECK(b.p_value == a.p_value);
    CHECK(b.correlation == a.correlation);
    CHECK(b.informed_z == a.informed_z);
    CHECK(b.surface_z == a.surface_z);
    CHECK(b.informed_filter == a.informed_filter);
  }

  // an embedder from the saved pyramid marks bit for bit as the one that built it
  const cgal_wm::Watermark_embedder<K> from_file(m, load());
  const auto again = from_file.embed("owner");
  CHECK(again.positions == copy.positions);
  CHECK(again.record.marked.size() == copy.record.marked.size());
  CHECK(again.record.level == copy.record.level);
  CHECK(from_file.levels() == embedder.levels());
  cgal_wm::Embedding_options coarse;
  coarse.coarse_vertices = 100;
  CHECK_THROWS_AS(cgal_wm::Watermark_embedder<K>(m, load(), coarse), cgal_wm::Mismatch_error);
  cgal_wm::Embedding_options angles;
  angles.min_triangle_angle = 5.;
  CHECK_THROWS_AS(cgal_wm::Watermark_embedder<K>(m, load(), angles), cgal_wm::Mismatch_error);

  // another original, other settings, another mesh's pyramid
  Mesh moved = m;
  cgal_wm::add_uniform_noise(moved, 1e-4, 1);
  CHECK_THROWS_AS(cgal_wm::Watermark_detector<K>(moved, copy.record, load()), cgal_wm::Record_error);
  CHECK_THROWS_AS(cgal_wm::Watermark_embedder<K>(moved, load()), cgal_wm::Mismatch_error);
  const auto other_level = cgal_wm::build_pyramid(m, copy.record.pyramid_coarse_vertices + 1,
                                                  cgal_wm::parameters::min_triangle_angle(
                                                      copy.record.min_triangle_angle,
                                                      cgal_wm::parameters::max_normal_change(copy.record.max_normal_change)));
  CHECK_THROWS_AS(cgal_wm::Watermark_detector<K>(m, copy.record, other_level), cgal_wm::Record_error);
  const auto uniform = cgal_wm::build_pyramid(m, copy.record.pyramid_coarse_vertices,
                                              cgal_wm::parameters::uniform_weights(true));
  CHECK_THROWS_AS(cgal_wm::Watermark_detector<K>(m, copy.record, uniform), cgal_wm::Record_error);
  const Mesh elephant = test::load("elephant");
  CHECK_THROWS_AS(cgal_wm::Watermark_detector<K>(m, copy.record, cgal_wm::build_pyramid(elephant, 300)),
                  cgal_wm::Record_error);
  // the same original with its vertices in another order is another original
  const Mesh shuffled = cgal_wm::reorder_vertices(m, 2);
  CHECK_THROWS_AS(cgal_wm::Watermark_detector<K>(
                      m, copy.record, cgal_wm::build_pyramid(shuffled, copy.record.pyramid_coarse_vertices)),
                  cgal_wm::Record_error);
}

TEST_CASE("the detector decides on the sign test, the informed detector or both with a union bound",
          "[detection]")
{
  const Mesh m = test::load("elephant");
  cgal_wm::Watermark_embedder<K> embedder(m);
  const auto copy = embedder.embed("owner");
  Mesh smoothed = with_positions(m, copy.positions);
  cgal_wm::laplacian_smooth(smoothed, 0.5, 15); // the low-pass attack the sign test loses
  std::vector<Point> attacked;
  for (auto v : vertices(smoothed)) attacked.push_back(smoothed.point(v));

  cgal_wm::Watermark_detector<K> det(m, copy.record);
  CHECK(det.statistic() == cgal_wm::defaults::statistic);
  det.set_statistic(cgal_wm::Detection_statistic::sign);
  const auto sign = det.detect(attacked, "owner");
  CHECK(sign.statistic == cgal_wm::Detection_statistic::sign);
  CHECK(sign.p_value == sign.sign_p_value);
  CHECK(sign.informed_filter.empty());

  det.set_statistic(cgal_wm::Detection_statistic::informed);
  const auto informed = det.detect(attacked, "owner");
  CHECK(informed.p_value == informed.informed_p_value);
  CHECK(informed.sign_p_value == sign.p_value); // the sign test is always computed, unchanged
  CHECK_FALSE(informed.informed_filter.empty());
  CHECK(informed.detected);

  det.set_statistic(cgal_wm::Detection_statistic::combined);
  const auto both = det.detect(attacked, "owner");
  CHECK(both.p_value == std::min(1., 2. * std::min(both.sign_p_value, both.informed_p_value)));
  CHECK(both.detected);
  CHECK(both.detected == (both.p_value <= both.max_false_positive_rate));

  // the unmarked original and a wrong key stay undetected under every statistic
  for (auto s : {cgal_wm::Detection_statistic::informed, cgal_wm::Detection_statistic::combined}) {
    det.set_statistic(s);
    CHECK_FALSE(det.detect(embedder.pyramid().original_positions(), "owner").detected);
    CHECK_FALSE(det.detect(attacked, "not the owner").detected);
  }
  CHECK(cgal_wm::statistic_from_name("combined") == cgal_wm::Detection_statistic::combined);
  CHECK_THROWS_AS(cgal_wm::statistic_from_name("median"), cgal_wm::Error);
}

TEST_CASE("the informed and combined p-values keep their promise on unmarked attacked copies (2,000 keys each)",
          "[detection][calibration]")
{
  // Each copy goes through copy detection's own alignment (registration of the shrunk or moved
  // copies, resampling of the subdivided one); the key-independent parts (alignment, extracted
  // bits, informed observation) are computed once and only the decisions are repeated. For a
  // valid p-value the rate of p <= a is at most a; the bounds are a plus four binomial
  // standard deviations of 2,000 keys.
  const std::size_t trials = 2000;
  for (const std::string name : {"head", "elephant"}) {
    const Mesh m = test::load(name);
    const cgal_wm::Watermark_embedder<K> e(m);
    const auto marked = e.embed("owner");
    const cgal_wm::Watermark_detector<K> det(e, marked.record);
    const cgal_wm::Informed_reference<K> ref(e.pyramid(), marked.record);
    std::vector<std::pair<std::string, Mesh>> copies;
    auto add = [&](const std::string& what, Mesh c, auto attack) {
      attack(c);
      copies.emplace_back(what, std::move(c));
    };
    add("noise 0.45%", m, [](Mesh& c) { cgal_wm::add_uniform_noise(c, 0.0045, 31); });
    add("laplacian 0.5 x 15", m, [](Mesh& c) { cgal_wm::laplacian_smooth(c, 0.5, 15); });
    add("laplacian 0.5 x 15, moved", m, [](Mesh& c) {
      cgal_wm::laplacian_smooth(c, 0.5, 15);
      cgal_wm::apply_similarity(c, cgal_wm::random_similarity(32, 2., 0.5, 2.));
    });
    add("taubin 30", m, [](Mesh& c) { cgal_wm::taubin_smooth(c, 30); });
    add("7-bit quantization", m, [](Mesh& c) { cgal_wm::quantize_coordinates(c, 7); });
    add("loop subdivision", m, [](Mesh& c) { cgal_wm::subdivide(c, cgal_wm::Subdivision_scheme::loop); });
    add("marked, laplacian 0.5 x 15, other keys", with_positions(m, marked.positions),
        [](Mesh& c) { cgal_wm::laplacian_smooth(c, 0.5, 15); });
    for (const auto& [what, copy] : copies) {
      const auto a = cgal_wm::align_copy(e.pyramid(), m, copy, marked.record.diagonal);
      const auto* missing = a.missing.empty() ? nullptr : &a.missing;
      const auto extracted = det.detect(a.positions, "any key", 1e-6, missing).extracted;
      const auto obs = cgal_wm::observe_informed(ref, a.positions, missing);
      std::size_t informed_low = 0, combined_low = 0, combined_tenth = 0;
      double smallest = 1.;
      cgal_wm::Keyed_generator g(std::uint64_t(4242));
      const cgal_wm::Rademacher_tail null(obs.y);
      for (std::size_t t = 0; t < trials; ++t) {
        const std::string key = "k" + std::to_string(g.next());
        const double pi = cgal_wm::decide_informed(marked.record, obs, null, key).p_value;
        const double pc = cgal_wm::combined_p_value(cgal_wm::decide_watermark(extracted, marked.record, key).p_value, pi);
        informed_low += pi <= 0.01;
        combined_low += pc <= 0.01;
        combined_tenth += pc <= 0.1;
        smallest = std::min(smallest, pc);
      }
      const double n = double(trials);
      INFO(name << ", " << what << " (registered " << a.registered << ", resampled " << a.resampled << ", filter "
                << obs.filter.description() << "): rate of p <= 0.01 informed " << double(informed_low) / n
                << ", combined " << double(combined_low) / n << "; of combined p <= 0.1 " << double(combined_tenth) / n
                << "; smallest combined p " << smallest);
      CHECK(double(informed_low) / n <= 0.01 + 4. * std::sqrt(0.01 * 0.99 / n));
      CHECK(double(combined_low) / n <= 0.01 + 4. * std::sqrt(0.01 * 0.99 / n));
      CHECK(double(combined_tenth) / n <= 0.1 + 4. * std::sqrt(0.1 * 0.9 / n));
      CHECK(smallest > 1e-6); // no key accused: 2,000 keys make p <= 1e-6 a 0.2% event at most
    }
    // the detector decides on the same combined p-value
    cgal_wm::Watermark_detector<K> both(e, marked.record);
    both.set_statistic(cgal_wm::Detection_statistic::combined);
    const auto d = both.detect_copy(copies.back().second, "someone else");
    CHECK(d.p_value == cgal_wm::combined_p_value(d.sign_p_value, d.informed_p_value));
  }
}
