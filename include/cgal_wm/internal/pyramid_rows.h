// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_PYRAMID_ROWS_H
#define CGAL_WM_INTERNAL_PYRAMID_ROWS_H

// The recorded operators of a Mesh_pyramid in compressed form, and the arithmetic that applies
// them (docs/algorithm.md §3): for every collapse step, one weight row for the removed vertex
// (its subdivision stencil) and one for each vertex of its 1-ring (presmoothing), and the
// faces around the survivor that give the local frame of the details. The pyramid builder
// (internal/pyramid_build.h) fills it through the recording calls at the end.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/array3.h>
#include <cgal_wm/internal/indexed_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace cgal_wm {
namespace internal {

// One half-edge collapse: vertex `removed` (the paper's n) goes into its neighbour `survivor`
// (m), which keeps its position.
struct Pyramid_step {
  Index removed;
  Index survivor;
};

// The weights `row` (pairs whose second is the weight) rounded to single precision into
// `out`, which stores 4 bytes an entry instead of 8 (the weights are most of a pyramid's
// memory). A row whose weights sum to one within 1e-6 (every relaxation row does, up to
// rounding) is rounded onto the grid 2^(E - 23), E the least power of two bounding its
// weights, and the rounding's residue, a few grid steps, goes to its largest weight: every
// value then has at most 24 significant bits, so it is a float exactly, and the stored
// weights sum to exactly one in double arithmetic. The stored operators therefore keep
// reproducing constants, and commute with translations, as the exact weights do. Other rows
// are rounded to the nearest float.
template <typename Row>
void round_row_weights(const Row& row, float* out)
{
  double largest = 0., sum = 0.;
  std::size_t at = 0;
  for (std::size_t e = 0; e < row.size(); ++e) {
    const double w = row[e].second;
    sum += w;
    if (std::abs(w) > largest) {
      largest = std::abs(w);
      at = e;
    }
  }
  if (!(std::abs(sum - 1.) <= 1e-6) || !(largest > 0.) || !std::isfinite(largest)) {
    for (std::size_t e = 0; e < row.size(); ++e) out[e] = float(row[e].second);
    return;
  }
  int exponent = 0;
  const double mantissa = std::frexp(largest, &exponent); // largest = mantissa 2^exponent, mantissa in [0.5, 1)
  if (mantissa == 0.5) --exponent;                        // the least E with largest <= 2^E
  const double grid = std::ldexp(1., exponent - 23);
  double rounded_sum = 0.;
  for (std::size_t e = 0; e < row.size(); ++e) {
    const double r = std::nearbyint(row[e].second / grid) * grid; // exact: grid is a power of two
    out[e] = float(r);                                            // exact: at most 2^23 grid steps
    rounded_sum += r;                                             // exact: few multiples of grid
  }
  out[at] = float(double(out[at]) + (1. - rounded_sum)); // still a multiple of grid below 2^24 steps
}

struct Pyramid_rows {
  using P3 = std::array<double, 3>;
  using Frame = std::array<P3, 3>; // tangent, bitangent, normal
  // Offsets into the row, entry and frame arrays. 32 bits hold 4.29e9 entries, about 76 a
  // removed vertex, so a pyramid of up to about 50 million vertices; check_offset() refuses
  // a larger one. (At that size the rows alone would take some 40 GB.)
  using Offset = std::uint32_t;

  std::vector<Pyramid_step> steps;
  // weight rows: step st owns rows [step_row_begin[st], step_row_begin[st + 1]), the first
  // of them the removed vertex's; row r has the entries [row_begin[r], row_begin[r + 1])
  std::vector<Offset> step_row_begin{0};
  std::vector<Index> row_vertex;
  std::vector<Offset> row_begin{0};
  std::vector<Index> entry_vertex;
  // single precision, rounded by add_row(): a row that sums to one sums to exactly one
  std::vector<float> entry_weight;
  // faces around the survivor on level n-1, as (b, a) pairs with the normal (b - m) x (a - m)
  std::vector<Offset> frame_begin{0};
  std::vector<Index> frame_vertex;

  // `n` as an offset; throws Invalid_mesh_error when it does not fit in one.
  static Offset check_offset(std::size_t n)
  {
    if (n > std::size_t(std::numeric_limits<Offset>::max()))
      throw Invalid_mesh_error("cgal_wm: the mesh is too large for a pyramid (more than 2^32 relaxation weights, "
                               "about 50 million vertices)");
    return Offset(n);
  }

  P3 apply_row(std::size_t r, const std::vector<P3>& s) const
  {
    P3 acc{{0., 0., 0.}};
    for (std::size_t e = row_begin[r]; e < row_begin[r + 1]; ++e) {
      const P3& p = s[entry_vertex[e]];
      const double w = entry_weight[e];
      acc[0] += w * p[0];
      acc[1] += w * p[1];
      acc[2] += w * p[2];
    }
    return acc;
  }

