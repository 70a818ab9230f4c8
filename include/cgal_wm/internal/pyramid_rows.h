// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_PYRAMID_ROWS_H
#define CGAL_WM_INTERNAL_PYRAMID_ROWS_H

// The recorded operators of a Mesh_pyramid in compressed form, and the arithmetic that applies
// them (docs/algorithm.md §3): for every collapse step, one weight row for the removed vertex
// (its subdivision stencil) and one for each vertex of its 1-ring (presmoothing), and the
// faces around the survivor that give the local frame of the details. Weights are single
// precision, and the vertices a step names are one-byte places in a table of the step's. The
// pyramid builder (internal/pyramid_build.h) fills it through the recording calls at the end.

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
  // Offsets into the row, entry, frame and step-vertex arrays. 32 bits hold 4.29e9 entries,
  // about 76 a removed vertex, so a pyramid of up to about 50 million vertices; check_offset()
  // refuses a larger one. (A pyramid of that size would hold some 28 GB.)
  using Offset = std::uint32_t;
  // A vertex as its place in the vertex table of its step.
  using Local = std::uint8_t;
  // The largest vertex table that local indices address. A step that names more vertices (a
  // vertex of valence near 100 or more; none of the shared meshes has one) stores the vertices
  // of its rows, entries and frame pairs verbatim instead.
  static constexpr std::size_t local_table_limit = std::size_t(std::numeric_limits<Local>::max()) + 1;

  std::vector<Pyramid_step> steps;
  // weight rows: step st owns rows [step_row_begin[st], step_row_begin[st + 1]), the first
  // of them the removed vertex's; row r has the entries [row_begin[r], row_begin[r + 1])
  std::vector<Offset> step_row_begin{0};
  std::vector<Offset> row_begin{0};
  // single precision, rounded by add_row(): a row that sums to one sums to exactly one
  std::vector<float> entry_weight;
  // faces around the survivor on level n-1, as (b, a) pairs with the normal (b - m) x (a - m)
  std::vector<Offset> frame_begin{0};
  // The vertices a step names: step st's table is step_vertex[step_vertex_begin[st],
  // step_vertex_begin[st + 1]), its distinct vertices in order of first use, and the vertices of
  // its rows, entries and frame pairs are one-byte places in that table (a step names about 29
  // vertices 95 times). A table longer than local_table_limit holds instead the step's row,
  // entry and frame vertices in that order, and the step's local places are 0.
  std::vector<Offset> step_vertex_begin{0};
  std::vector<Index> step_vertex;
  std::vector<Local> row_local, entry_local, frame_local;

  // The vertices of one step's rows, entries and frame pairs, each counted from the step's
  // first: through the step's table (Table_vertices) or verbatim (Verbatim_vertices).
  struct Table_vertices {
    const Index* table;
    const Local *rows, *entries, *frames;
    Index row(std::size_t i) const { return table[rows[i]]; }
    Index entry(std::size_t i) const { return table[entries[i]]; }
    Index frame(std::size_t i) const { return table[frames[i]]; }
  };
  struct Verbatim_vertices {
    const Index *rows, *entries, *frames;
    Index row(std::size_t i) const { return rows[i]; }
    Index entry(std::size_t i) const { return entries[i]; }
    Index frame(std::size_t i) const { return frames[i]; }
  };
  // f(vertices of step st), with one of the two views above.
  template <typename F>
  void visit_step(std::size_t st, F&& f) const
  {
    const std::size_t r0 = step_row_begin[st], e0 = row_begin[r0], f0 = frame_begin[st];
    const std::size_t t0 = step_vertex_begin[st], t1 = step_vertex_begin[st + 1];
    const Index* table = step_vertex.data() + t0;
    if (t1 - t0 <= local_table_limit) {
      f(Table_vertices{table, row_local.data() + r0, entry_local.data() + e0, frame_local.data() + f0});
    } else {
      const std::size_t nr = step_row_begin[st + 1] - r0, ne = row_begin[step_row_begin[st + 1]] - e0;
      f(Verbatim_vertices{table, table + nr, table + nr + ne});
    }
  }

  // `n` as an offset; throws Invalid_mesh_error when it does not fit in one.
  static Offset check_offset(std::size_t n)
  {
    if (n > std::size_t(std::numeric_limits<Offset>::max()))
      throw Invalid_mesh_error("cgal_wm: the mesh is too large for a pyramid (more than 2^32 relaxation weights, "
                               "about 50 million vertices)");
    return Offset(n);
  }

  std::size_t number_of_rows() const { return row_local.size(); }
  std::size_t number_of_entries() const { return entry_local.size(); }
  std::size_t number_of_frame_vertices() const { return frame_local.size(); }

  // The step that owns row r.
  std::size_t step_of_row(std::size_t r) const
  {
    return std::size_t(std::upper_bound(step_row_begin.begin(), step_row_begin.end(), Offset(r)) -
                       step_row_begin.begin()) - 1;
  }
  // The vertex of row r, and its (vertex, weight) entries.
  Index row_vertex(std::size_t r) const
  {
    const std::size_t st = step_of_row(r);
    Index v = 0;
    visit_step(st, [&](const auto& V) { v = V.row(r - step_row_begin[st]); });
    return v;
  }
  std::vector<std::pair<Index, double>> row_entries(std::size_t r) const
  {
    const std::size_t st = step_of_row(r), e0 = row_begin[step_row_begin[st]];
    std::vector<std::pair<Index, double>> out;
    visit_step(st, [&](const auto& V) {
      for (std::size_t e = row_begin[r]; e < row_begin[r + 1]; ++e) out.emplace_back(V.entry(e - e0), entry_weight[e]);
    });
    return out;
  }
  // Calls emit(v) for the vertex of every row, of every entry or of every frame vertex, in order.
  enum class Part { rows, entries, frames };
  template <typename Emit>
  void for_each_vertex(Part part, Emit&& emit) const
  {
    for (std::size_t st = 0; st < steps.size(); ++st) {
      const std::size_t r0 = step_row_begin[st], r1 = step_row_begin[st + 1];
      const std::size_t n = part == Part::rows      ? r1 - r0
                            : part == Part::entries ? row_begin[r1] - row_begin[r0]
                                                    : frame_begin[st + 1] - frame_begin[st];
      visit_step(st, [&](const auto& V) {
        for (std::size_t i = 0; i < n; ++i) emit(part == Part::rows ? V.row(i) : part == Part::entries ? V.entry(i) : V.frame(i));
      });
    }
  }

  // Row r of a step applied to `s`; V are the step's vertices, e0 its first entry.
  template <typename Vertices>
  P3 apply_row(std::size_t r, const Vertices& V, std::size_t e0, const std::vector<P3>& s) const
  {
    P3 acc{{0., 0., 0.}};
    for (std::size_t e = row_begin[r]; e < row_begin[r + 1]; ++e) {
      const P3& p = s[V.entry(e - e0)];
      const double w = entry_weight[e];
      acc[0] += w * p[0];
      acc[1] += w * p[1];
      acc[2] += w * p[2];
    }
    return acc;
  }

  // Subdivision of step st from level n-1 values `s` (the removed vertex's entry is not read):
  // q_n from its stencil, then every 1-ring row with q_n in place of the removed vertex.
  template <typename Vertices>
  void subdivide(std::size_t st, const Vertices& V, const std::vector<P3>& s, std::vector<P3>& q) const
  {
    const std::size_t r0 = step_row_begin[st], r1 = step_row_begin[st + 1], e0 = row_begin[r0];
    const Index n = steps[st].removed;
    q.resize(r1 - r0);
    q[0] = apply_row(r0, V, e0, s);
    for (std::size_t r = r0 + 1; r < r1; ++r) {
      P3 acc{{0., 0., 0.}};
      for (std::size_t e = row_begin[r]; e < row_begin[r + 1]; ++e) {
        const double w = entry_weight[e];
        const Index v = V.entry(e - e0);
        const P3& p = v == n ? q[0] : s[v];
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
  template <typename Vertices>
  Frame frame(std::size_t st, const Vertices& V, const std::vector<P3>& s) const
  {
    const P3& pm = s[steps[st].survivor];
    const std::size_t nf = frame_begin[st + 1] - frame_begin[st];
    P3 n{{0., 0., 0.}};
    double scale = 0.;
    for (std::size_t k = 0; k + 1 < nf; k += 2) {
      const P3 a = sub(s[V.frame(k)], pm), b = sub(s[V.frame(k + 1)], pm);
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
    P3 t = nf ? sub(s[V.frame(0)], pm) : P3{{0., 0., 0.}};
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
      visit_step(st, [&](const auto& V) {
        const std::size_t r0 = step_row_begin[st], r1 = step_row_begin[st + 1], e0 = row_begin[r0];
        before.resize(r1 - r0);
        smoothed.resize(r1 - r0);
        for (std::size_t r = r0; r < r1; ++r) before[r - r0] = s[V.row(r - r0)];
        // 1. presmooth the 1-ring (Jacobi: every row reads level-n values)
        for (std::size_t r = r0 + 1; r < r1; ++r) smoothed[r - r0] = apply_row(r, V, e0, s);
        for (std::size_t r = r0 + 1; r < r1; ++r) s[V.row(r - r0)] = smoothed[r - r0];
        if (!details) return;
        // 2.-3. downsample (implicit: the removed vertex is no longer read) and subdivide
        subdivide(st, V, s, q);
        // 4. details in the local frame of level n-1
        const Frame F = frame(st, V, s);
        for (std::size_t r = r0; r < r1; ++r) {
          const P3 d = sub(before[r - r0], q[r - r0]);
          (*details)[r] = Vector(dot(F[0], d), dot(F[1], d), dot(F[2], d));
        }
      });
    }
  }

  // Synthesis of steps [S, 0) in place on `s`, adding the details of every row (in the local
  // frames) to the subdivided positions.
  template <typename Vector>
  void synthesize(std::vector<P3>& s, std::size_t S, const std::vector<Vector>& details) const
  {
    std::vector<P3> q;
    for (std::size_t st = S; st-- > 0;) {
      visit_step(st, [&](const auto& V) {
        subdivide(st, V, s, q);
        const Frame F = frame(st, V, s);
        const std::size_t r0 = step_row_begin[st], r1 = step_row_begin[st + 1];
        for (std::size_t r = r0; r < r1; ++r) {
          const Vector& d = details[r];
          const double dx = CGAL::to_double(d.x()), dy = CGAL::to_double(d.y()), dz = CGAL::to_double(d.z());
          P3& out = s[V.row(r - r0)];
          for (int c = 0; c < 3; ++c) out[c] = q[r - r0][c] + F[0][c] * dx + F[1][c] * dy + F[2][c] * dz;
        }
      });
    }
  }

  // Presmoothing of steps [0, S) on a signal of `channels` doubles per vertex, in place.
  void replay_channels(std::vector<double>& values, std::size_t channels, std::size_t S) const
  {
    std::vector<double> tmp;
    for (std::size_t st = 0; st < S; ++st) {
      visit_step(st, [&](const auto& V) {
        const std::size_t r0 = step_row_begin[st], r1 = step_row_begin[st + 1], e0 = row_begin[r0];
        tmp.assign((r1 - r0) * channels, 0.);
        for (std::size_t r = r0 + 1; r < r1; ++r) {
          double* out = &tmp[(r - r0) * channels];
          for (std::size_t e = row_begin[r]; e < row_begin[r + 1]; ++e) {
            const double w = entry_weight[e];
            const double* in = &values[std::size_t(V.entry(e - e0)) * channels];
            for (std::size_t c = 0; c < channels; ++c) out[c] += w * in[c];
          }
        }
        for (std::size_t r = r0 + 1; r < r1; ++r)
          std::copy(&tmp[(r - r0) * channels], &tmp[(r - r0) * channels] + channels,
                    &values[std::size_t(V.row(r - r0)) * channels]);
      });
    }
  }

  // Subdivision with zero details of steps [S, 0) on a signal of `channels` doubles per vertex.
  void subdivide_channels(std::vector<double>& values, std::size_t channels, std::size_t S) const
  {
    std::vector<double> q;
    for (std::size_t st = S; st-- > 0;) {
      visit_step(st, [&](const auto& V) {
        const std::size_t r0 = step_row_begin[st], r1 = step_row_begin[st + 1], e0 = row_begin[r0];
        const Index n = steps[st].removed;
        q.assign((r1 - r0) * channels, 0.);
        for (std::size_t e = row_begin[r0]; e < row_begin[r0 + 1]; ++e) {
          const double w = entry_weight[e];
          const double* in = &values[std::size_t(V.entry(e - e0)) * channels];
          for (std::size_t c = 0; c < channels; ++c) q[c] += w * in[c];
        }
        for (std::size_t r = r0 + 1; r < r1; ++r) {
          double* out = &q[(r - r0) * channels];
          for (std::size_t e = row_begin[r]; e < row_begin[r + 1]; ++e) {
            const double w = entry_weight[e];
            const Index v = V.entry(e - e0);
            const double* in = v == n ? &q[0] : &values[std::size_t(v) * channels];
            for (std::size_t c = 0; c < channels; ++c) out[c] += w * in[c];
          }
        }
        for (std::size_t r = r0; r < r1; ++r)
          std::copy(&q[(r - r0) * channels], &q[(r - r0) * channels] + channels,
                    &values[std::size_t(V.row(r - r0)) * channels]);
      });
    }
  }

  // Recording, in the order the builder calls it: per step begin_step(), the rows (removed
  // vertex first), the frame pairs, end_step(). `N` is the number of vertices.
  void reserve(std::size_t S, std::size_t N)
  {
    // About 6.4 rows of 12 weights, 14 frame vertices and a table of 29 vertices per step on
    // a typical mesh; reserving avoids regrowth.
    steps.reserve(S);
    step_row_begin.reserve(S + 1);
    frame_begin.reserve(S + 1);
    step_vertex_begin.reserve(S + 1);
    row_local.reserve(8 * S);
    row_begin.reserve(8 * S + 1);
    entry_local.reserve(90 * S);
    entry_weight.reserve(90 * S);
    frame_local.reserve(16 * S);
    step_vertex.reserve(34 * S);
    where_.assign(N, std::numeric_limits<Offset>::max());
  }
  void begin_step(Index removed, Index survivor) { steps.push_back({removed, survivor}); }
  template <typename VertexDescriptor, typename IdMap>
  void add_row(Index v, const std::vector<std::pair<VertexDescriptor, double>>& row, const IdMap& ids)
  {
    pending_rows_.push_back(v);
    const std::size_t first = entry_weight.size();
    for (const auto& [u, w] : row) {
      pending_entries_.push_back(get(ids, u));
      entry_weight.push_back(0.f);
    }
    round_row_weights(row, &entry_weight[first]);
    row_begin.push_back(check_offset(entry_weight.size()));
  }
  void add_frame_pair(Index b, Index a)
  {
    pending_frames_.push_back(b);
    pending_frames_.push_back(a);
  }
  void end_step()
  {
    append_step_vertices(pending_rows_.data(), pending_rows_.size(), pending_entries_.data(), pending_entries_.size(),
                         pending_frames_.data(), pending_frames_.size());
    pending_rows_.clear();
    pending_entries_.clear();
    pending_frames_.clear();
    step_row_begin.push_back(check_offset(row_local.size()));
    frame_begin.push_back(check_offset(frame_local.size()));
  }
  // Frees what only recording needs.
  void end_recording()
  {
    std::vector<Offset>().swap(where_);
    std::vector<Index>().swap(pending_rows_);
    std::vector<Index>().swap(pending_entries_);
    std::vector<Index>().swap(pending_frames_);
  }

  // The vertices of all rows, entries and frame pairs (of vertices below N), as a file holds
  // them: sets the tables and local places from them. The offsets (step_row_begin, row_begin,
  // frame_begin) must be set and cover the three arrays.
  void set_vertices(const std::vector<Index>& rows, const std::vector<Index>& entries, const std::vector<Index>& frames,
                    std::size_t N)
  {
    const std::size_t S = step_row_begin.empty() ? 0 : step_row_begin.size() - 1;
    step_vertex_begin.assign(1, 0);
    step_vertex_begin.reserve(S + 1);
    step_vertex.clear();
    // a table holds about a third of the vertices its step names (29 of 95 on a typical mesh)
    step_vertex.reserve(std::min(rows.size() + entries.size() + frames.size(), 34 * S));
    row_local.clear();
    row_local.reserve(rows.size());
    entry_local.clear();
    entry_local.reserve(entries.size());
    frame_local.clear();
    frame_local.reserve(frames.size());
    where_.assign(N, std::numeric_limits<Offset>::max());
    for (std::size_t st = 0; st + 1 < step_row_begin.size(); ++st) {
      const std::size_t r0 = step_row_begin[st], r1 = step_row_begin[st + 1];
      const std::size_t e0 = row_begin[r0], e1 = row_begin[r1], f0 = frame_begin[st], f1 = frame_begin[st + 1];
      append_step_vertices(rows.data() + r0, r1 - r0, entries.data() + e0, e1 - e0, frames.data() + f0, f1 - f0);
    }
    end_recording();
  }

private:
  void append_step_vertices(const Index* rows, std::size_t nr, const Index* entries, std::size_t ne,
                            const Index* frames, std::size_t nf)
  {
    const std::size_t t0 = step_vertex.size(), l0 = row_local.size(), l1 = entry_local.size(), l2 = frame_local.size();
    bool narrow = true;
    auto place = [&](Index v) {
      // where_[v] is where v went in step_vertex; it is in this step's table when it is at or
      // after t0 (the table is at the end of step_vertex, and older places are before it)
      Offset& at = where_[v];
      if (at < t0 || at >= step_vertex.size()) {
        if (step_vertex.size() - t0 == local_table_limit) {
          narrow = false;
          return Local(0);
        }
        at = check_offset(step_vertex.size());
        step_vertex.push_back(v);
      }
      return Local(at - t0);
    };
    for (std::size_t i = 0; i < nr && narrow; ++i) row_local.push_back(place(rows[i]));
    for (std::size_t i = 0; i < ne && narrow; ++i) entry_local.push_back(place(entries[i]));
    for (std::size_t i = 0; i < nf && narrow; ++i) frame_local.push_back(place(frames[i]));
    if (!narrow) { // more distinct vertices than local places: verbatim, and every place 0
      step_vertex.resize(t0);
      step_vertex.insert(step_vertex.end(), rows, rows + nr);
      step_vertex.insert(step_vertex.end(), entries, entries + ne);
      step_vertex.insert(step_vertex.end(), frames, frames + nf);
      row_local.resize(l0);
      entry_local.resize(l1);
      frame_local.resize(l2);
      row_local.resize(l0 + nr, 0);
      entry_local.resize(l1 + ne, 0);
      frame_local.resize(l2 + nf, 0);
    }
    step_vertex_begin.push_back(check_offset(step_vertex.size()));
  }

  // what only recording uses
  std::vector<Offset> where_;
  std::vector<Index> pending_rows_, pending_entries_, pending_frames_;
};

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_PYRAMID_ROWS_H
