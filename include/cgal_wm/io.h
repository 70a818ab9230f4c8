// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_IO_H
#define CGAL_WM_IO_H

/// \file io.h
/// Mesh input and output with clear errors: reading turns CGAL's silent `false` (and its
/// messages on `std::cerr`) into an exception that names the file, and writing is atomic: a
/// set of files (a marked mesh and its record) is written completely or not at all.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/file_io.h>
#include <cgal_wm/internal/mesh_file_checks.h>

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/boost/graph/helpers.h>

#include <charconv>
#include <functional>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_io Input and output
/// `Io_error` (exceptions.h) reports a file that cannot be read or written.

/// \ingroup cgal_wm_io
/// One file of an output set for `write_files_atomically()`: its path and the function that
/// writes its content to a stream (it may throw, or set the stream's failbit, to fail).
struct Output_file {
  std::string path;                        ///< where the file goes
  std::function<void(std::ostream&)> write; ///< writes the content
};

/// \ingroup cgal_wm_io
/// Writes every file of `files` or none. Each content goes to a temporary file created with
/// `mkstemp()` in its target's directory (named `.cgal_wm-XXXXXX`, so that any legal target
/// name works and concurrent runs never share one), is flushed to disk with `fsync()`, and only
/// when all are complete are they renamed into place, in the order given. On any failure the
/// temporary files are removed, and so are targets already renamed by this call; files that
/// existed before are then gone only if they were replaced. The renames run with SIGINT,
/// SIGTERM, SIGHUP and SIGQUIT blocked, so that with `remove_temporary_files_on_signals()`
/// such a signal leaves every target or none in place, and no temporary file. A process
/// killed with SIGKILL (or a crash, or a power cut) can still leave a `.cgal_wm-XXXXXX` file,
/// or the first targets renamed and the last not.
/// \pre the targets are distinct files
/// \throws Io_error naming the file and the system's reason (missing directory, permission,
///   full disk, ...).
inline void write_files_atomically(const std::vector<Output_file>& files)
{
  internal::Temporary_files tmp;
  for (const auto& f : files) {
    std::ostringstream os;
    os.imbue(std::locale::classic());
    try {
      f.write(os);
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw Io_error("cgal_wm: cannot write '" + f.path + "': " + e.what());
    }
    if (!os) throw Io_error("cgal_wm: cannot write '" + f.path + "'");
    tmp.create(f.path, os.str());
  }
  tmp.commit();
}

/// \ingroup cgal_wm_io
/// Checks, before any work is done, that `write_files_atomically()` could create a file at
/// `path` now: a file name (not a directory) in an existing directory where this process can
/// create files, found by creating and removing an empty temporary file there (so that
/// permissions, read-only file systems and full inode tables are seen as the writer will see
/// them). With `mesh`, the extension must also be one `write_mesh()` knows. Nothing is left
/// behind, and an existing file at `path` is not touched.
/// \throws Io_error naming the file and the reason.
inline void check_output_path(const std::string& path, bool mesh = false)
{
  if (mesh) {
    if (!internal::is_mesh_extension(internal::file_extension(path)))
      throw Io_error("cgal_wm: cannot write a mesh as '" + path + "' (" + internal::mesh_extension_hint + ")");
  }
  internal::Temporary_files probe;
  probe.create(path, std::string());
}

/// \ingroup cgal_wm_io
/// Makes SIGINT, SIGTERM, SIGHUP and SIGQUIT remove the temporary files of the
/// `write_files_atomically()` calls under way, after which the signal ends the process as it
/// would have without it (same exit status, core dump for SIGQUIT). Only the signals whose
/// disposition is the default one are taken: an ignored signal stays ignored (`nohup`, a
/// background job of a shell) and a handler installed before is kept; such a handler can call
/// `remove_temporary_files()`. Meant to be called once, early in `main()`; calling it again
/// changes nothing.
inline void remove_temporary_files_on_signals() { internal::install_temporary_removal(); }

/// \ingroup cgal_wm_io
/// Removes the temporary files of the `write_files_atomically()` calls under way, leaving the
/// calls to fail later. Async-signal-safe: for a program's own signal handler, before it ends
/// the process.
inline void remove_temporary_files() noexcept { internal::unlink_registered_temporaries(); }

