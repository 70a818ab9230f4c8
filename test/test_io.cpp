// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Reading and writing files, and the input checks every algorithm relies on.

#include "test_util.h"

#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/io.h>
#include <cgal_wm/random.h>

#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using test::Mesh;
using test::Scratch_dir;
using test::Point;

namespace {

std::string slurp(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void scale(Mesh& m, double s)
{
  for (auto v : m.vertices()) {
    const Point& p = m.point(v);
    m.point(v) = Point(p.x() * s, p.y() * s, p.z() * s);
  }
}

} // namespace

TEST_CASE("an output set is written completely or not at all", "[io]")
{
  const Scratch_dir dir;
  const Mesh head = test::load("head");
  cgal_wm::write_files_atomically({{dir / "a.off", [&](std::ostream& os) { cgal_wm::write_mesh(os, ".off", head); }},
                                   {dir / "a.rec", [](std::ostream& os) { os << "record\n"; }}});
  Mesh back;
  cgal_wm::read_triangle_mesh(dir / "a.off", back);
  CHECK(back.number_of_vertices() == head.number_of_vertices());
  CHECK(slurp(dir / "a.rec") == "record\n");
  CHECK(dir.entries() == 2); // no temporary file left

  // the second file cannot be written: neither is, and the previous pair is untouched
  const std::string before = slurp(dir / "a.off");
  CHECK_THROWS_WITH(cgal_wm::write_files_atomically(
                        {{dir / "a.off", [](std::ostream& os) { os << "new mesh"; }},
                         {dir / "missing/a.rec", [](std::ostream& os) { os << "new record"; }}}),
                    Catch::Contains("does not exist"));
  CHECK(slurp(dir / "a.off") == before);
  CHECK(slurp(dir / "a.rec") == "record\n");
  CHECK(dir.entries() == 2);
  // a writer that fails leaves nothing either
  CHECK_THROWS_AS(cgal_wm::write_files_atomically(
                      {{dir / "b.off", [](std::ostream& os) { os << "x"; }},
                       {dir / "b.rec", [](std::ostream& os) { os.setstate(std::ios::failbit); }}}),
                  cgal_wm::Io_error);
  CHECK(dir.entries() == 2);
  CHECK_THROWS_WITH(cgal_wm::write_mesh_atomically(dir / "c.xyz", head), Catch::Contains(".xyz"));
  CHECK_THROWS_WITH(cgal_wm::write_text_atomically(dir.path.string(), "x"), Catch::Contains("directory"));
  CHECK(dir.entries() == 2);
}

// Runs `child` in a forked process with the default disposition of SIGTERM and the removal of
// temporary files installed (Catch2 has handlers of its own), optionally sends it SIGTERM
// `kill_after_seconds` after it has started `child`, and returns the status waitpid() saw.
template <typename F>
int in_child_process(F child, double kill_after_seconds = -1.)
{
  int ready[2];
  REQUIRE(::pipe(ready) == 0);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    std::signal(SIGTERM, SIG_DFL);
    cgal_wm::remove_temporary_files_on_signals();
    ::close(ready[0]);
    const char go = 1;
    if (::write(ready[1], &go, 1) != 1) ::_exit(1);
    ::close(ready[1]);
    child();
    ::_exit(0);
  }
  ::close(ready[1]);
  char go = 0;
  const bool started = ::read(ready[0], &go, 1) == 1;
  ::close(ready[0]);
  if (started && kill_after_seconds >= 0.) {
    std::this_thread::sleep_for(std::chrono::duration<double>(kill_after_seconds));
    ::kill(pid, SIGTERM);
  }
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  return status;
}

