// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_LINEAR_FILTERS_H
#define CGAL_WM_INTERNAL_LINEAR_FILTERS_H

// Linear smoothing filters on a fixed connectivity, applied to multi-channel scalar signals
// (`channels` doubles per vertex, vertex-major), and their transposes. The informed detector
// estimates an attacker's low-pass filter from this family and correlates against equally
// filtered references (informed_detection.h). The filter is fitted together with a similarity,
// because a smoothed copy that was registered (fitted to the original by a similarity) is no
// longer H(O): registration has scaled, turned and moved it to make up for the shrinkage.

#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/internal/parallel.h>
#include <cgal_wm/internal/relaxation_weights.h>
#include <cgal_wm/exceptions.h>
#include <cgal_wm/similarity.h>

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

namespace cgal_wm {

// Public (informed_detection.h reports the filter it chose), defined here with its steps.
/// \ingroup cgal_wm_informed
/// A member of the detector's filter family, on the original's connectivity.
struct Linear_filter {
  /// `identity`; `laplacian`: `steps` uniform Laplacian steps of factor `lambda` (the step of
  /// `laplacian_smooth()`); `taubin`: `steps` pairs of such steps with factors `lambda`, `mu`;
  /// `cotangent`: `steps` cotangent-weighted Laplacian steps of factor `lambda`, with the
  /// weights of the original's geometry (the step of `cotangent_smooth()`); `loop`: where one
  /// Loop subdivision step puts the old vertices, `(1 - l_n) x_i + l_n (mean of the ring)` with
  /// `l_n = 5/8 - (3/8 + cos(2 pi / n) / 4)^2` inside and `3/4 x_i + 1/8 (a + b)` on the border
  /// (a, b the border neighbours); `lambda` 1 and `steps` 1 (the vertex reading,
  /// observe_matched()); `bilaplacian`: `steps` damped Jacobi steps of the uniform
  /// bi-Laplacian, `x_i <- x_i - lambda ((I - A)^2 x)_i / d_i` with A the mean of the 1-ring
  /// and `d_i = 1 + mean_{j in N(i)} 1 / deg(j)` the diagonal of `(I - A)^2`, the border and
  /// its 1-ring fixed (OpenMesh's C1 smoothing, whose damping `lambda` is 1/4);
  /// `relaxation`: `steps` steps of Guskov's relaxation operator R (relaxation_weights(), the
  /// pyramid's smoother), `x_i <- x_i + lambda ((R x)_i - x_i)`, with the weights of the
  /// original's geometry (the step of `relax_mesh()`, whose `relaxation_factor` is `lambda`;
  /// the paper's single-resolution filtering is 0.5 x 15).
  enum Family { identity, laplacian, taubin, cotangent, loop, bilaplacian, relaxation };
  Family family = identity;
  double lambda = 0.;   ///< first (or only) step factor
  double mu = 0.;       ///< Taubin's second, negative, factor
  unsigned steps = 0;   ///< number of steps (Taubin: of pairs)
  /// How a border vertex of a Laplacian or Taubin filter moves: `ring`, towards its whole
  /// 1-ring like an inner vertex (the rule of `laplacian_smooth()` and `taubin_smooth()`);
  /// `outline`, by 2/3 of the step towards the mean of its border neighbours, its
  /// neighbourhood being itself and them (VCG's and MeshLab's Taubin rule); `fixed`, not at
  /// all (OpenMesh's smoother). Cotangent filters move it by half the step towards that mean
  /// (as VCG's Laplacian smoothing, whose border moves half as far as its inside).
  enum Border { ring, outline, fixed };
  Border border = ring; ///< default `ring`
  /// The member is `detail I + (1 - detail) F`, F the steps above: 0 (default) is F itself,
  /// 2 keeps F's smooth part and doubles what F removes (the paper's enhancement attacks,
  /// `relaxation_filter()` with factor 2).
  double detail = 0.;

  /// Whether the filter leaves every position where it is: the `identity` family, or no step.
  bool is_identity() const { return family == identity || steps == 0; }