namespace internal {

// OFF text of `tm` (its internal point map): the vertices in iteration order, each coordinate
// in the shortest form that reads back as the same double (std::to_chars), then the faces. The
// same file CGAL::IO::write_OFF() writes at 17 digits, read back to the same doubles, in a
// tenth of the time: iostream formatting of 17 digits dominated a fingerprint run's copies.
template <typename TriangleMesh>
void write_off_text(std::ostream& os, const TriangleMesh& tm)
{
  const auto vpm = get(CGAL::vertex_point, tm);
  auto index = get(CGAL::dynamic_vertex_property_t<std::size_t>(), tm);
  std::size_t n = 0;
  for (auto v : vertices(tm)) put(index, v, n++);
  const auto fs = faces(tm);
  std::string out = "OFF\n" + std::to_string(n) + ' ' + std::to_string(std::distance(fs.first, fs.second)) + " 0\n";
  char field[64];
  const auto append = [&](auto value, char separator) {
    const auto r = std::to_chars(field, field + sizeof field - 1, value);
    *r.ptr = separator;
    out.append(field, r.ptr + 1);
  };
  const auto flush = [&](bool always) {
    if (always || out.size() > (std::size_t(1) << 16)) {
      os.write(out.data(), std::streamsize(out.size()));
      out.clear();
    }
  };
  for (auto v : vertices(tm)) {
    const auto& p = get(vpm, v);
    append(CGAL::to_double(p.x()), ' ');
    append(CGAL::to_double(p.y()), ' ');
    append(CGAL::to_double(p.z()), '\n');
    flush(false);
  }
  std::vector<std::size_t> ids;
  for (auto f : faces(tm)) {
    ids.clear();
    for (auto v : CGAL::vertices_around_face(halfedge(f, tm), tm)) ids.push_back(get(index, v));
    append(ids.size(), ids.empty() ? '\n' : ' ');
    for (std::size_t k = 0; k < ids.size(); ++k) append(ids[k], k + 1 == ids.size() ? '\n' : ' ');
    flush(false);
  }
  flush(true);
}

} // namespace internal

/// \ingroup cgal_wm_io
/// Writes `tm` to `os` in the format of the file extension `ext` (`.off`, `.obj`, `.ply`,
/// `.stl`, `.ts`; PLY and STL binary) with 17 significant digits (OFF: the shortest digits
/// that read back as the same doubles).
/// \throws Io_error for another extension, or if CGAL's writer fails.
template <typename TriangleMesh>
void write_mesh(std::ostream& os, const std::string& ext, const TriangleMesh& tm)
{
  const auto np = CGAL::parameters::stream_precision(17);
  const std::string e = internal::lower_case(ext);
  const internal::Silence_cerr quiet;
  bool ok = false;
  if (e == ".off") {
    internal::write_off_text(os, tm);
    ok = bool(os);
  } else if (e == ".obj") {
    ok = CGAL::IO::write_OBJ(os, tm, np);
  } else if (e == ".ply") {
    CGAL::IO::set_mode(os, CGAL::IO::BINARY);
    ok = CGAL::IO::write_PLY(os, tm, std::string(), np);
  } else if (e == ".stl") {
    CGAL::IO::set_mode(os, CGAL::IO::BINARY);
    ok = CGAL::IO::write_STL(os, tm, np);
  } else if (e == ".ts") {
    ok = CGAL::IO::write_GOCAD(os, tm, np);
  } else {
    throw Io_error("cgal_wm: cannot write a mesh as '" + ext + "' (" + internal::mesh_extension_hint + ")");
  }
  if (!ok) throw Io_error("cgal_wm: the " + e + " writer failed (" + quiet.first_line() + ")");
}

/// \ingroup cgal_wm_io
/// Writes `tm` to `path` (format by extension, see `write_mesh()`) atomically, see
/// `write_files_atomically()`: a failed write leaves any previous file at `path` untouched.
/// \throws Io_error on failure.
template <typename TriangleMesh>
void write_mesh_atomically(const std::string& path, const TriangleMesh& tm)
{
  const std::string ext = internal::file_extension(path);
  write_files_atomically({{path, [&](std::ostream& os) { write_mesh(os, ext, tm); }}});
}

