// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_IO_H
#define CGAL_WM_IO_H

/// \file io.h
/// Mesh input and output with clear errors: reading turns CGAL's silent `false` into an
/// exception that names the file, and writing never leaves a half-written file behind.

#include <cgal_wm/exceptions.h>

#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/boost/graph/helpers.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

namespace cgal_wm {

/// \defgroup cgal_wm_io Input and output

/// \ingroup cgal_wm_io
/// A file could not be read or written. The message names the file and the reason.
class Io_error : public Error {
public:
  explicit Io_error(const std::string& what) : Error(what) {}
};

/// \ingroup cgal_wm_io
/// Reads a triangle mesh from `path`; the format follows the extension (.off, .obj, .ply,
/// .stl, .ts), as in `CGAL::IO::read_polygon_mesh()`.
/// \throws Io_error if the file is missing or unreadable, and Invalid_mesh_error if it holds no
///   triangle mesh (empty, non-manifold, or with non-triangular faces).
template <typename TriangleMesh>
void read_triangle_mesh(const std::string& path, TriangleMesh& tm)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Io_error("cgal_wm: cannot read '" + path + "': no such file");
  clear(tm);
  if (!CGAL::IO::read_polygon_mesh(path, tm))
    throw Invalid_mesh_error("cgal_wm: '" + path +
                             "' could not be read as a polygon mesh (unknown extension, malformed "
                             "file, or a non-manifold surface)");
  if (faces(tm).first == faces(tm).second) throw Invalid_mesh_error("cgal_wm: '" + path + "' holds no faces");
  if (!CGAL::is_triangle_mesh(tm))
    throw Invalid_mesh_error("cgal_wm: '" + path + "' has non-triangular faces; triangulate it first");
}

/// \ingroup cgal_wm_io
/// Writes `tm` to `path` (format by extension) with 17 significant digits, through a temporary
/// file in the same directory that is renamed into place only once complete: a failed write
/// leaves any previous file at `path` untouched.
/// \throws Io_error on failure.
template <typename TriangleMesh>
void write_mesh_atomically(const std::string& path, const TriangleMesh& tm)
{
  namespace fs = std::filesystem;
  const fs::path target(path);
  const std::string ext = target.extension().string();
  fs::path tmp = target;
  tmp.replace_filename("." + target.filename().string() + ".tmp" + ext);
  if (!CGAL::IO::write_polygon_mesh(tmp.string(), tm, CGAL::parameters::stream_precision(17))) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Io_error("cgal_wm: cannot write '" + path + "' (unknown extension or unwritable directory)");
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Io_error("cgal_wm: cannot move the output into place at '" + path + "'");
  }
}

} // namespace cgal_wm

#endif // CGAL_WM_IO_H