TEST_CASE("a termination signal during a write removes its temporary files", "[io][signal]")
{
  const Scratch_dir dir;
  // the signal arrives while the second file is written: the first one's temporary exists
  const int status = in_child_process([&] {
    cgal_wm::write_files_atomically({{dir / "a.off", [](std::ostream& os) { os << "mesh"; }},
                                     {dir / "a.rec", [](std::ostream& os) {
                                        std::raise(SIGTERM);
                                        os << "record";
                                      }}});
  });
  CHECK(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGTERM); // the process still ends by the signal
  CHECK(dir.entries() == 0);

  // signals at arbitrary moments of a loop of pair writes: no temporary is ever left, and the
  // pair in place is always one pair (a signal between the two renames would leave a mesh of
  // one write beside the record of the previous one)
  for (double after : {0.01, 0.03, 0.1}) {
    INFO("signal after " << after << " s");
    const int looped = in_child_process(
        [&] {
          for (unsigned i = 0;; ++i)
            cgal_wm::write_files_atomically({{dir / "b.off", [i](std::ostream& os) { os << i; }},
                                             {dir / "b.rec", [i](std::ostream& os) { os << i; }}});
        },
        after);
    CHECK(WIFSIGNALED(looped));
    CHECK(WTERMSIG(looped) == SIGTERM);
    const bool both = fs::exists(dir / "b.off") && fs::exists(dir / "b.rec");
    CHECK(dir.entries() == (both ? 2u : 0u));
    if (both) CHECK(slurp(dir / "b.off") == slurp(dir / "b.rec"));
  }
}

TEST_CASE("polygon soups are written atomically in every format", "[io]")
{
  const Scratch_dir dir;
  const std::vector<Point> points{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<std::vector<std::size_t>> triangles{{0, 1, 2}, {0, 1, 3}, {0, 1, 3}}; // an edge of 3 faces
  for (const std::string ext : {".off", ".obj", ".ply", ".stl", ".ts"}) {
    INFO(ext);
    cgal_wm::write_polygon_soup_atomically(dir / ("s" + ext), points, triangles);
    std::vector<Point> p;
    std::vector<std::vector<std::size_t>> t;
    REQUIRE(CGAL::IO::read_polygon_soup(dir / ("s" + ext), p, t));
    CHECK(t.size() == triangles.size());
  }
  CHECK(dir.entries() == 5);
  CHECK_THROWS_WITH(cgal_wm::write_polygon_soup_atomically(dir / "s.xyz", points, triangles), Catch::Contains(".xyz"));
  CHECK(dir.entries() == 5);
}

// The readers and writers silence CGAL's messages by swapping std::cerr's buffer, which is
// global: unsynchronised, two threads could each restore the other's buffer and leave std::cerr
// on a destroyed one (a crash at exit). Four threads read and write meshes at once; everything
// written must be whole, nothing temporary left, and std::cerr must still be its own afterwards;
// a fifth thread reports progress on std::cerr under Cerr_lock, and every line must arrive.
TEST_CASE("meshes are read and written from several threads at once", "[io][threads]")
{
  const Scratch_dir dir;
  const Mesh head = test::load("head");
  const std::string source = dir / "head.off";
  cgal_wm::write_mesh_atomically(source, head);
  auto* const cerr_buffer = std::cerr.rdbuf();
  std::ostringstream sink; // std::cerr while the threads run
  std::cerr.rdbuf(sink.rdbuf());
  constexpr int threads = 4, rounds = 6;
  std::vector<std::string> failures(threads);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      try {
        for (int r = 0; r < rounds; ++r) {
          Mesh m;
          cgal_wm::read_triangle_mesh(source, m);
          const std::string out = dir / ("t" + std::to_string(t) + (r % 2 ? ".ply" : ".off"));
          cgal_wm::write_files_atomically({{out, [&](std::ostream& os) { cgal_wm::write_mesh(os, out.substr(out.size() - 4), m); }},
                                           {out + ".txt", [&](std::ostream& os) { os << m.number_of_faces(); }}});
          try { // a failing reader, whose CGAL messages go to the silenced buffer
            Mesh bad;
            cgal_wm::read_triangle_mesh(dir / "missing.off", bad);
          } catch (const cgal_wm::Io_error&) {
          }
        }
      } catch (const std::exception& e) {
        failures[std::size_t(t)] = e.what();
      }
    });
  // a progress reporter beside them: under Cerr_lock none of its lines lands in a silenced buffer
  constexpr int lines = 200;
  std::thread reporter([] {
    for (int k = 0; k < lines; ++k) {
      const cgal_wm::internal::Cerr_lock lock;
      std::cerr << "progress " << k << "\n";
    }
  });
  for (auto& th : pool) th.join();
  reporter.join();
  std::cerr.rdbuf(cerr_buffer);
  int seen = 0;
  std::istringstream back_lines(sink.str());
  for (std::string line; std::getline(back_lines, line);) seen += line == "progress " + std::to_string(seen);
  CHECK(seen == lines);
  for (const auto& f : failures) CHECK(f.empty());
  CHECK(std::cerr.rdbuf() == cerr_buffer);
  for (int t = 0; t < threads; ++t)
    for (const char* ext : {".off", ".ply"}) {
      const std::string out = dir / ("t" + std::to_string(t) + ext);
      Mesh back;
      cgal_wm::read_triangle_mesh(out, back);
      CHECK(back.number_of_faces() == head.number_of_faces());
      CHECK(slurp(out + ".txt") == std::to_string(head.number_of_faces()));
    }
  CHECK(dir.entries() == 1 + 4 * threads); // head.off and each thread's two meshes and two texts
}