/// \ingroup cgal_wm_io
/// Writes the polygon soup `points`, `polygons` (ranges of point indices) to `os` in the format
/// of the file extension `ext`, as `write_mesh()` does for a mesh.
/// \throws Io_error for another extension, or if CGAL's writer fails.
template <typename PointRange, typename PolygonRange>
void write_polygon_soup(std::ostream& os, const std::string& ext, const PointRange& points, const PolygonRange& polygons)
{
  const auto np = CGAL::parameters::stream_precision(17);
  const std::string e = internal::lower_case(ext);
  const internal::Silence_cerr quiet;
  bool ok = false;
  if (e == ".off") {
    ok = CGAL::IO::write_OFF(os, points, polygons, np);
  } else if (e == ".obj") {
    ok = CGAL::IO::write_OBJ(os, points, polygons, np);
  } else if (e == ".ply") {
    CGAL::IO::set_mode(os, CGAL::IO::BINARY);
    ok = CGAL::IO::write_PLY(os, points, polygons, np);
  } else if (e == ".stl") {
    CGAL::IO::set_mode(os, CGAL::IO::BINARY);
    ok = CGAL::IO::write_STL(os, points, polygons, np);
  } else if (e == ".ts") {
    ok = CGAL::IO::write_GOCAD(os, points, polygons, np);
  } else {
    throw Io_error("cgal_wm: cannot write a polygon soup as '" + ext + "' (" + internal::mesh_extension_hint + ")");
  }
  if (!ok) throw Io_error("cgal_wm: the " + e + " writer failed (" + quiet.first_line() + ")");
}

/// \ingroup cgal_wm_io
/// Writes a polygon soup to `path` (format by extension, see `write_polygon_soup()`)
/// atomically, see `write_files_atomically()`.
/// \throws Io_error on failure.
template <typename PointRange, typename PolygonRange>
void write_polygon_soup_atomically(const std::string& path, const PointRange& points, const PolygonRange& polygons)
{
  const std::string ext = internal::file_extension(path);
  write_files_atomically({{path, [&](std::ostream& os) { write_polygon_soup(os, ext, points, polygons); }}});
}

/// \ingroup cgal_wm_io
/// Writes `text` to `path` atomically, see `write_files_atomically()`.
/// \throws Io_error on failure.
inline void write_text_atomically(const std::string& path, const std::string& text)
{
  write_files_atomically({{path, [&](std::ostream& os) { os << text; }}});
}

/// \ingroup cgal_wm_io
/// Reads a polygon soup from `path` with CGAL's reader for its extension (.off, .obj, .ply,
/// .stl, .ts), after checking what the file announces as `read_triangle_mesh()` does: OFF and
/// PLY element counts, OFF face sizes and PLY list lengths against the file's size, GOCAD
/// vertex numbers against 2^30. Face indices are not checked against the points (a repair may
/// want to drop such faces). CGAL's messages do not reach `std::cerr`.
/// \tparam PointRange a random-access container of points CGAL's readers can fill
///   (`std::vector` of a kernel's `Point_3`).
/// \throws Io_error if the path is missing, a directory or unreadable, or has another
///   extension; Invalid_mesh_error if a size it announces is beyond the file, or if CGAL's
///   reader refuses it.
template <typename PointRange>
void read_checked_polygon_soup(const std::string& path, PointRange& points,
                               std::vector<std::vector<std::size_t>>& polygons)
{
  internal::check_readable_mesh_file(path);
  points.clear();
  polygons.clear();
  std::vector<internal::Bounded_polygon> read;
  bool ok = false;
  {
    const internal::Silence_cerr quiet;
    try {
      // no face can have more indices than the file has bytes
      const internal::Polygon_size_limit limit(std::size_t(std::filesystem::file_size(path)) + 1);
      ok = CGAL::IO::read_polygon_soup(path, points, read);
    } catch (const Error&) {
      throw;
    } catch (const internal::Oversized_face& f) {
      throw Invalid_mesh_error("cgal_wm: '" + path + "' has a face of " + std::to_string(f.size) +
                               " vertices, more than the file can hold");
    } catch (const std::bad_alloc&) {
      throw Invalid_mesh_error("cgal_wm: '" + path + "' is too large to read");
    } catch (const std::exception& e) {
      throw Invalid_mesh_error("cgal_wm: '" + path + "' could not be read: " + e.what());
    }
  }
  if (!ok) throw Invalid_mesh_error("cgal_wm: '" + path + "' could not be read as a polygon soup (malformed file)");
  polygons.reserve(read.size());
  for (auto& p : read) polygons.push_back(std::move(static_cast<std::vector<std::size_t>&>(p)));
}