  /// e.g. "identity", "laplacian 0.5 x 15", "taubin 0.5/-0.53 x 30", "cotangent 0.9 x 3",
  /// "taubin 0.5/-0.53 x 30, border along the outline", "laplacian 0.5 x 10, border fixed",
  /// "loop subdivision mask", "relaxation 0.5 x 15, details x 2".
  std::string description() const
  {
    if (is_identity()) return "identity";
    auto num = [](double v) {
      std::string s = std::to_string(v);
      s.erase(s.find_last_not_of('0') + 1);
      if (!s.empty() && s.back() == '.') s.pop_back();
      return s;
    };
    const std::string along = family == cotangent || border == ring ? ""
                              : border == outline                    ? ", border along the outline"
                                                                     : ", border fixed";
    const std::string details = detail != 0. ? ", details x " + num(detail) : "";
    if (family == taubin)
      return "taubin " + num(lambda) + "/" + num(mu) + " x " + std::to_string(steps) + along + details;
    if (family == loop) return "loop subdivision mask" + details;
    if (family == bilaplacian)
      return "bi-laplacian " + num(lambda) + " x " + std::to_string(steps) + ", border ring fixed" + details;
    if (family == relaxation) return "relaxation " + num(lambda) + " x " + std::to_string(steps) + details;
    return (family == laplacian ? "laplacian " : "cotangent ") + num(lambda) + " x " + std::to_string(steps) + along +
           details;
  }
};

namespace internal {

// A Laplacian with border rows along the outline, as normalised rows over a Vertex_adjacency
// (below). A step of factor lambda is x_i <- x_i + lambda s_i (sum_e weight[e] x_nbr[e] - x_i)
// over the entries e of row i. Inside, s_i = 1 and the weights are uniform or cotangent ones,
// w_ij / W_i with w_ij = cot(alpha_ij) + cot(beta_ij) (the angles opposite edge ij) and W_i
// their sum. A border vertex moves along the outline, its row the mean of its border
// neighbours and s_i a given border scale: 2/3 for VCG's Taubin step (the neighbourhood is the
// vertex and its two border neighbours), 1/2 for VCG's Laplacian step (the border moves half
// way, the inside W_i / (1 + W_i), about 0.9), 0 for a fixed border. A vertex whose cotangent
// weights do not sum to a positive value (obtuse fans) falls back to uniform weights; an
// isolated one stays.
struct Weighted_rows {
  std::vector<double> weight;        // per entry of Vertex_adjacency::nbr
  std::vector<double> scale;         // s_i per vertex
  std::vector<std::size_t> reverse;  // for the entry (i -> j), the entry (j -> i)
  bool empty() const { return scale.empty(); }
};

// Sparse rows of a linear operator, compressed: row i is the pairs (col[e], weight[e]) for e
// in [begin[i], begin[i + 1]).
struct Sparse_rows {
  std::vector<std::size_t> begin;
  std::vector<Index> col;
  std::vector<double> weight;
  std::size_t size() const { return begin.empty() ? 0 : begin.size() - 1; }
};

// The 1-rings of a triangle mesh given by index triples, as compressed rows: the neighbours
// of vertex i are nbr[begin[i] .. begin[i + 1]), each once, in increasing order; `cotangent`
// `outline`, `fixed`, `loop` and `relaxation` are empty until set_weighted_rows() fills them.
struct Vertex_adjacency {
  std::vector<std::size_t> begin;
  std::vector<Index> nbr;
  Weighted_rows cotangent; // cotangent weights inside, the border along the outline
  Weighted_rows outline;   // uniform weights inside, the border along the outline
  Weighted_rows fixed;     // uniform weights inside, the border fixed
  Weighted_rows loop;      // Loop's mask of the old vertices
  // 1 / d_i of the bi-Laplacian step (Linear_filter::bilaplacian), 0 where it is fixed: a
  // border vertex, a neighbour of one, an isolated vertex
  std::vector<double> bilaplacian_scale;
  // Guskov's relaxation weights of every vertex (relaxation_weights() with the defaults of
  // relax_mesh(): geometric weights, the border relaxed along itself); they reach beyond the
  // 1-ring (one flap vertex across each link edge)
  Sparse_rows relaxation;
  bool has_border = false; // some vertex lies on a border (set with the rows)
  std::size_t size() const { return begin.empty() ? 0 : begin.size() - 1; }
  std::size_t degree(std::size_t i) const { return begin[i + 1] - begin[i]; }
  // The entry of j in row i (j must be a neighbour of i).
  std::size_t entry(std::size_t i, std::size_t j) const
  {
    return std::size_t(std::lower_bound(nbr.begin() + std::ptrdiff_t(begin[i]), nbr.begin() + std::ptrdiff_t(begin[i + 1]),
                                        Index(j)) - nbr.begin());
  }
};

inline Vertex_adjacency vertex_adjacency(std::size_t n, const std::vector<Face_indices>& faces)
{
  std::vector<std::vector<Index>> ring(n);
  for (const auto& f : faces)
    for (int a = 0; a < 3; ++a) {
      ring[f[a]].push_back(f[(a + 1) % 3]);
      ring[f[a]].push_back(f[(a + 2) % 3]);
    }
  Vertex_adjacency adj;
  adj.begin.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::sort(ring[i].begin(), ring[i].end());
    ring[i].erase(std::unique(ring[i].begin(), ring[i].end()), ring[i].end());
    adj.begin[i + 1] = adj.begin[i] + ring[i].size();
  }
  adj.nbr.reserve(adj.begin[n]);
  for (const auto& r : ring) adj.nbr.insert(adj.nbr.end(), r.begin(), r.end());
  return adj;
}

// The rows of `adj`, the 1-rings of the mesh `faces`: with cotangent weights of the positions
// `xyz` (x y z per vertex), or uniform ones when `xyz` is null, and the border along the
// outline with `border_scale` (0: fixed). A face with an angle of (numerically) zero or pi
// adds no cotangent weight.
inline Weighted_rows weighted_rows(const Vertex_adjacency& adj, const std::vector<Face_indices>& faces,
                                   const std::vector<double>* xyz, double border_scale)
{
  const std::size_t n = adj.size();
  std::vector<double> w(adj.nbr.size(), 0.);
  std::vector<unsigned> incident(adj.nbr.size(), 0); // faces on the edge of each entry
  for (const auto& f : faces)
    for (int a = 0; a < 3; ++a) {
      const std::size_t i = f[a], j = f[(a + 1) % 3], k = f[(a + 2) % 3]; // the angle at k faces edge ij
      const std::size_t eij = adj.entry(i, j), eji = adj.entry(j, i);
      ++incident[eij];
      ++incident[eji];
      if (!xyz) continue;
      double u[3], v[3];
      for (int c = 0; c < 3; ++c) {
        u[c] = (*xyz)[3 * i + c] - (*xyz)[3 * k + c];
        v[c] = (*xyz)[3 * j + c] - (*xyz)[3 * k + c];
      }
      const double dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
      const double cx = u[1] * v[2] - u[2] * v[1], cy = u[2] * v[0] - u[0] * v[2], cz = u[0] * v[1] - u[1] * v[0];
      const double sine = std::sqrt(cx * cx + cy * cy + cz * cz);
      const double uv = std::sqrt((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
      if (!(sine > 1e-12 * uv)) continue;
      w[eij] += dot / sine;
      w[eji] += dot / sine;
    }
  Weighted_rows r;
  r.weight.assign(adj.nbr.size(), 0.);
  r.scale.assign(n, 0.);
  r.reverse.resize(adj.nbr.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t b = adj.begin[i], e = adj.begin[i + 1];
    for (std::size_t x = b; x < e; ++x) r.reverse[x] = adj.entry(adj.nbr[x], i);
    if (b == e) continue;
    std::size_t border = 0;
    double sum = 0., magnitude = 0.;
    for (std::size_t x = b; x < e; ++x) {
      border += incident[x] == 1;
      sum += w[x];
      magnitude += std::abs(w[x]);
    }
    if (border > 0) {
      for (std::size_t x = b; x < e; ++x) r.weight[x] = incident[x] == 1 ? 1. / double(border) : 0.;
      r.scale[i] = border_scale;
    } else if (xyz && sum > 1e-6 * magnitude && std::isfinite(sum)) {
      for (std::size_t x = b; x < e; ++x) r.weight[x] = w[x] / sum;
      r.scale[i] = 1.;
    } else {
      for (std::size_t x = b; x < e; ++x) r.weight[x] = 1. / double(e - b);
      r.scale[i] = 1.;
    }
  }
  return r;
}

// The border scales of the rows (Linear_filter::Border): cotangent filters, outline Taubin.
constexpr double cotangent_border_scale = 0.5;
constexpr double outline_border_scale = 2. / 3.;

// The relaxation weights (relaxation_weights(), relax_mesh()'s defaults) of every vertex of
// the triangle mesh `faces` at the positions `xyz` (x y z per vertex); the faces must form an
// oriented 2-manifold (make_surface_mesh() throws otherwise).
inline Sparse_rows relaxation_rows(const std::vector<Face_indices>& faces, const std::vector<double>& xyz)
{
  using Point = CGAL::Simple_cartesian<double>::Point_3;
  const std::size_t n = xyz.size() / 3;
  std::vector<Point> points;
  points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) points.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  const CGAL::Surface_mesh<Point> sm = make_surface_mesh(points, faces);
  const auto vpm = get(CGAL::vertex_point, sm);
  Sparse_rows r;
  r.begin.reserve(n + 1);
  r.begin.push_back(0);
  std::vector<std::pair<CGAL::Surface_mesh<Point>::Vertex_index, double>> row;
  for (std::size_t i = 0; i < n; ++i) {
    relaxation_weights(CGAL::Surface_mesh<Point>::Vertex_index(CGAL::Surface_mesh<Point>::size_type(i)), sm, vpm,
                       Relaxation_options(), row);
    for (const auto& [u, w] : row) {
      r.col.push_back(Index(std::size_t(u)));
      r.weight.push_back(w);
    }
    r.begin.push_back(r.col.size());
  }
  return r;
}

// Fills the rows of `adj` that the filters need: cotangent weights of `xyz`, uniform with the
// border along the outline, uniform with the border fixed, Loop's mask, and the relaxation
// weights of `xyz` (which need `faces` to form an oriented 2-manifold).
inline void set_weighted_rows(Vertex_adjacency& adj, const std::vector<Face_indices>& faces,
                              const std::vector<double>& xyz)
{
  adj.relaxation = relaxation_rows(faces, xyz);
  adj.cotangent = weighted_rows(adj, faces, &xyz, cotangent_border_scale);
  adj.outline = weighted_rows(adj, faces, nullptr, outline_border_scale);
  adj.fixed = weighted_rows(adj, faces, nullptr, 0.);
  adj.loop = weighted_rows(adj, faces, nullptr, 0.25); // 3/4 x + 1/8 (a + b) on the border
  const std::size_t n = adj.size();
  adj.has_border = false;
  std::vector<char> fixed(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (adj.degree(i) == 0) {
      fixed[i] = 1;
    } else if (adj.fixed.scale[i] == 0.) { // a border vertex: it and its ring stay
      adj.has_border = true;
      fixed[i] = 1;
      for (std::size_t e = adj.begin[i]; e < adj.begin[i + 1]; ++e) fixed[adj.nbr[e]] = 1;
    }
  adj.bilaplacian_scale.assign(n, 0.);
  for (std::size_t i = 0; i < n; ++i) {
    if (fixed[i]) continue;
    double d = 0.;
    for (std::size_t e = adj.begin[i]; e < adj.begin[i + 1]; ++e) d += 1. / double(adj.degree(adj.nbr[e]));
    adj.bilaplacian_scale[i] = 1. / (1. + d / double(adj.degree(i)));
  }
  for (std::size_t i = 0; i < adj.size(); ++i)
    if (adj.loop.scale[i] == 1.) { // inside
      const double c = 3. / 8. + std::cos(2. * M_PI / double(adj.degree(i))) / 4.;
      adj.loop.scale[i] = 5. / 8. - c * c;
    }
}

// What a filter step calls with each vertex's new row once it is final, in vertex order
// (`visit(i, row)`): nothing.
struct No_row_visit {
  void operator()(std::size_t, const double*) const {}
};

// One step of factor `lambda` with the rows `r` of `adj` on a `channels`-channel signal, or
// with `transposed` its transpose x_i <- (1 - lambda s_i) x_i + lambda sum_{j in N(i)} s_j weight(j -> i) x_j.
// `visit` (No_row_visit) sees the new rows.
template <std::size_t C, typename Visit>
void weighted_step_channels(const Vertex_adjacency& adj, const Weighted_rows& r, double lambda, std::vector<double>& x,
                            std::size_t channels, bool transposed, std::vector<double>& tmp, const Visit& visit)
{ // C channels (0: `channels` at run time, else C == channels)
  const std::size_t n = adj.size(), k = C ? C : channels;
  tmp.assign(x.size(), 0.);
  for (std::size_t i = 0; i < n; ++i) {
    double* out = &tmp[i * k];
    const double* own = &x[i * k];
    for (std::size_t e = adj.begin[i]; e < adj.begin[i + 1]; ++e) {
      const std::size_t j = adj.nbr[e];
      const double w = transposed ? lambda * r.scale[j] * r.weight[r.reverse[e]] : lambda * r.scale[i] * r.weight[e];
      if (w == 0.) continue;
      const double* in = &x[j * k];
      for (std::size_t c = 0; c < k; ++c) out[c] += w * in[c];
    }
    const double keep = 1. - lambda * r.scale[i];
    for (std::size_t c = 0; c < k; ++c) out[c] += keep * own[c];
    visit(i, out);
  }
  x.swap(tmp);
}

// Calls `kernel(std::integral_constant<std::size_t, C>())` with C = `channels` when it is 3 or
// 1, else C = 0 (the count read at run time): the filter steps' kernels are compiled for the
// common channel counts. The arithmetic is the same in each, so is the result.
template <typename Kernel>
void with_channels(std::size_t channels, const Kernel& kernel)
{
  if (channels == 3) kernel(std::integral_constant<std::size_t, 3>());
  else if (channels == 1) kernel(std::integral_constant<std::size_t, 1>());
  else kernel(std::integral_constant<std::size_t, 0>());
}

template <typename Visit = No_row_visit>
void weighted_step(const Vertex_adjacency& adj, const Weighted_rows& r, double lambda, std::vector<double>& x,
                   std::size_t channels, bool transposed, std::vector<double>& tmp, const Visit& visit = Visit())
{
  with_channels(channels, [&](auto c) {
    weighted_step_channels<decltype(c)::value>(adj, r, lambda, x, channels, transposed, tmp, visit);
  });
}

// umbrella_step() on `C` channels (0: `channels` at run time, else C == channels).
template <std::size_t C, typename Visit>
void umbrella_step_channels(const Vertex_adjacency& adj, double lambda, std::vector<double>& x, std::size_t channels,
                            bool transposed, std::vector<double>& tmp, const Visit& visit)
{
  const std::size_t n = adj.size(), k = C ? C : channels;
  const double keep = 1. - lambda;
  tmp.resize(x.size());
  double fixed_acc[C ? C : 1];
  std::vector<double> dyn(C ? 0 : k); // the neighbours' sum of one vertex
  double* acc = C ? fixed_acc : dyn.data();
  if (!transposed) { // tmp_i = keep x_i + (lambda / d_i) sum_j x_j, then swapped into x
    for (std::size_t i = 0; i < n; ++i) {
      double* out = &tmp[i * k];
      const double* own = &x[i * k];
      const std::size_t d = adj.degree(i);
      if (d == 0) {
        std::copy(own, own + k, out);
        visit(i, out);
        continue;
      }
      std::fill(acc, acc + k, 0.);
      for (std::size_t e = adj.begin[i]; e < adj.begin[i + 1]; ++e) {
        const double* in = &x[adj.nbr[e] * k];
        for (std::size_t c = 0; c < k; ++c) acc[c] += in[c];
      }
      const double w = lambda / double(d);
      for (std::size_t c = 0; c < k; ++c) out[c] = keep * own[c] + w * acc[c];
      visit(i, out);
    }
    x.swap(tmp);
    return;
  }
  // transposed: tmp_j = x_j / d_j first, then in place x_i = keep x_i + lambda sum_j tmp_j
  // (x_i is read only by vertex i itself)
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t d = adj.degree(j);
    const double inv = d ? 1. / double(d) : 0.;
    for (std::size_t c = 0; c < k; ++c) tmp[j * k + c] = x[j * k + c] * inv;
  }
  for (std::size_t i = 0; i < n; ++i) {
    double* own = &x[i * k];
    if (adj.degree(i) == 0) { // an isolated vertex keeps its value
      visit(i, own);
      continue;
    }
    std::fill(acc, acc + k, 0.);
    for (std::size_t e = adj.begin[i]; e < adj.begin[i + 1]; ++e) {
      const double* in = &tmp[adj.nbr[e] * k];
      for (std::size_t c = 0; c < k; ++c) acc[c] += in[c];
    }
    for (std::size_t c = 0; c < k; ++c) own[c] = keep * own[c] + lambda * acc[c];
    visit(i, own);
  }
}

// One uniform ("umbrella") Laplacian step x_i <- x_i + lambda (mean_{j in N(i)} x_j - x_i),
// every vertex at once (the step of attacks.h's laplacian_smooth()); isolated vertices keep
// their value. With `transposed`, the transpose of that step:
// x_i <- (1 - lambda) x_i + lambda sum_{j in N(i)} x_j / deg(j). The neighbours are summed
// first and weighed once per vertex; `tmp` is scratch, `visit` (No_row_visit) sees the new rows.
template <typename Visit = No_row_visit>
void umbrella_step(const Vertex_adjacency& adj, double lambda, std::vector<double>& x, std::size_t channels,
                   bool transposed, std::vector<double>& tmp, const Visit& visit = Visit())
{
  with_channels(channels, [&](auto c) {
    umbrella_step_channels<decltype(c)::value>(adj, lambda, x, channels, transposed, tmp, visit);
  });
}

// One bi-Laplacian step (Linear_filter::bilaplacian) x <- x - lambda P (I - A)^2 x, P the
// diagonal `adj.bilaplacian_scale`, or with `transposed` its transpose
// x <- x - lambda (I - A^T)^2 P x. `a`, `b`, `tmp` are scratch, `visit` (No_row_visit) sees
// the new rows.
template <typename Visit = No_row_visit>
void bilaplacian_step(const Vertex_adjacency& adj, double lambda, std::vector<double>& x, std::size_t channels,
                      bool transposed, std::vector<double>& a, std::vector<double>& b, std::vector<double>& tmp,
                      const Visit& visit = Visit())
{
  const std::size_t n = adj.size();
  a = x;
  if (transposed)
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < channels; ++c) a[i * channels + c] *= lambda * adj.bilaplacian_scale[i];
  for (int pass = 0; pass < 2; ++pass) { // a <- (I - A) a, or (I - A^T) a
    b = a;
    umbrella_step(adj, 1., b, channels, transposed, tmp); // b = A a (A^T a)
    for (std::size_t k = 0; k < a.size(); ++k) a[k] -= b[k];
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < channels; ++c)
      x[i * channels + c] -= transposed ? a[i * channels + c] : lambda * adj.bilaplacian_scale[i] * a[i * channels + c];
    visit(i, &x[i * channels]);
  }
}