  // Subdivision of step st from level n-1 values `s` (the removed vertex's entry is not read):
  // q_n from its stencil, then every 1-ring row with q_n in place of the removed vertex.
  void subdivide(std::size_t st, const std::vector<P3>& s, std::vector<P3>& q) const
  {
    const std::size_t r0 = step_row_begin[st], r1 = step_row_begin[st + 1];
    const Index n = row_vertex[r0];
    q.resize(r1 - r0);
    q[0] = apply_row(r0, s);
    for (std::size_t r = r0 + 1; r < r1; ++r) {
      P3 acc{{0., 0., 0.}};
      for (std::size_t e = row_begin[r]; e < row_begin[r + 1]; ++e) {
        const double w = entry_weight[e];
        const P3& p = entry_vertex[e] == n ? q[0] : s[entry_vertex[e]];
        acc[0] += w * p[0];
        acc[1] += w * p[1];
        acc[2] += w * p[2];
      }
      q[r - r0] = acc;
    }
  }

  // Local frame of step st at the survivor, from level n-1 data only: area-weighted normal of
  // its faces on level n-1 and the tangent towards the first recorded neighbour. Fallbacks for
  // degenerate neighbourhoods: the world frame when the normal vanishes, the world axis least
  // aligned with the normal when the tangent does.
  Frame frame(std::size_t st, const std::vector<P3>& s) const
  {
    const P3& pm = s[steps[st].survivor];
    P3 n{{0., 0., 0.}};
    double scale = 0.;
    for (std::size_t k = frame_begin[st]; k < frame_begin[st + 1]; k += 2) {
      const P3 a = sub(s[frame_vertex[k]], pm), b = sub(s[frame_vertex[k + 1]], pm);
      n[0] += a[1] * b[2] - a[2] * b[1];
      n[1] += a[2] * b[0] - a[0] * b[2];
      n[2] += a[0] * b[1] - a[1] * b[0];
      scale += dot(a, a) + dot(b, b);
    }
    Frame F;
    const double ln = norm(n);
    if (!(ln > 1e-12 * scale)) {
      F[0] = {{1., 0., 0.}};
      F[1] = {{0., 1., 0.}};
      F[2] = {{0., 0., 1.}};
      return F;
    }
    for (int c = 0; c < 3; ++c) n[c] /= ln;
    P3 t = frame_begin[st] < frame_begin[st + 1] ? sub(s[frame_vertex[frame_begin[st]]], pm) : P3{{0., 0., 0.}};
    auto project = [&](P3 v) {
      const double d = dot(v, n);
      for (int c = 0; c < 3; ++c) v[c] -= d * n[c];
      return v;
    };
    t = project(t);
    double lt = norm(t);
    if (!(lt > 1e-6 * std::sqrt(scale))) {
      P3 axis{{0., 0., 0.}};
      int c = 0;
      for (int k = 1; k < 3; ++k)
        if (std::abs(n[k]) < std::abs(n[c])) c = k;
      axis[c] = 1.;
      t = project(axis);
      lt = norm(t);
    }
    for (int c = 0; c < 3; ++c) t[c] /= lt;
    F[0] = t;
    F[1] = {{n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2], n[0] * t[1] - n[1] * t[0]}};
    F[2] = n;
    return F;
  }

  // Analysis of steps [0, S) in place on `s` (docs/algorithm.md §3): presmoothing of the
  // 1-ring, then, with `details` (of step_row_begin[S] entries), subdivision and the details
  // of every row in the local frame, as Vector(tangent, bitangent, normal).
  template <typename Vector>
  void analyze(std::vector<P3>& s, std::size_t S, std::vector<Vector>* details) const
  {
    std::vector<P3> before, smoothed, q;
    for (std::size_t st = 0; st < S; ++st) {
      const std::size_t r0 = step_row_begin[st], r1 = step_row_begin[st + 1];
      before.resize(r1 - r0);
      smoothed.resize(r1 - r0);
      for (std::size_t r = r0; r < r1; ++r) before[r - r0] = s[row_vertex[r]];
      // 1. presmooth the 1-ring (Jacobi: every row reads level-n values)
      for (std::size_t r = r0 + 1; r < r1; ++r) smoothed[r - r0] = apply_row(r, s);
      for (std::size_t r = r0 + 1; r < r1; ++r) s[row_vertex[r]] = smoothed[r - r0];
      if (!details) continue;
      // 2.-3. downsample (implicit: the removed vertex is no longer read) and subdivide
      subdivide(st, s, q);
      // 4. details in the local frame of level n-1
      const Frame F = frame(st, s);
      for (std::size_t r = r0; r < r1; ++r) {
        const P3 d = sub(before[r - r0], q[r - r0]);
        (*details)[r] = Vector(dot(F[0], d), dot(F[1], d), dot(F[2], d));
      }
    }
  }

