// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// Timing, command-line and error-handling helpers shared by the benchmark programs.
#ifndef CGAL_WM_BENCH_UTIL_H
#define CGAL_WM_BENCH_UTIL_H

#include <cgal_wm/exceptions.h>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

namespace bench {

inline double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The process's resident memory now, in MiB (Linux: /proc/self/statm; 0 where it cannot be read).
inline double resident_memory_mb()
{
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0.;
  unsigned long size = 0, resident = 0;
  const bool ok = std::fscanf(f, "%lu %lu", &size, &resident) == 2;
  std::fclose(f);
  const long page = sysconf(_SC_PAGESIZE);
  return ok && page > 0 ? double(resident) * double(page) / (1024. * 1024.) : 0.;
}

// The process's peak resident memory so far, in MiB.
inline double peak_memory_mb()
{
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.; // ru_maxrss is in KiB on Linux
}

// Median of the runs: this machine is shared and noisy, single timings are not reported.
inline double median(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0. : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

// The matched-filter bound on the z-score of a suspect in the original's connectivity and
// vertex order: |D| / sigma, with D = marked - original the mark's displacement field and
// sigma^2 = |suspect - marked|^2 / (3 n) the per-coordinate mean square of the attack's change
// taken as white noise, both over the n vertices not flagged in `missing` (empty: none) whose
// suspect position is finite. NaN when the attack left no change (below 1e-12 of `diagonal`).
template <typename Point>
double matched_filter_bound(const std::vector<Point>& original, const std::vector<Point>& marked,
                            const std::vector<Point>& suspect, const std::vector<char>& missing, double diagonal)
{
  double mark = 0., residual = 0.;
  std::size_t n = 0;
  for (std::size_t i = 0; i < original.size(); ++i) {
    if (!missing.empty() && missing[i]) continue;
    const double r2 = (suspect[i] - marked[i]).squared_length();
    if (!std::isfinite(r2)) continue;
    mark += (marked[i] - original[i]).squared_length();
    residual += r2;
    ++n;
  }
  if (n == 0 || residual <= 1e-24 * diagonal * diagonal * double(n)) return std::nan("");
  return std::sqrt(mark * 3. * double(n) / residual);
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

// The options of a benchmark, each `--name VALUE`, and its positional arguments (the mesh, and
// for some an optional second one). Every value is checked when it is read; the help text is
// the usage line followed by each option's line.
class Command_line {
public:
  Command_line(const char* program, const char* usage_line) : program_(program), usage_(usage_line) {}

  // An integer in [lo, hi].
  Command_line& integer(const char* name, std::size_t& target, std::size_t lo, std::size_t hi, const char* help)
  {
    const std::string need = lo == 1 && hi >= 999999999 ? "a positive integer"
                                                         : "an integer from " + std::to_string(lo) + " to " +
                                                               std::to_string(hi);
    return add(name, help, need, [&target, lo, hi](const std::string& v) {
      std::size_t x = 0;
      if (v == "0") x = 0;
      else if (!parse_positive(v, x)) return false;
      if (x < lo || x > hi) return false;
      target = x;
      return true;
    });
  }
  // A number in (lo, hi].
  Command_line& real(const char* name, double& target, double lo, double hi, const char* need, const char* help)
  {
    return add(name, help, need, [&target, lo, hi](const std::string& v) {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(x > lo && x <= hi)) return false;
      target = x;
      return true;
    });
  }
  // An option without a value: `target` becomes true when it is given.
  Command_line& flag(const char* name, bool& target, const char* help)
  {
    options_.push_back({name, help, "", nullptr, &target});
    return *this;
  }
  // A non-empty text.
  Command_line& text(const char* name, std::string& target, const char* help)
  {
    return add(name, help, "a non-empty value", [&target](const std::string& v) {
      if (v.empty()) return false;
      target = v;
      return true;
    });
  }

  // Reads argv; -1 to go on, otherwise the exit status: 0 after --help, 2 after an error
  // (said on stderr), including a count of positional arguments outside [1, max_positional].
  int parse(int argc, char** argv, std::size_t max_positional = 1)
  {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help" || a == "-h") {
        std::cout << usage_;
        for (const auto& o : options_) std::cout << o.help;
        return 0;
      }
      const auto it = std::find_if(options_.begin(), options_.end(), [&](const Option& o) { return o.name == a; });
      if (it != options_.end() && it->flag) {
        *it->flag = true;
      } else if (it != options_.end() && i + 1 < argc) {
        const std::string v = argv[++i];
        if (!it->read(v)) {
          std::cerr << program_ << ": " << a << " needs " << it->need << ", got '" << v << "'\n";
          return 2;
        }
      } else if (!take_positional(program_, a, usage_, positional)) {
        return 2;
      }
    }
    if (positional.empty() || positional.size() > max_positional) {
      std::cerr << usage_;
      return 2;
    }
    return -1;
  }

  // Parses argv and runs `body(positional arguments)` as run() does: the exit status.
  int run(int argc, char** argv, const std::function<void(const std::vector<std::string>&)>& body,
          std::size_t max_positional = 1);

  std::vector<std::string> positional;

private:
  struct Option {
    std::string name, help, need;
    std::function<bool(const std::string&)> read; // for an option with a value
    bool* flag = nullptr;                         // for an option without one
  };
  Command_line& add(const char* name, const char* help, std::string need, std::function<bool(const std::string&)> read)
  {
    options_.push_back({name, help, std::move(need), std::move(read)});
    return *this;
  }
  const char* program_;
  const char* usage_;
  std::vector<Option> options_;
};

// Runs the body of a benchmark; a library error is reported on stderr with exit status 2.
inline int run(const char* program, const std::function<void()>& body)
{
  try {
    body();
  } catch (const cgal_wm::Error& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 2;
  }
  return 0;
}

inline int Command_line::run(int argc, char** argv, const std::function<void(const std::vector<std::string>&)>& body,
                             std::size_t max_positional)
{
  const int status = parse(argc, argv, max_positional);
  return status >= 0 ? status : bench::run(program_, [&] { body(positional); });
}

} // namespace bench

#endif