// One relaxation step (Linear_filter::relaxation) x <- (1 - lambda) x + lambda R x with the
// rows `r`, or with `transposed` its transpose x <- (1 - lambda) x + lambda R^T x (scattered
// along the rows, then visited in vertex order). `tmp` is scratch, `visit` sees the new rows.
template <std::size_t C, typename Visit>
void relaxation_step_channels(const Sparse_rows& r, double lambda, std::vector<double>& x, std::size_t channels,
                              bool transposed, std::vector<double>& tmp, const Visit& visit)
{ // C channels (0: `channels` at run time, else C == channels)
  const std::size_t n = r.size(), k = C ? C : channels;
  const double keep = 1. - lambda;
  tmp.resize(x.size());
  if (!transposed) {
    for (std::size_t i = 0; i < n; ++i) {
      double* out = &tmp[i * k];
      const double* own = &x[i * k];
      for (std::size_t c = 0; c < k; ++c) out[c] = keep * own[c];
      for (std::size_t e = r.begin[i]; e < r.begin[i + 1]; ++e) {
        const double w = lambda * r.weight[e];
        const double* in = &x[std::size_t(r.col[e]) * k];
        for (std::size_t c = 0; c < k; ++c) out[c] += w * in[c];
      }
      visit(i, out);
    }
  } else {
    for (std::size_t m = 0; m < x.size(); ++m) tmp[m] = keep * x[m];
    for (std::size_t i = 0; i < n; ++i) {
      const double* own = &x[i * k];
      for (std::size_t e = r.begin[i]; e < r.begin[i + 1]; ++e) {
        const double w = lambda * r.weight[e];
        double* out = &tmp[std::size_t(r.col[e]) * k];
        for (std::size_t c = 0; c < k; ++c) out[c] += w * own[c];
      }
    }
    for (std::size_t i = 0; i < n; ++i) visit(i, &tmp[i * k]);
  }
  x.swap(tmp);
}