TEST_CASE("a legal 250-character file name can be written", "[io]")
{
  const Scratch_dir dir;
  const std::string name = std::string(246, 'n') + ".off";
  REQUIRE(name.size() == 250);
  cgal_wm::write_mesh_atomically(dir / name, test::load("head"));
  CHECK(fs::is_regular_file(dir / name));
  CHECK(dir.entries() == 1);
  const auto perms = fs::status(dir / name).permissions();
  CHECK((perms & fs::perms::owner_read) != fs::perms::none); // not mkstemp's 0600 only, umask applies
}

TEST_CASE("every mesh format round-trips through the atomic writer", "[io]")
{
  const Scratch_dir dir;
  const Mesh head = test::load("head");
  for (const std::string ext : {".off", ".obj", ".ply", ".stl", ".ts"}) {
    INFO(ext);
    cgal_wm::write_mesh_atomically(dir / ("m" + ext), head);
    Mesh back;
    cgal_wm::read_triangle_mesh(dir / ("m" + ext), back);
    CHECK(back.number_of_faces() == head.number_of_faces());
  }
}

TEMPLATE_TEST_CASE("an OFF file written reads back to the same doubles and faces", "[io]", test::Mesh,
                   test::Polyhedron)
{
  // head with every coordinate perturbed in its last digits, and values far from 1, so that
  // the shortest round-trip digits are exercised rather than the file's own short ones
  const Scratch_dir dir;
  const Mesh head = test::load("head");
  Mesh m = head;
  cgal_wm::Keyed_generator g(std::uint64_t(7));
  for (auto v : m.vertices()) {
    const auto p = m.point(v);
    m.point(v) = test::Point(p.x() * (1. + 1e-9 * g.uniform01()), p.y() * 1e-300 + 1e-310 * g.uniform01(),
                             p.z() * 1e12 + g.uniform01());
  }
  TestType written;
  CGAL::copy_face_graph(m, written);
  cgal_wm::write_mesh_atomically(dir / "m.off", written);
  Mesh back;
  cgal_wm::read_triangle_mesh(dir / "m.off", back);
  // what was written, in the order of its vertex and face ranges; faces as index cycles
  // rotated to start at their smallest index, wherever each mesh starts them
  const auto cycle = [](std::vector<std::size_t> c) {
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    return c;
  };
  std::vector<test::Point> points;
  std::map<typename boost::graph_traits<TestType>::vertex_descriptor, std::size_t> index;
  for (auto v : vertices(written)) {
    index.emplace(v, points.size());
    points.push_back(get(CGAL::vertex_point, written, v));
  }
  std::vector<std::vector<std::size_t>> polygons;
  for (auto f : faces(written)) {
    std::vector<std::size_t> c;
    for (auto v : CGAL::vertices_around_face(halfedge(f, written), written)) c.push_back(index.at(v));
    polygons.push_back(cycle(c));
  }
  REQUIRE(back.number_of_vertices() == points.size());
  REQUIRE(back.number_of_faces() == polygons.size());
  std::size_t same_points = 0, same_faces = 0, i = 0;
  for (auto v : back.vertices()) same_points += back.point(v) == points[i++];
  i = 0;
  for (auto f : back.faces()) {
    std::vector<std::size_t> c;
    for (auto v : CGAL::vertices_around_face(back.halfedge(f), back)) c.push_back(std::size_t(v));
    same_faces += cycle(c) == polygons[i++];
  }
  CHECK(same_points == points.size());
  CHECK(same_faces == polygons.size());
}

