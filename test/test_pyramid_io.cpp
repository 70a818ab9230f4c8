// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// pyramid_io.h: a saved pyramid reads back bit for bit, and a damaged or inconsistent file is
// refused with Io_error, never read out of bounds.

#include "test_util.h"

#include <cgal_wm/internal/sha256.h>
#include <cgal_wm/level_selection.h>
#include <cgal_wm/pyramid_io.h>

#include <CGAL/Subdivision_method_3/subdivision_methods_3.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/generators.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>

using test::K;
using test::Mesh;
using test::Point;

namespace {

using Pyramid = cgal_wm::Mesh_pyramid<K>;

std::string bytes_of(const Pyramid& p)
{
  std::ostringstream os;
  cgal_wm::write_pyramid(os, p);
  return os.str();
}

Pyramid read_bytes(const std::string& bytes)
{
  std::istringstream is(bytes);
  return cgal_wm::read_pyramid<K>(is, "test bytes");
}

// Replaces the trailing digest with the one of the changed content, as a deliberate edit would.
std::string resigned(std::string bytes)
{
  const std::size_t body = bytes.size() - 32;
  const auto d = cgal_wm::internal::sha256(bytes.substr(0, body));
  std::memcpy(&bytes[body], d.data(), 32);
  return bytes;
}

// Where each array of the documented layout starts (its 64-bit length), in file order.
struct Array_at {
  std::size_t length_at, element_size, count;
};
std::vector<Array_at> arrays_of(const std::string& bytes)
{
  const std::size_t element[] = {8, 4, 4, 4, 8, 4, 8, 4, 4, 8, 4};
  std::size_t at = 16 + 4 + 4 + 8 + 8 + 8 + 1 + 1;
  std::vector<Array_at> out;
  for (std::size_t e : element) {
    std::uint64_t n;
    std::memcpy(&n, &bytes[at], 8);
    out.push_back({at, e, std::size_t(n)});
    at += 8 + std::size_t(n) * e;
  }
  REQUIRE(at == bytes.size() - 32);
  return out;
}
enum Array { positions, fine_faces, coarse_faces, steps, step_rows, row_vertices, row_entries, entry_vertices,
             weights, frame_pairs, frame_vertices };

template <typename T>
std::string with_element(const std::string& bytes, const Array_at& a, std::size_t i, T value)
{
  REQUIRE(sizeof(T) == a.element_size);
  REQUIRE(i < a.count);
  std::string out = bytes;
  std::memcpy(&out[a.length_at + 8 + i * sizeof(T)], &value, sizeof(T));
  return resigned(out);
}

void require_refused(const std::string& bytes, const std::string& why)
{
  INFO("expected refusal: " << why);
  try {
    read_bytes(bytes);
    FAIL("the file was read");
  } catch (const cgal_wm::Io_error& e) {
    INFO(e.what());
    CHECK(std::string(e.what()).find(why) != std::string::npos);
  }
}

} // namespace