template <typename Visit = No_row_visit>
void relaxation_step(const Sparse_rows& r, double lambda, std::vector<double>& x, std::size_t channels,
                     bool transposed, std::vector<double>& tmp, const Visit& visit = Visit())
{
  with_channels(channels, [&](auto c) {
    relaxation_step_channels<decltype(c)::value>(r, lambda, x, channels, transposed, tmp, visit);
  });
}

// The scratch of apply_linear_filter(). Kept from one call to the next, it spares each step
// its allocations, and the page faults of fresh memory that come with them for large signals.
struct Filter_workspace {
  std::vector<double> a, b, tmp, kept;
};

// A member's row with detail factor `d` (Linear_filter::detail): `d kept + (1 - d) filtered`,
// into `out` (which may be `filtered`).
inline void mix_detail(double d, const double* kept, const double* filtered, double* out, std::size_t channels)
{
  const double e = 1. - d;
  for (std::size_t c = 0; c < channels; ++c) out[c] = d * kept[c] + e * filtered[c];
}

// Applies `f` (or its transpose) to a `channels`-channel signal, with the scratch `w`; `visit`
// (No_row_visit) sees each vertex's final row, in vertex order, as the last step writes it
// (nothing for the identity). A cotangent filter needs `adj.cotangent`, one with the border
// along the outline or fixed `adj.outline` or `adj.fixed`, a bi-Laplacian one
// `adj.bilaplacian_scale`, a relaxation one `adj.relaxation` (set_weighted_rows()).
template <typename Visit = No_row_visit>
void apply_linear_filter(const Vertex_adjacency& adj, const Linear_filter& f, std::vector<double>& x,
                         std::size_t channels, bool transposed, Filter_workspace& w, const Visit& visit = Visit())
{
  if (f.is_identity()) return;
  if (f.detail != 0.) { // detail x + (1 - detail) F x: F's rows are final only once mixed
    w.kept = x;
    Linear_filter steps = f;
    steps.detail = 0.;
    apply_linear_filter(adj, steps, x, channels, transposed, w);
    for (std::size_t i = 0; i < x.size() / std::max<std::size_t>(channels, 1); ++i) {
      double* row = &x[i * channels];
      mix_detail(f.detail, &w.kept[i * channels], row, row, channels);
      visit(i, row);
    }
    return;
  }
  if (f.family == Linear_filter::relaxation) {
    if (adj.relaxation.size() != adj.size())
      throw Error("cgal_wm: this filter needs the weighted rows of the original");
    for (unsigned s = 0; s + 1 < f.steps; ++s) relaxation_step(adj.relaxation, f.lambda, x, channels, transposed, w.tmp);
    relaxation_step(adj.relaxation, f.lambda, x, channels, transposed, w.tmp, visit);
    return;
  }
  if (f.family == Linear_filter::bilaplacian) {
    if (adj.bilaplacian_scale.size() != adj.size())
      throw Error("cgal_wm: this filter needs the weighted rows of the original");
    for (unsigned s = 0; s + 1 < f.steps; ++s) bilaplacian_step(adj, f.lambda, x, channels, transposed, w.a, w.b, w.tmp);
    bilaplacian_step(adj, f.lambda, x, channels, transposed, w.a, w.b, w.tmp, visit);
    return;
  }
  const bool cot = f.family == Linear_filter::cotangent;
  const Weighted_rows* rows = cot                                     ? &adj.cotangent
                              : f.family == Linear_filter::loop    ? &adj.loop
                              : f.border == Linear_filter::outline ? &adj.outline
                              : f.border == Linear_filter::fixed   ? &adj.fixed
                                                                   : nullptr;
  if (rows && rows->empty() && adj.size() > 0)
    throw Error("cgal_wm: this filter needs the weighted rows of the original");
  auto step = [&](double factor, const auto& see) {
    if (rows) weighted_step(adj, *rows, factor, x, channels, transposed, w.tmp, see);
    else umbrella_step(adj, factor, x, channels, transposed, w.tmp, see);
  };
  for (unsigned s = 0; s < f.steps; ++s) {
    const bool last = s + 1 == f.steps;
    if (f.family != Linear_filter::taubin) {
      if (last) step(f.lambda, visit);
      else step(f.lambda, No_row_visit());
    } else { // one Taubin step is Q_mu P_lambda; its transpose P_lambda^T Q_mu^T
      step(transposed ? f.mu : f.lambda, No_row_visit());
      if (last) step(transposed ? f.lambda : f.mu, visit);
      else step(transposed ? f.lambda : f.mu, No_row_visit());
    }
  }
}

