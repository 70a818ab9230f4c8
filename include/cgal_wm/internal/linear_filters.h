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
#include <cgal_wm/similarity.h>

#include <algorithm>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace cgal_wm {

// Public (informed_detection.h reports the filter it chose), defined here with its steps.
/// \ingroup cgal_wm_informed
/// A member of the detector's filter family, on the original's connectivity.
struct Linear_filter {
  /// `identity`; `laplacian`: `steps` uniform Laplacian steps of factor `lambda` (the step of
  /// `laplacian_smooth()`); `taubin`: `steps` pairs of such steps with factors `lambda`, `mu`.
  enum Family { identity, laplacian, taubin };
  Family family = identity;
  double lambda = 0.;   ///< first (or only) step factor
  double mu = 0.;       ///< Taubin's second, negative, factor
  unsigned steps = 0;   ///< number of steps (Taubin: of pairs)

  /// e.g. "identity", "laplacian 0.5 x 15", "taubin 0.5/-0.53 x 30".
  std::string description() const
  {
    if (family == identity || steps == 0) return "identity";
    auto num = [](double v) {
      std::string s = std::to_string(v);
      s.erase(s.find_last_not_of('0') + 1);
      if (!s.empty() && s.back() == '.') s.pop_back();
      return s;
    };
    return family == laplacian ? "laplacian " + num(lambda) + " x " + std::to_string(steps)
                               : "taubin " + num(lambda) + "/" + num(mu) + " x " + std::to_string(steps);
  }
};

namespace internal {

// The 1-rings of a triangle mesh given by index triples, as compressed rows: the neighbours
// of vertex i are nbr[begin[i] .. begin[i + 1]), each once.
struct Vertex_adjacency {
  std::vector<std::size_t> begin;
  std::vector<Index> nbr;
  std::size_t size() const { return begin.empty() ? 0 : begin.size() - 1; }
  std::size_t degree(std::size_t i) const { return begin[i + 1] - begin[i]; }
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

// One uniform ("umbrella") Laplacian step x_i <- x_i + lambda (mean_{j in N(i)} x_j - x_i),
// every vertex at once (the step of attacks.h's laplacian_smooth()); isolated vertices keep
// their value. With `transposed`, the transpose of that step:
// x_i <- (1 - lambda) x_i + lambda sum_{j in N(i)} x_j / deg(j).
inline void umbrella_step(const Vertex_adjacency& adj, double lambda, std::vector<double>& x, std::size_t channels,
                          bool transposed, std::vector<double>& tmp)
{
  const std::size_t n = adj.size();
  tmp.assign(x.size(), 0.);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t d = adj.degree(i);
    double* out = &tmp[i * channels];
    const double* own = &x[i * channels];
    if (d == 0) {
      std::copy(own, own + channels, out);
      continue;
    }
    for (std::size_t e = adj.begin[i]; e < adj.begin[i + 1]; ++e) {
      const std::size_t j = adj.nbr[e];
      const double w = transposed ? (adj.degree(j) ? lambda / double(adj.degree(j)) : 0.) : lambda / double(d);
      const double* in = &x[j * channels];
      for (std::size_t c = 0; c < channels; ++c) out[c] += w * in[c];
    }
    for (std::size_t c = 0; c < channels; ++c) out[c] += (1. - lambda) * own[c];
  }
  x.swap(tmp);
}

// Applies `f` (or its transpose) to a `channels`-channel signal.
inline void apply_linear_filter(const Vertex_adjacency& adj, const Linear_filter& f, std::vector<double>& x,
                                std::size_t channels, bool transposed = false)
{
  std::vector<double> tmp;
  for (unsigned s = 0; s < f.steps && f.family != Linear_filter::identity; ++s) {
    if (f.family == Linear_filter::laplacian) {
      umbrella_step(adj, f.lambda, x, channels, transposed, tmp);
    } else { // one Taubin step is Q_mu P_lambda; its transpose P_lambda^T Q_mu^T
      umbrella_step(adj, transposed ? f.mu : f.lambda, x, channels, transposed, tmp);
      umbrella_step(adj, transposed ? f.lambda : f.mu, x, channels, transposed, tmp);
    }
  }
}

// A filter of the family and the similarity that goes with it: G(H(O)) is the closest such
// image of the original O to the suspect S over the present vertices; `cost` is the sum of
// |S - G(H(O))|^2 there. G is the identity when no similarity is fitted.
struct Filter_fit {
  Linear_filter filter;
  Similarity similarity;
  double cost = 0.;
};

// The least-squares similarity from X onto S over present vertices (the identity when
// `similarity` is false, fewer than 3 vertices are present or it fits as well) and the cost
// it leaves.
inline std::pair<Similarity, double> fit_frame(const std::vector<double>& X, const std::vector<double>& S,
                                               const std::vector<char>& present, bool similarity)
{
  std::vector<Eigen::Vector3d> xs, ys;
  for (std::size_t i = 0; i < present.size(); ++i)
    if (present[i]) {
      xs.emplace_back(X[3 * i], X[3 * i + 1], X[3 * i + 2]);
      ys.emplace_back(S[3 * i], S[3 * i + 1], S[3 * i + 2]);
    }
  auto cost_of = [&](const Similarity& g) {
    double c = 0.;
    for (std::size_t i = 0; i < xs.size(); ++i) c += (ys[i] - g(xs[i])).squaredNorm();
    return c;
  };
  std::pair<Similarity, double> best{Similarity(), cost_of(Similarity())};
  if (similarity && xs.size() >= 3) {
    const Similarity g = fit_similarity(xs, ys, std::numeric_limits<double>::min());
    const double c = cost_of(g);
    if (c < best.second) best = {g, c}; // rounding may leave the identity ahead (S = X)
  }
  return best;
}

// The fit of least cost among the identity and 1 to `max_steps` steps of each of `families`
// (each given with `steps` 1). Cost: |families| x max_steps filter steps on 3 channels and as
// many similarity fits (O(N) each).
inline Filter_fit choose_filter(const Vertex_adjacency& adj, const std::vector<double>& O, const std::vector<double>& S,
                                const std::vector<char>& present, const std::vector<Linear_filter>& families,
                                unsigned max_steps, bool similarity)
{
  auto [g0, c0] = fit_frame(O, S, present, similarity);
  Filter_fit best{Linear_filter(), g0, c0};
  for (const Linear_filter& f : families) {
    std::vector<double> X = O;
    for (unsigned k = 1; k <= max_steps; ++k) {
      apply_linear_filter(adj, f, X, 3); // one more step
      auto [g, c] = fit_frame(X, S, present, similarity);
      if (c < best.cost) best = {Linear_filter{f.family, f.lambda, f.mu, k}, g, c};
    }
  }
  return best;
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_LINEAR_FILTERS_H
