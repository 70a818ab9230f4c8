// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_ARRAY3_H
#define CGAL_WM_INTERNAL_ARRAY3_H

// Points and vectors as plain `std::array<double, 3>`: the arithmetic of the relaxation
// weights, the collapse filter and the pyramid operators, independent of the kernel.

#include <CGAL/number_utils.h>

#include <array>
#include <cmath>

namespace cgal_wm {
namespace internal {

template <typename Point>
inline std::array<double, 3> to_array(const Point& p)
{
  return {{CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())}};
}

inline double dot(const std::array<double, 3>& a, const std::array<double, 3>& b)
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

inline std::array<double, 3> sub(const std::array<double, 3>& a, const std::array<double, 3>& b)
{
  return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}};
}

inline double norm(const std::array<double, 3>& a) { return std::sqrt(dot(a, a)); }

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_ARRAY3_H