// The same with scratch of its own.
inline void apply_linear_filter(const Vertex_adjacency& adj, const Linear_filter& f, std::vector<double>& x,
                                std::size_t channels, bool transposed = false)
{
  Filter_workspace w;
  apply_linear_filter(adj, f, x, channels, transposed, w);
}

// A filter of the family and the similarity that goes with it: G(H(O)) is the closest such
// image of the original O to the suspect S over the present vertices; `cost` is the sum of
// |S - G(H(O))|^2 there. G is the identity when no similarity is fitted.
struct Filter_fit {
  Linear_filter filter;
  Similarity similarity;
  double cost = 0.;
  unsigned steps_searched = 0; // steps the search of the filter's family took (search_family())
};

// The moments of the pairs (x_i, s_i) over the present vertices that fix the least-squares
// similarity from x onto s and its cost in closed form. x is taken about a point c near the
// vertices, and s through d = s - x - delta, delta a shift near the mean of s - x: then every
// sum, and every term of the cost, is about as small as the residual, so that no digits are
// lost to a large common translation.
struct Frame_moments {
  double n = 0., dd = 0.;                                                     // count, sum of |d|^2
  Eigen::Vector3d sx = Eigen::Vector3d::Zero(), sd = Eigen::Vector3d::Zero(); // sums of x, d
  Eigen::Matrix3d xx = Eigen::Matrix3d::Zero(), dx = Eigen::Matrix3d::Zero(); // sums of x xᵀ, d xᵀ
};

