// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_PARSE_NUMBER_H
#define CGAL_WM_INTERNAL_PARSE_NUMBER_H

// Strict conversion of text to numbers, shared by the record reader and the command: the whole
// text must be the number (no sign on unsigned values, no leading blanks, no trailing junk),
// reals must be finite. Returns false instead of throwing so that callers name the field.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <system_error>

namespace cgal_wm {
namespace internal {

// A decimal (or, with base 16, hexadecimal) unsigned integer not above `max`.
inline bool parse_unsigned(const std::string& text, std::uint64_t& out, std::uint64_t max = UINT64_MAX,
                           int base = 10)
{
  if (text.empty() || text[0] == '+' || text[0] == '-') return false;
  std::uint64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v, base);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || v > max) return false;
  out = v;
  return true;
}

// A finite real number in the C locale's notation (e.g. 0.08, 1e-06, -3.5).
inline bool parse_real(const std::string& text, double& out)
{
  if (text.empty() || text[0] == '+') return false;
  double v = 0.;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_PARSE_NUMBER_H
