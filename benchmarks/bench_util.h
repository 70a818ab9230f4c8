// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Timing helpers shared by the benchmark programs.
#ifndef CGAL_WM_BENCH_UTIL_H
#define CGAL_WM_BENCH_UTIL_H

#include <algorithm>
#include <chrono>
#include <iostream>
#include <string>
#include <vector>

namespace bench {

inline double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Median of the runs: this machine is shared and noisy, single timings are not reported.
inline double median(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0. : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

// A positive integer, or false: std::stoul alone would accept "-3" and "12abc".
inline bool parse_positive(const std::string& s, std::size_t& out)
{
  if (s.empty() || s.size() > 9 || !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  out = std::stoul(s);
  return out > 0;
}

// The last branch of every benchmark's argument loop: an unknown option is an error (false,
// after saying so), anything else a positional argument.
inline bool take_positional(const char* program, const std::string& a, const char* usage,
                            std::vector<std::string>& positional)
{
  if (!a.empty() && a[0] == '-') {
    std::cerr << program << ": unknown or incomplete option '" << a << "'\n" << usage;
    return false;
  }
  positional.push_back(a);
  return true;
}

// Every benchmark takes exactly one mesh; false (after printing the usage) otherwise.
inline bool exactly_one(const std::vector<std::string>& positional, const char* usage)
{
  if (positional.size() == 1) return true;
  std::cerr << usage;
  return false;
}

} // namespace bench

#endif