// The sums of Frame_moments, one pair at a time: add() the pairs in vertex order.
class Frame_moment_sums {
public:
  Frame_moment_sums(const Eigen::Vector3d& c, const Eigen::Vector3d& delta)
      : c0(c[0]), c1(c[1]), c2(c[2]), e0(delta[0]), e1(delta[1]), e2(delta[2])
  {
  }
  // The pair (x = p, s = q), each 3 doubles.
  void add(const double* p, const double* q)
  {
    const double x0 = p[0] - c0, x1 = p[1] - c1, x2 = p[2] - c2;
    const double d0 = q[0] - p[0] - e0, d1 = q[1] - p[1] - e1, d2 = q[2] - p[2] - e2;
    n += 1.;
    dd += d0 * d0 + d1 * d1 + d2 * d2;
    sx0 += x0, sx1 += x1, sx2 += x2;
    sd0 += d0, sd1 += d1, sd2 += d2;
    xx00 += x0 * x0, xx01 += x0 * x1, xx02 += x0 * x2, xx11 += x1 * x1, xx12 += x1 * x2, xx22 += x2 * x2;
    dx00 += d0 * x0, dx01 += d0 * x1, dx02 += d0 * x2;
    dx10 += d1 * x0, dx11 += d1 * x1, dx12 += d1 * x2;
    dx20 += d2 * x0, dx21 += d2 * x1, dx22 += d2 * x2;
  }
  Frame_moments moments() const
  {
    Frame_moments m;
    m.n = n;
    m.dd = dd;
    m.sx = Eigen::Vector3d(sx0, sx1, sx2);
    m.sd = Eigen::Vector3d(sd0, sd1, sd2);
    m.xx << xx00, xx01, xx02, xx01, xx11, xx12, xx02, xx12, xx22;
    m.dx << dx00, dx01, dx02, dx10, dx11, dx12, dx20, dx21, dx22;
    return m;
  }

private:
  double c0, c1, c2, e0, e1, e2;
  double n = 0., dd = 0., sx0 = 0., sx1 = 0., sx2 = 0., sd0 = 0., sd1 = 0., sd2 = 0.;
  double xx00 = 0., xx01 = 0., xx02 = 0., xx11 = 0., xx12 = 0., xx22 = 0.;
  double dx00 = 0., dx01 = 0., dx02 = 0., dx10 = 0., dx11 = 0., dx12 = 0., dx20 = 0., dx21 = 0., dx22 = 0.;
};

// One pass over the present vertices of X (3 channels) and S.
inline Frame_moments frame_moments(const std::vector<double>& X, const std::vector<double>& S,
                                   const std::vector<char>& present, const Eigen::Vector3d& c,
                                   const Eigen::Vector3d& delta)
{
  Frame_moment_sums sums(c, delta);
  for (std::size_t i = 0; i < present.size(); ++i)
    if (present[i]) sums.add(&X[3 * i], &S[3 * i]);
  return sums.moments();
}