TEST_CASE("a saved pyramid reads back bit for bit and writes the same bytes again", "[pyramid][pyramid_io]")
{
  for (const std::string name : {"head", "elephant"}) { // with a border, closed
    INFO(name);
    const Mesh m = test::load(name);
    const std::size_t n = num_vertices(m);
    const Pyramid p = cgal_wm::build_pyramid(m, n / 10, cgal_wm::parameters::min_triangle_angle(7.5));
    const std::string bytes = bytes_of(p);
    const Pyramid q = read_bytes(bytes);
    CHECK(q.settings() == p.settings());
    CHECK(q.settings().coarse_vertices == n / 10);
    CHECK(q.settings().min_triangle_angle == 7.5);
    CHECK(q.original_positions() == p.original_positions());
    CHECK(q.fine_faces() == p.fine_faces());
    CHECK(q.coarse_faces() == p.coarse_faces());
    REQUIRE(q.number_of_steps() == p.number_of_steps());
    REQUIRE(q.number_of_rows() == p.number_of_rows());
    for (std::size_t s = 0; s < p.number_of_steps(); ++s) {
      REQUIRE(q.steps()[s].removed == p.steps()[s].removed);
      REQUIRE(q.steps()[s].survivor == p.steps()[s].survivor);
      REQUIRE(q.step_rows(s) == p.step_rows(s));
    }
    for (std::size_t r = 0; r < p.number_of_rows(); ++r) {
      REQUIRE(q.row_vertex(r) == p.row_vertex(r));
      REQUIRE(q.row_weights(r) == p.row_weights(r));
    }
    CHECK(q.original_analysis().positions == p.original_analysis().positions);
    CHECK(q.original_analysis().details == p.original_analysis().details);
    CHECK(bytes_of(q) == bytes);
    // the operators, on positions that are not the original's
    std::vector<Point> noisy;
    std::mt19937 gen(5);
    std::normal_distribution<double> g(0., 1e-3);
    for (const auto& x : p.original_positions()) noisy.emplace_back(x.x() + g(gen), x.y() + g(gen), x.z() + g(gen));
    const std::size_t level = p.coarse_vertex_count() + (n - p.coarse_vertex_count()) / 3;
    CHECK(q.replay(noisy, level) == p.replay(noisy, level));
    CHECK(q.synthesize(p.analyze(noisy, level)) == p.synthesize(p.analyze(noisy, level)));
    CHECK(q.vertices_at(level) == p.vertices_at(level));
    const cgal_wm::Watermark_level<K> lp(p, level), lq(q, level);
    CHECK(lq.present() == lp.present());
    CHECK(lq.coarse_positions() == lp.coarse_positions());
  }
  // the other settings are kept too
  const Mesh m = test::load("head");
  const Pyramid u = cgal_wm::build_pyramid(
      m, 200, cgal_wm::parameters::uniform_weights(
             true, cgal_wm::parameters::relax_boundary(false, cgal_wm::parameters::max_normal_change(45.))));
  const Pyramid v = read_bytes(bytes_of(u));
  CHECK(v.settings() == u.settings());
  CHECK(v.settings().uniform_weights);
  CHECK_FALSE(v.settings().relax_boundary);
  CHECK(v.settings().max_normal_change == 45.);
  CHECK(v.settings() != read_bytes(bytes_of(cgal_wm::build_pyramid(m, 200))).settings());
}

TEST_CASE("a pyramid whose steps name hundreds of vertices reconstructs and reads back", "[pyramid][pyramid_io]")
{
  // A bipyramid over a 400-gon: each apex has 400 neighbours, so a collapse on the equator
  // names more vertices than a step's table addresses and is stored verbatim.
  const std::size_t k = 400;
  Mesh m;
  std::vector<Mesh::Vertex_index> ring;
  for (std::size_t i = 0; i < k; ++i) {
    const double a = 2. * M_PI * double(i) / double(k);
    ring.push_back(m.add_vertex(Point(std::cos(a), std::sin(a), 0.03 * std::sin(7. * a))));
  }
  const auto top = m.add_vertex(Point(0., 0., 1.)), bottom = m.add_vertex(Point(0., 0., -1.2));
  for (std::size_t i = 0; i < k; ++i) {
    m.add_face(ring[i], ring[(i + 1) % k], top);
    m.add_face(ring[(i + 1) % k], ring[i], bottom);
  }
  REQUIRE(m.number_of_faces() == 2 * k);
  REQUIRE(CGAL::is_closed(m));
  const Pyramid p = cgal_wm::build_pyramid(m, k / 2);
  REQUIRE(p.number_of_steps() > 0);
  std::size_t widest = 0;
  for (std::size_t s = 0; s < p.number_of_steps(); ++s) {
    std::vector<cgal_wm::internal::Index> named;
    const auto [r0, r1] = p.step_rows(s);
    for (std::size_t r = r0; r < r1; ++r) {
      named.push_back(p.row_vertex(r));
      for (const auto& e : p.row_weights(r)) named.push_back(e.first);
    }
    std::sort(named.begin(), named.end());
    widest = std::max(widest, std::size_t(std::unique(named.begin(), named.end()) - named.begin()));
  }
  CHECK(widest > cgal_wm::internal::Pyramid_rows::local_table_limit);
  const auto back = p.synthesize(p.original_analysis());
  CHECK(test::max_distance(back, p.original_positions()) <= 1e-9 * test::diagonal(m));
  const std::string bytes = bytes_of(p);
  const Pyramid q = read_bytes(bytes);
  CHECK(bytes_of(q) == bytes);
  CHECK(q.synthesize(q.original_analysis()) == back);
}

