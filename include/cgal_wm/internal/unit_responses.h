// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_UNIT_RESPONSES_H
#define CGAL_WM_INTERNAL_UNIT_RESPONSES_H

// The responses of a pyramid to unit coarse offsets (docs/algorithm.md §4): for each vertex
// of a level, the fine signal that zero-detail synthesis makes of a unit value there
// (`subdivide_channels`), and what replaying that signal down to the level gives
// (`replay_channels`). The embedder's closed loop (Level_response) and the informed
// detector's reference (Informed_reference) both start from them.

#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/internal/parallel.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace cgal_wm {
namespace internal {

// Computes the unit responses of `vertices` (present on `level` of `pyramid`) in blocks of
// B channels, one channel per vertex, on up to `threads` threads; the blocks hold at most
// `max_values` doubles together. For the block of vertices [j0, j0 + B), `fine(j0, B, values)`
// is called after the synthesis and `replayed(j0, B, values)` after the replay, `values`
// holding B doubles per fine vertex (vertex-major: fine vertex i, channel b at i * B + b).
// Every channel is computed alone, so the values do not depend on the blocks or threads;
// the callbacks of different blocks may run at the same time and must write only what
// belongs to their vertices.
template <typename Pyramid, typename Fine, typename Replayed>
void unit_responses(const Pyramid& pyramid, std::size_t level, const std::vector<Index>& vertices, unsigned threads,
                    std::size_t max_values, const Fine& fine, const Replayed& replayed)
{
  const std::size_t N = std::max<std::size_t>(1, pyramid.fine_vertex_count()), M = vertices.size();
  threads = std::max(1u, threads);
  const std::size_t per_thread = (M + threads - 1) / threads;
  const std::size_t block = std::max<std::size_t>(1, std::min<std::size_t>(per_thread, max_values / (N * threads)));
  parallel_for((M + block - 1) / block, threads, [&](std::size_t k) {
    const std::size_t j0 = k * block, B = std::min(block, M - j0);
    std::vector<double> values(pyramid.fine_vertex_count() * B, 0.);
    for (std::size_t b = 0; b < B; ++b) values[std::size_t(vertices[j0 + b]) * B + b] = 1.;
    pyramid.subdivide_channels(values, B, level);
    fine(j0, B, static_cast<const std::vector<double>&>(values));
    pyramid.replay_channels(values, B, level);
    replayed(j0, B, static_cast<const std::vector<double>&>(values));
  });
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_UNIT_RESPONSES_H