// The cost sum |s_i - (A x_i + t)|^2 (x, s about c) of x -> A x + t from the moments: with
// E = A - I and u = t - delta it is the sum of |d_i - E x_i - u|^2, expanded.
inline double frame_cost(const Frame_moments& m, const Eigen::Matrix3d& A, const Eigen::Vector3d& u)
{
  const Eigen::Matrix3d E = A - Eigen::Matrix3d::Identity();
  const double c = m.dd - 2. * ((E.array() * m.dx.array()).sum() + m.sd.dot(u)) + (E * m.xx * E.transpose()).trace() +
                   2. * u.dot(E * m.sx) + m.n * u.squaredNorm();
  return std::max(0., c);
}

// fit_frame() below from the moments `m` of the pairs about `c` and `delta`.
inline std::pair<Similarity, double> fit_frame(const Frame_moments& m, bool similarity, const Eigen::Vector3d& c,
                                               const Eigen::Vector3d delta, Eigen::Vector3d* mean_difference = nullptr)
{ // `delta` by value: `mean_difference` may point to the caller's shift
  if (mean_difference) *mean_difference = m.n > 0. ? Eigen::Vector3d(delta + m.sd / m.n) : delta;
  const double identity_cost = frame_cost(m, Eigen::Matrix3d::Identity(), -delta);
  std::pair<Similarity, double> best{Similarity(), identity_cost};
  if (!similarity || m.n < 3.) return best;
  const Eigen::Vector3d mx = m.sx / m.n, my = mx + m.sd / m.n + delta; // about c
  const Eigen::Matrix3d cov = (m.xx + m.dx + delta * m.sx.transpose()) / m.n - my * mx.transpose();
  const double var = m.xx.trace() / m.n - mx.squaredNorm();
  auto [R, scale] = umeyama_rotation_scale(cov, var);
  scale = std::max(scale, std::numeric_limits<double>::min());
  const Eigen::Matrix3d A = scale * R;
  const Eigen::Vector3d u = m.sd / m.n - (A - Eigen::Matrix3d::Identity()) * mx; // t - delta, t about c
  const double cost = frame_cost(m, A, u);
  if (cost < best.second) { // rounding may leave the identity ahead (S = X)
    best.first.rotation = R;
    best.first.scale = scale;
    best.first.translation = u + delta + c - A * c;
    best.second = cost;
  }
  return best;
}

// The least-squares similarity from X onto S over present vertices (the identity when
// `similarity` is false, fewer than 3 vertices are present or it fits as well) and the cost
// it leaves, from one pass and no allocation: Umeyama's fit (as fit_similarity(), scale at
// least the smallest positive double) and its cost in closed form from the moments about `c`
// and `delta` (frame_moments()). With c near the vertices and delta near the mean of S - X
// the cost keeps its digits as long as the similarity moves the vertices by little more than
// the residual (a registered suspect); far from that it may lose some, which can only change
// which of two nearly equal fits is taken and the last digits of the residual reported.
// `mean_difference`, if given, receives the mean of S - X (the best shift for the next,
// similar X).
inline std::pair<Similarity, double> fit_frame(const std::vector<double>& X, const std::vector<double>& S,
                                               const std::vector<char>& present, bool similarity,
                                               const Eigen::Vector3d& c, const Eigen::Vector3d delta,
                                               Eigen::Vector3d* mean_difference = nullptr)
{
  return fit_frame(frame_moments(X, S, present, c, delta), similarity, c, delta, mean_difference);
}

// The mean of S over the present vertices (the origin 0 when none is).
inline Eigen::Vector3d present_mean(const std::vector<double>& S, const std::vector<char>& present)
{
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double n = 0.;
  for (std::size_t i = 0; i < present.size(); ++i)
    if (present[i]) {
      c += Eigen::Vector3d(S[3 * i], S[3 * i + 1], S[3 * i + 2]);
      n += 1.;
    }
  return n > 0. ? Eigen::Vector3d(c / n) : c;
}

// The mean of S - X over the present vertices (0 when none is).
inline Eigen::Vector3d present_mean_difference(const std::vector<double>& X, const std::vector<double>& S,
                                               const std::vector<char>& present)
{
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  double n = 0.;
  for (std::size_t i = 0; i < present.size(); ++i)
    if (present[i]) {
      d += Eigen::Vector3d(S[3 * i] - X[3 * i], S[3 * i + 1] - X[3 * i + 1], S[3 * i + 2] - X[3 * i + 2]);
      n += 1.;
    }
  return n > 0. ? Eigen::Vector3d(d / n) : d;
}

// fit_frame() about the mean of the present vertices of S and the mean of S - X.
inline std::pair<Similarity, double> fit_frame(const std::vector<double>& X, const std::vector<double>& S,
                                               const std::vector<char>& present, bool similarity)
{
  return fit_frame(X, S, present, similarity, present_mean(S, present), present_mean_difference(X, S, present));
}

// Whether two members differ in their detail factor only: then one run of steps serves both.
inline bool same_steps(const Linear_filter& a, const Linear_filter& b)
{
  return a.family == b.family && a.lambda == b.lambda && a.mu == b.mu && a.border == b.border;
}

// Whether a member's search may end, `rises` the steps in a row whose cost exceeded the
// step's before (the last one included): `patience` of them (0: never).
inline bool search_ended(unsigned rises, unsigned patience) { return patience > 0 && rises >= patience; }

