// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_EXCEPTIONS_H
#define CGAL_WM_EXCEPTIONS_H

/// \file exceptions.h
/// The exception types thrown by cgal_wm for errors that a caller can cause with its input.
/// Programming errors (a broken precondition on an argument that the caller controls directly,
/// e.g. a vertex of another mesh) are checked with `CGAL_precondition` instead.

#include <stdexcept>
#include <string>

namespace cgal_wm {

/// \defgroup cgal_wm_errors Errors
/// Every exception thrown by cgal_wm derives from `cgal_wm::Error`, itself a
/// `std::runtime_error`, so `catch (const cgal_wm::Error&)` catches all of them.

/// \ingroup cgal_wm_errors
/// Base class of all cgal_wm exceptions.
class Error : public std::runtime_error {
public:
  /// An error with the message `what`.
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// \ingroup cgal_wm_errors
/// The input mesh cannot be processed: it is empty, has non-triangular faces, is not
/// manifold, has zero-length edges, or is too small for the requested operation.
/// The message names the problem and, where there is one, the repair.
class Invalid_mesh_error : public Error {
public:
  /// An error with the message `what`.
  explicit Invalid_mesh_error(const std::string& what) : Error(what) {}
};

/// \ingroup cgal_wm_errors
/// Data handed to an algorithm does not match the object it is applied to: for example a
/// position array whose size is not the pyramid's vertex count, or a mesh whose connectivity
/// differs from the one a pyramid was built on.
class Mismatch_error : public Error {
public:
  /// An error with the message `what`.
  explicit Mismatch_error(const std::string& what) : Error(what) {}
};

/// \ingroup cgal_wm_errors
/// A file could not be read or written. The message names the file and the reason.
class Io_error : public Error {
public:
  /// An error with the message `what`.
  explicit Io_error(const std::string& what) : Error(what) {}
};

} // namespace cgal_wm

#endif // CGAL_WM_EXCEPTIONS_H
