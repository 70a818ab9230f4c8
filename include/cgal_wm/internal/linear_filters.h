// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_LINEAR_FILTERS_H
#define CGAL_WM_INTERNAL_LINEAR_FILTERS_H

// Linear smoothing filters on a fixed connectivity, applied to multi-channel scalar signals
// (`channels` doubles per vertex, vertex-major), and their transposes. The informed detector
// estimates an attacker's low-pass filter from this family and correlates against equally
// filtered references (informed_detection.h).

#include <cgal_wm/internal/indexed_mesh.h>

#include <algorithm>
#include <cstddef>
#include <string>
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

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_LINEAR_FILTERS_H