namespace internal {

// Builds `tm` from a soup read by read_checked_polygon_soup() the way CGAL's mesh readers build
// a mesh (the vertices in order, then each face with Euler::add_face()). Invalid_mesh_error,
// naming `path`, when the soup is not a valid triangle mesh; `tm` is then left empty.
template <typename PointRange, typename TriangleMesh>
void triangle_mesh_from_checked_soup(const std::string& path, const PointRange& points,
                                     const std::vector<std::vector<std::size_t>>& polygons, TriangleMesh& tm)
{
  using vertex_descriptor = typename boost::graph_traits<TriangleMesh>::vertex_descriptor;
  using Point = typename boost::property_traits<
      typename boost::property_map<TriangleMesh, CGAL::vertex_point_t>::type>::value_type;
  clear(tm);
  // CGAL's mesh builders index their vertex array with the faces' indices unchecked
  for (const auto& polygon : polygons)
    for (std::size_t i : polygon)
      if (i >= points.size())
        throw Invalid_mesh_error("cgal_wm: '" + path + "' has a face with vertex index " + std::to_string(i) +
                                 " but only " + std::to_string(points.size()) + " vertices");
  auto vpm = get(CGAL::vertex_point, tm);
  std::vector<vertex_descriptor> vertex(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    vertex[i] = add_vertex(tm);
    put(vpm, vertex[i], Point(points[i].x(), points[i].y(), points[i].z()));
  }
  std::vector<vertex_descriptor> face;
  for (const auto& polygon : polygons) {
    face.clear();
    for (std::size_t i : polygon) face.push_back(vertex[i]);
    if (face.size() < 3 || CGAL::Euler::add_face(face, tm) == boost::graph_traits<TriangleMesh>::null_face()) {
      clear(tm);
      throw Invalid_mesh_error("cgal_wm: '" + path +
                               "' could not be read as a polygon mesh (a non-manifold surface, or a degenerate face)");
    }
  }
  if (!CGAL::is_valid_polygon_mesh(tm)) {
    clear(tm);
    throw Invalid_mesh_error("cgal_wm: '" + path + "' could not be read as a polygon mesh (a non-manifold surface)");
  }
  if (faces(tm).first == faces(tm).second) {
    clear(tm);
    throw Invalid_mesh_error("cgal_wm: '" + path + "' holds no faces");
  }
  if (!CGAL::is_triangle_mesh(tm)) {
    clear(tm);
    throw Invalid_mesh_error("cgal_wm: '" + path + "' has non-triangular faces; triangulate it first");
  }
}

} // namespace internal

/// \ingroup cgal_wm_io
/// Reads a triangle mesh from `path`; the format follows the extension (.off, .obj, .ply,
/// .stl, .ts), as in `CGAL::IO::read_polygon_mesh()`: the file is read as a polygon soup by
/// CGAL's reader for the format, and the mesh is built from the soup the way CGAL's mesh readers
/// build it (the vertices in file order, then each face with `CGAL::Euler::add_face()`). What
/// the file announces is checked before CGAL allocates or loops for it: OFF and PLY element
/// counts, OFF face sizes and PLY list lengths against the file's size, GOCAD vertex numbers
/// against 2^30; face indices are checked against the vertices read.
/// \tparam TriangleMesh a model of `MutableFaceGraph` whose vertex points can be built from
///   three `double`s.
/// \throws Io_error if the path is missing, a directory or unreadable, and Invalid_mesh_error
///   if it holds no triangle mesh (malformed, empty, non-manifold, or with non-triangular faces).
template <typename TriangleMesh>
void read_triangle_mesh(const std::string& path, TriangleMesh& tm)
{
  std::vector<CGAL::Simple_cartesian<double>::Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  read_checked_polygon_soup(path, points, polygons);
  internal::triangle_mesh_from_checked_soup(path, points, polygons, tm);
}

} // namespace cgal_wm

#endif // CGAL_WM_IO_H