  // Synthesis of steps [S, 0) in place on `s`, adding the details of every row (in the local
  // frames) to the subdivided positions.
  template <typename Vector>
  void synthesize(std::vector<P3>& s, std::size_t S, const std::vector<Vector>& details) const
  {
    std::vector<P3> q;
    for (std::size_t st = S; st-- > 0;) {
      subdivide(st, s, q);
      const Frame F = frame(st, s);
      const std::size_t r0 = step_row_begin[st], r1 = step_row_begin[st + 1];
      for (std::size_t r = r0; r < r1; ++r) {
        const Vector& d = details[r];
        const double dx = CGAL::to_double(d.x()), dy = CGAL::to_double(d.y()), dz = CGAL::to_double(d.z());
        P3& out = s[row_vertex[r]];
        for (int c = 0; c < 3; ++c) out[c] = q[r - r0][c] + F[0][c] * dx + F[1][c] * dy + F[2][c] * dz;
      }
    }
  }

  // Presmoothing of steps [0, S) on a signal of `channels` doubles per vertex, in place.
  void replay_channels(std::vector<double>& values, std::size_t channels, std::size_t S) const
  {
    std::vector<double> tmp;
    for (std::size_t st = 0; st < S; ++st) {
      const std::size_t r0 = step_row_begin[st], r1 = step_row_begin[st + 1];
      tmp.assign((r1 - r0) * channels, 0.);
      for (std::size_t r = r0 + 1; r < r1; ++r) {
        double* out = &tmp[(r - r0) * channels];
        for (std::size_t e = row_begin[r]; e < row_begin[r + 1]; ++e) {
          const double w = entry_weight[e];
          const double* in = &values[std::size_t(entry_vertex[e]) * channels];
          for (std::size_t c = 0; c < channels; ++c) out[c] += w * in[c];
        }
      }
      for (std::size_t r = r0 + 1; r < r1; ++r)
        std::copy(&tmp[(r - r0) * channels], &tmp[(r - r0) * channels] + channels,
                  &values[std::size_t(row_vertex[r]) * channels]);
    }
  }

  // Subdivision with zero details of steps [S, 0) on a signal of `channels` doubles per vertex.
  void subdivide_channels(std::vector<double>& values, std::size_t channels, std::size_t S) const
  {
    std::vector<double> q;
    for (std::size_t st = S; st-- > 0;) {
      const std::size_t r0 = step_row_begin[st], r1 = step_row_begin[st + 1];
      const Index n = row_vertex[r0];
      q.assign((r1 - r0) * channels, 0.);
      for (std::size_t e = row_begin[r0]; e < row_begin[r0 + 1]; ++e) {
        const double w = entry_weight[e];
        const double* in = &values[std::size_t(entry_vertex[e]) * channels];
        for (std::size_t c = 0; c < channels; ++c) q[c] += w * in[c];
      }
      for (std::size_t r = r0 + 1; r < r1; ++r) {
        double* out = &q[(r - r0) * channels];
        for (std::size_t e = row_begin[r]; e < row_begin[r + 1]; ++e) {
          const double w = entry_weight[e];
          const double* in = entry_vertex[e] == n ? &q[0] : &values[std::size_t(entry_vertex[e]) * channels];
          for (std::size_t c = 0; c < channels; ++c) out[c] += w * in[c];
        }
      }
      for (std::size_t r = r0; r < r1; ++r)
        std::copy(&q[(r - r0) * channels], &q[(r - r0) * channels] + channels,
                  &values[std::size_t(row_vertex[r]) * channels]);
    }
  }

  // Recording, in the order the builder calls it: per step begin_step(), the rows (removed
  // vertex first), the frame pairs, end_step().
  void reserve(std::size_t S)
  {
    // About 7 rows of 12 weights per step on a typical mesh; reserving avoids regrowth.
    steps.reserve(S);
    step_row_begin.reserve(S + 1);
    frame_begin.reserve(S + 1);
    row_vertex.reserve(8 * S);
    row_begin.reserve(8 * S + 1);
    entry_vertex.reserve(90 * S);
    entry_weight.reserve(90 * S);
    frame_vertex.reserve(14 * S);
  }
  void begin_step(Index removed, Index survivor) { steps.push_back({removed, survivor}); }
  template <typename VertexDescriptor, typename IdMap>
  void add_row(Index v, const std::vector<std::pair<VertexDescriptor, double>>& row, const IdMap& ids)
  {
    row_vertex.push_back(v);
    const std::size_t first = entry_weight.size();
    for (const auto& [u, w] : row) {
      entry_vertex.push_back(get(ids, u));
      entry_weight.push_back(0.f);
    }
    round_row_weights(row, &entry_weight[first]);
    row_begin.push_back(check_offset(entry_vertex.size()));
  }
  void add_frame_pair(Index b, Index a)
  {
    frame_vertex.push_back(b);
    frame_vertex.push_back(a);
  }
  void end_step()
  {
    step_row_begin.push_back(check_offset(row_vertex.size()));
    frame_begin.push_back(check_offset(frame_vertex.size()));
  }
};

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_PYRAMID_ROWS_H