TEST_CASE("a damaged pyramid file is refused", "[pyramid][pyramid_io][errors]")
{
  const Mesh m = test::load("head");
  const std::string bytes = bytes_of(cgal_wm::build_pyramid(m, 150));
  // empty, foreign, truncated
  require_refused("", "signature");
  require_refused("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "signature");
  for (std::size_t keep : {std::size_t(16), std::size_t(40), bytes.size() / 2, bytes.size() - 1})
    require_refused(bytes.substr(0, keep), keep < 56 ? "ends early" : "digest");
  // one changed byte anywhere: the digest sees it
  std::mt19937 gen(3);
  for (int t = 0; t < 50; ++t) {
    std::string b = bytes;
    const std::size_t at = 24 + gen() % (b.size() - 24);
    b[at] = char(b[at] ^ (1 + gen() % 255));
    require_refused(b, "digest");
  }
  // another version or byte order, trailing bytes, re-signed
  {
    std::string b = bytes;
    for (const std::uint32_t v : {1u, 3u}) { // 1: the format with double weights
      std::memcpy(&b[16], &v, 4);
      require_refused(resigned(b), "format version " + std::to_string(v) + ", this library reads version 2 (rebuild it)");
    }
    const std::uint32_t order = 0x04030201u;
    b = bytes;
    std::memcpy(&b[20], &order, 4);
    require_refused(resigned(b), "byte order");
    b = bytes;
    b.insert(b.size() - 32, "x");
    require_refused(resigned(b), "after its last array");
  }
  // the file cannot be opened
  CHECK_THROWS_AS(cgal_wm::read_pyramid_file<K>("/nonexistent/dir/p.pyramid"), cgal_wm::Io_error);
}

TEST_CASE("a re-signed pyramid file with inconsistent arrays is refused, never read out of bounds",
          "[pyramid][pyramid_io][errors]")
{
  const Mesh m = test::load("head");
  const Pyramid p = cgal_wm::build_pyramid(m, 150);
  const std::string bytes = bytes_of(p);
  const auto a = arrays_of(bytes);
  const auto N = std::uint32_t(p.fine_vertex_count());
  REQUIRE(a[positions].count == 3 * std::size_t(N));
  REQUIRE(a[steps].count == 2 * p.number_of_steps());
  const double nan = std::numeric_limits<double>::quiet_NaN();

  require_refused(with_element<double>(bytes, a[positions], 7, nan), "not finite");
  require_refused(with_element<std::uint32_t>(bytes, a[fine_faces], 5, N), "out of range");
  require_refused(with_element<std::uint32_t>(bytes, a[fine_faces], 3, p.fine_faces()[1][1]), "repeats a vertex");
  require_refused(with_element<std::uint32_t>(bytes, a[fine_faces], 4, p.fine_faces()[7][0]), "not a valid mesh");
  // a coarse face naming a removed vertex
  require_refused(with_element<std::uint32_t>(bytes, a[coarse_faces], 0, p.steps()[0].removed), "the steps remove");
  require_refused(with_element<std::uint32_t>(bytes, a[steps], 0, N + 1), "out of range");
  // a step removing a vertex that an earlier step removed
  require_refused(with_element<std::uint32_t>(bytes, a[steps], 2, p.steps()[0].removed), "already removed");
  require_refused(with_element<std::uint64_t>(bytes, a[step_rows], 1, 0), "no rows");
  require_refused(with_element<std::uint64_t>(bytes, a[step_rows], 0, 1), "start at 0");
  require_refused(with_element<std::uint32_t>(bytes, a[row_vertices], 0, p.steps()[0].survivor), "removed vertex");
  require_refused(with_element<std::uint32_t>(bytes, a[entry_vertices], 9, ~std::uint32_t(0)), "out of range");
  require_refused(with_element<std::uint64_t>(bytes, a[row_entries], 2, 0), "decreases");
  // offsets are held in 32 bits: one beyond that is refused as such, one within it that
  // does not end at the last entry as not covering them
  require_refused(with_element<std::uint64_t>(bytes, a[row_entries], a[row_entries].count - 1, std::uint64_t(1) << 40),
                  "larger than a pyramid holds");
  require_refused(with_element<std::uint64_t>(bytes, a[row_entries], a[row_entries].count - 1,
                                              std::uint64_t(a[entry_vertices].count) + 1),
                  "cover");
  require_refused(with_element<float>(bytes, a[weights], 11, std::numeric_limits<float>::infinity()), "not finite");
  require_refused(with_element<std::uint64_t>(bytes, a[frame_pairs], 1, 1), "not pairs");
  require_refused(with_element<std::uint32_t>(bytes, a[frame_vertices], 1, N), "out of range");
  {
    // a length longer than the file: refused before anything is allocated
    std::string b = bytes;
    const std::uint64_t huge = std::uint64_t(1) << 60;
    std::memcpy(&b[a[weights].length_at], &huge, 8);
    require_refused(resigned(b), "longer than the file");
  }

  // Random damage, re-signed: every file is refused with Io_error or read into a pyramid
  // whose operators run (under the sanitizers, this is where an unchecked index would show).
  std::mt19937 gen(11);
  std::size_t refused = 0, read = 0;
  for (int t = 0; t < 300; ++t) {
    std::string b = bytes;
    for (int k = 0, hits = 1 + int(gen() % 4); k < hits; ++k) {
      const std::size_t at = 24 + gen() % (b.size() - 56);
      b[at] = char(gen() % 4 == 0 ? 0xff : gen());
    }
    try {
      const Pyramid q = read_bytes(resigned(b));
      ++read;
      const auto coarse = q.replay(q.original_positions());
      CHECK(coarse.size() == q.fine_vertex_count());
      CHECK(q.synthesize(q.analyze(q.original_positions())).size() == q.fine_vertex_count());
      const cgal_wm::Watermark_level<K> level(q, q.coarse_vertex_count());
      CHECK(level.present().size() == q.coarse_vertex_count());
    } catch (const cgal_wm::Io_error&) {
      ++refused;
    }
  }
  INFO("refused " << refused << ", read " << read);
  CHECK(refused > 100);
  CHECK(refused + read == 300);
}

TEST_CASE("write_pyramid_file writes atomically and read_pyramid_file reads it back", "[pyramid][pyramid_io]")
{
  const Mesh m = test::load("head");
  const Pyramid p = cgal_wm::build_pyramid(m, 300);
  const test::Scratch_dir dir;
  cgal_wm::write_pyramid_file(dir / "head.pyramid", p);
  CHECK(bytes_of(cgal_wm::read_pyramid_file<K>(dir / "head.pyramid")) == bytes_of(p));
  CHECK(dir.entries() == 1); // no temporary file left
  CHECK_THROWS_AS(cgal_wm::write_pyramid_file(dir / "missing/head.pyramid", p), cgal_wm::Io_error);
}

TEST_CASE("a pyramid file whose fine faces pinch a closed umbrella is refused, not replayed for ever",
          "[pyramid][pyramid_io][errors]")
{
  // Found by fuzz_pyramid: three byte edits of the fuzzer's reference pyramid (an icosahedron
  // subdivided once, one face removed) move faces so that one vertex carries a closed umbrella
  // and two faces hanging from it. Its circulation sees the closed umbrella alone; the file
  // was read, and replaying the collapses on its faces never ended.
  Mesh m;
  CGAL::make_icosahedron(m, Point(0, 0, 0), 1.);
  CGAL::Subdivision_method_3::Loop_subdivision(m, CGAL::parameters::number_of_iterations(1));
  CGAL::Euler::remove_face(halfedge(*faces(m).begin(), m), m);
  m.collect_garbage();
  const std::string reference = bytes_of(cgal_wm::build_pyramid(m, 12));
  std::string body = reference.substr(24, reference.size() - 24 - 32);
  const unsigned char edits[] = {0xff, 0x02, 0xff, 0x04, 0x02, 0xfe, 0x06, 0x00, 0x00, 0x03, 0x02, 0x06, 0x00, 0x00, 0x03};
  for (std::size_t i = 0; i + 5 <= sizeof(edits); i += 5) {
    std::uint32_t at;
    std::memcpy(&at, edits + i, 4);
    body[at % body.size()] = char(edits[i + 4]);
  }
  require_refused(resigned(reference.substr(0, 24) + body + std::string(32, '\0')), "non-manifold");
}