// For each of `members` (members of one family that differ in their detail factor only, see
// same_steps()), the first of 1 to `max_steps` steps whose fit (about `centre`, the shift
// starting at `shift0`) costs least; infinite cost if none is finite. The steps are taken
// once for all of them, each member's rows mixed with O's as the step writes them. With
// `patience` > 0 the steps end early once every member's search has ended (search_ended()).
// Every fit's `steps_searched` is the number of steps taken.
inline std::vector<Filter_fit> search_family(const Vertex_adjacency& adj, const std::vector<double>& O,
                                             const std::vector<double>& S, const std::vector<char>& present,
                                             const Linear_filter* members, std::size_t count, unsigned max_steps,
                                             bool similarity, const Eigen::Vector3d& centre,
                                             const Eigen::Vector3d& shift0, unsigned patience = 0)
{
  std::vector<Filter_fit> best(count);
  for (auto& b : best) b.cost = std::numeric_limits<double>::infinity();
  std::vector<double> previous(count, std::numeric_limits<double>::infinity());
  std::vector<unsigned> rises(count, 0);
  Linear_filter step = members[0];
  step.detail = 0.;
  std::vector<double> X = O;
  Filter_workspace work;
  std::vector<Eigen::Vector3d> shift(count, shift0);
  for (unsigned k = 1; k <= max_steps; ++k) {
    std::vector<Frame_moment_sums> sums;
    sums.reserve(count);
    for (std::size_t m = 0; m < count; ++m) sums.emplace_back(centre, shift[m]);
    if (count == 1 && members[0].detail == 0.) { // the common case, kept to its one sum
      Frame_moment_sums& one = sums[0];
      apply_linear_filter(adj, step, X, 3, false, work, [&](std::size_t v, const double* row) {
        if (present[v]) one.add(row, &S[3 * v]);
      }); // one more step
    } else {
      apply_linear_filter(adj, step, X, 3, false, work, [&](std::size_t v, const double* row) {
        if (!present[v]) return;
        for (std::size_t m = 0; m < count; ++m) {
          const double d = members[m].detail;
          if (d == 0.) {
            sums[m].add(row, &S[3 * v]);
            continue;
          }
          double mixed[3];
          mix_detail(d, &O[3 * v], row, mixed, 3);
          sums[m].add(mixed, &S[3 * v]);
        }
      }); // one more step
    }
    bool ended = patience > 0;
    for (std::size_t m = 0; m < count; ++m) {
      auto [g, c] = fit_frame(sums[m].moments(), similarity, centre, shift[m], &shift[m]);
      if (c < best[m].cost) {
        best[m] = {members[m], g, c};
        best[m].filter.steps = k;
      }
      rises[m] = c > previous[m] ? rises[m] + 1 : 0;
      previous[m] = c;
      ended = ended && search_ended(rises[m], patience);
    }
    if (ended || k == max_steps) {
      for (auto& b : best) b.steps_searched = k;
      break;
    }
  }
  return best;
}

// The search for the fit of least cost among the identity and 1 to `max_steps` steps of
// each of `families` (each given with `steps` 1), cut into tasks so that a caller may run
// them beside other work: a task is one family, or a run of neighbouring families that
// differ in their detail factor only (same_steps(), searched together). run(i) searches
// task i and writes only its own results, so the tasks may run in any order and on any
// threads; result(), once every task has run, takes the families in order, a family
// replacing the best so far only when strictly cheaper: the first minimum of the serial
// search over every step of every family (with `patience` > 0, of every step up to where
// each family's search ended, search_ended()). Cost of a task: at most max_steps filter
// steps on 3 channels and as many similarity fits per family, whose moments each step
// gathers as it writes the rows (the same sums, in the same order, as a pass of its own).
// The search keeps references to its arguments.
class Filter_search {
public:
  Filter_search(const Vertex_adjacency& adj, const std::vector<double>& O, const std::vector<double>& S,
                const std::vector<char>& present, const std::vector<Linear_filter>& families, unsigned max_steps,
                bool similarity, unsigned patience = 0)
      : adj_(adj), O_(O), S_(S), present_(present), families_(families), max_steps_(max_steps),
        patience_(patience), similarity_(similarity), per_family_(families.size())
  {
    // one centre for every fit, and as shift the mean difference of the step before: a
    // smoothing step barely moves the mean
    centre_ = present_mean(S, present);
    shift0_ = present_mean_difference(O, S, present);
    std::tie(identity_.similarity, identity_.cost) = fit_frame(O, S, present, similarity, centre_, shift0_);
    for (std::size_t i = 0; i < families.size(); ++i)
      if (i == 0 || !same_steps(families[i - 1], families[i])) first_.push_back(i);
    first_.push_back(families.size());
  }

  // The number of tasks.
  std::size_t size() const { return first_.size() - 1; }

  // Searches task i: the first step of least cost of each of its families.
  void run(std::size_t i)
  {
    const std::size_t b = first_[i], e = first_[i + 1];
    auto fits = search_family(adj_, O_, S_, present_, &families_[b], e - b, max_steps_, similarity_, centre_, shift0_,
                              patience_);
    std::move(fits.begin(), fits.end(), per_family_.begin() + std::ptrdiff_t(b));
  }

  // The fit chosen; every task must have run.
  Filter_fit result() const
  {
    Filter_fit best = identity_;
    for (const Filter_fit& f : per_family_)
      if (f.cost < best.cost) best = f;
    return best;
  }

private:
  const Vertex_adjacency& adj_;
  const std::vector<double>& O_;
  const std::vector<double>& S_;
  const std::vector<char>& present_;
  const std::vector<Linear_filter>& families_;
  unsigned max_steps_, patience_;
  bool similarity_;
  Eigen::Vector3d centre_, shift0_;
  Filter_fit identity_;
  std::vector<Filter_fit> per_family_;
  std::vector<std::size_t> first_; // the first family of each task, then families_.size()
};

// The fit of Filter_search, its families searched on `threads` threads.
inline Filter_fit choose_filter(const Vertex_adjacency& adj, const std::vector<double>& O, const std::vector<double>& S,
                                const std::vector<char>& present, const std::vector<Linear_filter>& families,
                                unsigned max_steps, bool similarity, unsigned threads = 1, unsigned patience = 0)
{
  Filter_search search(adj, O, S, present, families, max_steps, similarity, patience);
  parallel_for(search.size(), threads, [&](std::size_t i) { search.run(i); });
  return search.result();
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_LINEAR_FILTERS_H
