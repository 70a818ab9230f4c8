// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_PARALLEL_H
#define CGAL_WM_INTERNAL_PARALLEL_H

// A deterministic parallel loop for the stages whose items are independent (the partner
// searches of registration, for one): the result does not depend on the number of threads
// because every item writes only its own output and the caller combines them in order.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace cgal_wm {
namespace internal {

// Calls body(i) for every i in [0, n) on up to `threads` threads, the calling one included,
// each taking one contiguous block of indices. body(i) must write only what belongs to i.
// With threads <= 1, or a thread that cannot be started, the blocks run on the calling
// thread. The first exception a block throws (in block order) is rethrown once all blocks
// have ended.
template <typename Body>
void parallel_for(std::size_t n, unsigned threads, const Body& body)
{
  const std::size_t t = std::min<std::size_t>(std::max(threads, 1u), n);
  if (t <= 1) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  std::vector<std::exception_ptr> errors(t);
  auto block = [&](std::size_t k) {
    try {
      for (std::size_t i = n * k / t; i < n * (k + 1) / t; ++i) body(i);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(t - 1);
  std::size_t started = 1;
  try {
    for (; started < t; ++started) pool.emplace_back(block, started);
  } catch (...) {
    // no more threads: the blocks not started run here
  }
  for (std::size_t k = started; k < t; ++k) block(k);
  block(0);
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// Calls task(i) for every i in [0, n) on up to `threads` threads, the calling one included,
// each thread taking the next task not yet taken: for tasks of unequal cost, given longest
// first. task(i) must write only what belongs to i (it may use an atomic of the caller's to
// learn that it is the last of a group). With threads <= 1, or no thread to be had, the
// tasks run in order on the calling thread. The first exception (in task order) is rethrown
// once every task has ended.
template <typename Task>
void parallel_tasks(std::size_t n, unsigned threads, const Task& task)
{
  const std::size_t t = std::min<std::size_t>(std::max(threads, 1u), n);
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next(0);
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1, std::memory_order_relaxed)) < n;) {
      try {
        task(i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  if (t > 1) {
    pool.reserve(t - 1);
    try {
      for (std::size_t k = 1; k < t; ++k) pool.emplace_back(work);
    } catch (...) {
      // fewer threads: the tasks are shared among those started
    }
  }
  work();
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_PARALLEL_H