TEST_CASE("unreadable mesh files get one clear error, not a crash or CGAL's messages", "[io]")
{
  const Scratch_dir dir;
  Mesh m;
  CHECK_THROWS_WITH(cgal_wm::read_triangle_mesh(dir / "missing.off", m), Catch::Contains("no such file"));
  CHECK_THROWS_WITH(cgal_wm::read_triangle_mesh(dir.path.string(), m), Catch::Contains("is a directory"));
  std::ofstream(dir / "huge.off") << "OFF\n2000000000 2000000000 0\n0 0 0\n";
  std::ofstream(dir / "huge.ply") << "ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\n"
                                     "property float y\nproperty float z\nelement face 1\n"
                                     "property list uchar int vertex_indices\nend_header\n0 0 0\n";
  std::ofstream(dir / "junk.off") << "OFF\n3 1 0\n0 0 0\n1 0 zero\n";
  std::ofstream(dir / "mesh.txt") << "OFF\n";
  // found by fuzz_mesh: a face naming a vertex beyond the vertex list overflowed CGAL's builder
  std::ofstream(dir / "index.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n";
  std::ofstream(dir / "index.off") << "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n";
  // found by fuzz_mesh: a vertex coordinate of an integer type made CGAL's PLY reader call
  // through a null pointer
  std::ofstream(dir / "uint16.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                       "property uint16 y\nproperty float z\nelement face 1\n"
                                       "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  std::ostringstream captured;
  auto* old = std::cerr.rdbuf(captured.rdbuf());
  CHECK_THROWS_WITH(cgal_wm::read_triangle_mesh(dir / "huge.off", m), Catch::Contains("announces 2000000000 vertices"));
  CHECK_THROWS_WITH(cgal_wm::read_triangle_mesh(dir / "huge.ply", m),
                    Catch::Contains("announces 2000000000 items of PLY element 'vertex'"));
  CHECK_THROWS_AS(cgal_wm::read_triangle_mesh(dir / "junk.off", m), cgal_wm::Invalid_mesh_error);
  CHECK_THROWS_WITH(cgal_wm::read_triangle_mesh(dir / "mesh.txt", m), Catch::Contains("unknown extension"));
  CHECK_THROWS_WITH(cgal_wm::read_triangle_mesh(dir / "index.ply", m), Catch::Contains("vertex index 7"));
  CHECK_THROWS_AS(cgal_wm::read_triangle_mesh(dir / "index.off", m), cgal_wm::Invalid_mesh_error);
  CHECK_THROWS_WITH(cgal_wm::read_triangle_mesh(dir / "uint16.ply", m), Catch::Contains("'y' of type uint16"));
  std::cerr.rdbuf(old);
  CHECK(captured.str().empty());
}

// Each of these made CGAL's readers allocate what a few bytes announce (terabytes: an abort or
// the out-of-memory killer) or loop 2^64 times; the first was found by fuzz_mesh in CI.
TEST_CASE("sizes a mesh file announces are bounded by the file's size", "[io]")
{
  const Scratch_dir dir;
  const auto write = [&](const char* name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return dir / name;
  };
  const std::string tri = "0 0 0\n1 0 0\n0 1 0\n";
  const std::string ply_head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                               "property float z\nelement face 1\n";
  const std::string be3 = std::string("\0\0\0\3", 4), be1 = std::string("\0\0\0\1", 4), be0(4, '\0');
  const std::string le_vertices = std::string(12, '\0') + std::string("\0\0\x80\x3f", 4) + std::string(8, '\0') +
                                  std::string(8, '\0') + std::string("\0\0\x80\x3f", 4);
  struct Case {
    std::string file, bytes, why;
  };
  const std::vector<Case> cases = {
      {"face.off", "OFF\n3 1 0\n" + tri + "99999999999999 0 1 2\n", "a face of 99999999999999 vertices"},
      {"negative-face.off", "OFF\n3 1 0\n" + tri + "-3 0 1 2\n", "vertices, more than the file can hold"},
      {"binary-face.off", "OFF BINARY\n" + be3 + be1 + be0 + std::string(36, '\0') + "\x7f\xff\xff\xff" + be0,
       "a face of 2147483647 vertices"},
      {"binary-count.off", "OFF BINARY\n\x7f\xff\xff\xf0\x7f" + std::string("\0\0\1", 3) + be0,
       "announces 2147483632 vertices"},
      {"negative-count.off", "OFF BINARY\n\xff\xff\xff\xf0" + be1 + be0, "announces 18446744073709551600 vertices"},
      {"skel.off", "SKEL\n2000000000 2000000000\n", "SKEL file"},
      {"element.ply", "ply\nformat ascii 1.0\nelement edge 1000000000000\n" + ply_head.substr(21) +
                          "property list uchar int vertex_indices\nend_header\n" + tri + "3 0 1 2\n",
       "announces 1000000000000 items of PLY element 'edge'"},
      {"negative-element.ply", "ply\nformat ascii 1.0\nelement edge -1\n" + ply_head.substr(21) +
                                   "property list uchar int vertex_indices\nend_header\n" + tri + "3 0 1 2\n",
       "announces -1 items of PLY element 'edge'"},
      {"list.ply", ply_head + "property list uint int vertex_indices\nend_header\n" + tri + "4000000000 0 1 2\n",
       "a PLY list of 4000000000 entries"},
      {"negative-list.ply", ply_head + "property list int int vertex_indices\nend_header\n" + tri + "-1 0 1 2\n",
       "a PLY list of -1 entries"},
      {"binary-list.ply",
       "ply\nformat binary_little_endian 1.0\n" + ply_head.substr(21) +
           "property list uint int vertex_indices\nend_header\n" + le_vertices + "\xf0\xff\xff\xff" +
           std::string("\0\0\0\0\1\0\0\0\2\0\0\0", 12),
       "a PLY list of 4294967280 entries"},
      {"overflow.ts", "GOCAD TSurf 1\nTFACE\nVRTX 2147483647 0 0 0\nVRTX 1 1 0 0\nVRTX 2 0 1 0\nTRGL 1 2 3\nEND\n",
       "has the index 2147483647"},
  };
  Mesh m;
  for (const auto& c : cases) {
    INFO(c.file);
    CHECK_THROWS_WITH(cgal_wm::read_triangle_mesh(write(c.file.c_str(), c.bytes), m), Catch::Contains(c.why));
  }
  // the same binary PLY with a count of 3 is a triangle
  cgal_wm::read_triangle_mesh(write("binary-ok.ply", "ply\nformat binary_little_endian 1.0\n" + ply_head.substr(21) +
                                                         "property list uint int vertex_indices\nend_header\n" +
                                                         le_vertices + std::string("\3\0\0\0", 4) +
                                                         std::string("\0\0\0\0\1\0\0\0\2\0\0\0", 12)),
                              m);
  CHECK(m.number_of_faces() == 1);
}

// The vertices (in order) and the faces (in order, each as the vertex indices of its
// boundary, rotated to start at the smallest) of a mesh.
template <typename TM>
std::pair<std::vector<Point>, std::vector<std::array<std::size_t, 3>>> mesh_lists(const TM& tm)
{
  std::map<typename boost::graph_traits<TM>::vertex_descriptor, std::size_t> index;
  std::vector<Point> points;
  for (auto v : vertices(tm)) {
    index.emplace(v, points.size());
    const auto& p = get(CGAL::vertex_point, tm, v);
    points.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<std::array<std::size_t, 3>> faces_out;
  for (auto f : faces(tm)) {
    std::array<std::size_t, 3> t{};
    std::size_t k = 0;
    for (auto v : CGAL::vertices_around_face(halfedge(f, tm), tm)) t[k++ % 3] = index.at(v);
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    faces_out.push_back(t);
  }
  return {points, faces_out};
}

TEMPLATE_TEST_CASE("read_triangle_mesh builds what CGAL's reader builds, on Surface_mesh and Polyhedron_3",
                   "[io]", test::Mesh, test::Polyhedron)
{
  const Scratch_dir dir;
  for (const auto& name : test::all_meshes()) {
    INFO(name);
    const std::string path = std::string(CGAL_WM_TEST_DATA_DIR) + "/" + name + ".off";
    TestType ours, cgal;
    cgal_wm::read_triangle_mesh(path, ours);
    REQUIRE(CGAL::IO::read_polygon_mesh(path, cgal));
    CHECK(mesh_lists(ours) == mesh_lists(cgal));
    if (name != "head") continue;
    // and in every other format the writer knows
    for (const char* ext : {".ply", ".obj", ".stl", ".ts"}) {
      INFO(ext);
      const std::string copy = dir / (name + ext);
      cgal_wm::write_mesh_atomically(copy, ours);
      TestType a, b;
      cgal_wm::read_triangle_mesh(copy, a);
      REQUIRE(CGAL::IO::read_polygon_mesh(copy, b));
      CHECK(mesh_lists(a) == mesh_lists(b));
      CHECK(num_faces(a) == num_faces(ours));
    }
  }
}

TEST_CASE("input checks accept the test meshes and refuse degenerate geometry", "[io][check]")
{
  for (const auto& name : test::all_meshes()) {
    INFO(name);
    CHECK_NOTHROW(cgal_wm::internal::check_input_mesh(test::load(name)));
  }
  const Mesh head = test::load("head");
  auto refused = [](const Mesh& m, const char* why) {
    CHECK_THROWS_WITH(cgal_wm::internal::check_input_mesh(m), Catch::Contains(why));
  };
  Mesh m = head;
  scale(m, 1e100);
  refused(m, "beyond 1e30");
  m = head;
  scale(m, 1e-100);
  refused(m, "no extent");
  m = head;
  scale(m, 1e20); // large but representable: accepted
  CHECK_NOTHROW(cgal_wm::internal::check_input_mesh(m));
  m = head;
  m.point(*m.vertices().begin()) = Point(std::numeric_limits<double>::quiet_NaN(), 0., 0.);
  refused(m, "non-finite");
  m = head;
  m.point(*m.vertices().begin()) = Point(std::numeric_limits<double>::infinity(), 0., 0.);
  refused(m, "non-finite");
  m = head;
  for (auto v : m.vertices()) m.point(v) = Point(1., 2., 3.);
  refused(m, "no extent");
  m = head;
  int k = 0;
  for (auto v : m.vertices()) m.point(v) = Point(k, 2. * k, 3. * k), ++k;
  refused(m, "zero-area faces");
  m = head;
  const auto h = *m.halfedges().begin();
  m.point(m.target(h)) = m.point(m.source(h));
  refused(m, "zero-length edge");
  // A vertex where a closed umbrella meets two faces hanging from it: its circulation sees
  // the closed umbrella alone, with no border gap. An octahedron whose apex carries two more
  // triangles, those added first (as a file may list them; the pyramid's collapses looped
  // for ever on such a mesh).
  Mesh pinched;
  std::vector<Mesh::Vertex_index> o;
  for (const Point& p : {Point(0, 0, 1), Point(1, 0, 0), Point(0, 1, 0), Point(-1, 0, 0), Point(0, -1, 0),
                         Point(0, 0, -1), Point(0.5, 0.5, 2), Point(-0.5, 0.5, 2), Point(0.5, -0.5, 2),
                         Point(-0.5, -0.5, 2)})
    o.push_back(pinched.add_vertex(p));
  REQUIRE(pinched.add_face(o[0], o[6], o[7]) != Mesh::null_face());
  REQUIRE(pinched.add_face(o[0], o[8], o[9]) != Mesh::null_face());
  for (int i = 0; i < 4; ++i) {
    REQUIRE(pinched.add_face(o[0], o[1 + i], o[1 + (i + 1) % 4]) != Mesh::null_face());
    REQUIRE(pinched.add_face(o[5], o[1 + (i + 1) % 4], o[1 + i]) != Mesh::null_face());
  }
  REQUIRE_FALSE(CGAL::is_valid_polygon_mesh(pinched));
  refused(pinched, "1 non-manifold vertices");
}
