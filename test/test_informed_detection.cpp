// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
// The informed detector (docs/algorithm.md §10): the weighted Rademacher tail, the filter
// family, calibration of the p-value on unmarked attacked copies, power on marked ones.

#include "test_util.h"

#include <cgal_wm/attacks.h>
#include <cgal_wm/copy_alignment.h>
#include <cgal_wm/informed_detection.h>
#include <cgal_wm/relaxation.h>
#include <cgal_wm/watermark.h>

#include <atomic>
#include <cmath>
#include <random>
#include <stdexcept>

using test::K;
using test::Mesh;
using test::Point;

namespace {

std::vector<Point> positions_of(const Mesh& m)
{
  const auto p = cgal_wm::get_positions(m);
  return std::vector<Point>(p.begin(), p.end());
}

// Applies a member of the filter family to positions on the connectivity of `pyr`.
std::vector<Point> filtered(const cgal_wm::Mesh_pyramid<K>& pyr, const std::vector<Point>& p,
                            const cgal_wm::Linear_filter& f)
{
  std::vector<double> x, o;
  for (const auto& q : p) x.insert(x.end(), {q.x(), q.y(), q.z()});
  for (const auto& q : pyr.original_positions()) o.insert(o.end(), {q.x(), q.y(), q.z()});
  auto adj = cgal_wm::internal::vertex_adjacency(p.size(), pyr.fine_faces());
  cgal_wm::internal::set_weighted_rows(adj, pyr.fine_faces(), o); // of the original's geometry
  cgal_wm::internal::apply_linear_filter(adj, f, x, 3);
  std::vector<Point> out;
  for (std::size_t i = 0; i < p.size(); ++i) out.emplace_back(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
  return out;
}

// OpenMesh's C1 smoothing (its Jacobi Laplace smoother, uniform weights), written on the
// halfedge mesh from its definition: u = p - mean of the ring for every vertex, then, for a
// vertex neither on the border nor next to it, p -= (u - mean of the ring's u) / (4 d) with
// d = 1 + mean over the ring of 1 / degree.
void openmesh_c1_smooth(Mesh& m, unsigned iterations)
{
  using V = Mesh::Vertex_index;
  std::vector<char> moves(num_vertices(m), 1);
  for (V v : m.vertices())
    if (m.is_border(v, true)) {
      moves[v] = 0;
      for (V w : CGAL::vertices_around_target(m.halfedge(v), m)) moves[w] = 0;
    }
  auto ring_mean = [&](V v, const std::vector<Eigen::Vector3d>& x) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double n = 0.;
    for (V w : CGAL::vertices_around_target(m.halfedge(v), m)) sum += x[w], n += 1.;
    return Eigen::Vector3d(sum / n);
  };
  for (unsigned it = 0; it < iterations; ++it) {
    std::vector<Eigen::Vector3d> p(num_vertices(m)), u(num_vertices(m));
    for (V v : m.vertices()) p[v] = Eigen::Vector3d(m.point(v).x(), m.point(v).y(), m.point(v).z());
    for (V v : m.vertices()) u[v] = p[v] - ring_mean(v, p);
    for (V v : m.vertices()) {
      if (!moves[v]) continue;
      double d = 0., n = 0.;
      for (V w : CGAL::vertices_around_target(m.halfedge(v), m)) d += 1. / double(m.degree(w)), n += 1.;
      const Eigen::Vector3d q = p[v] - 0.25 * (u[v] - ring_mean(v, u)) / (1. + d / n);
      m.point(v) = Point(q.x(), q.y(), q.z());
    }
  }
}

// Each coordinate rounded to one of 2^bits levels across the bounding box's extent on its axis.
std::vector<Point> quantized(const std::vector<Point>& p, int bits)
{
  CGAL::Bbox_3 b;
  for (const auto& q : p) b += q.bbox();
  const double levels = std::exp2(bits) - 1.;
  auto r = [&](double v, double lo, double hi) { return lo + std::round((v - lo) / (hi - lo) * levels) / levels * (hi - lo); };
  std::vector<Point> out;
  for (const auto& q : p)
    out.emplace_back(r(q.x(), b.xmin(), b.xmax()), r(q.y(), b.ymin(), b.ymax()), r(q.z(), b.zmin(), b.zmax()));
  return out;
}

Mesh with_positions(const Mesh& m, const std::vector<Point>& p)
{
  Mesh out = m;
  cgal_wm::set_positions(out, p);
  return out;
}

// 64 bits at a vertex RMS of 1.3e-4: about 1e-4 of the diagonal in surface RMS, the budget at
// which remeshing, other tools' smoothing and subdivision are measured.
cgal_wm::Embedding_options budget_options()
{
  cgal_wm::Embedding_options opt;
  opt.bits = 64;
  opt.target_rms = 1.3e-4;
  return opt;
}

// A shared mesh marked for "owner" at budget_options(), and its informed reference.
struct Marked_at_budget {
  explicit Marked_at_budget(const std::string& name) : m(test::load(name)) {}
  Mesh m;
  cgal_wm::Watermark_embedder<K> e{m, budget_options()};
  cgal_wm::Embedding_result<K> marked = e.embed("owner");
  cgal_wm::Informed_reference<K> ref{e.pyramid(), marked.record};
};

// head so marked, and the alignment of an attacked copy of other connectivity (which must be
// resampled).
struct Marked_head : Marked_at_budget {
  Marked_head() : Marked_at_budget("head") {}
  double diagonal = marked.record.diagonal;

  // `copy` after `attack`, aligned onto the original
  template <typename Attack>
  cgal_wm::Copy_alignment<Point> aligned(Mesh copy, Attack attack) const
  {
    attack(copy);
    auto a = cgal_wm::align_copy(e.pyramid(), m, copy, diagonal);
    REQUIRE(a.resampled);
    REQUIRE(a.suspect_points.size() == std::size_t(vertices(copy).size()));
    return a;
  }
};

// The null on one observation: 1,000 random keys; the rate of p <= 0.01 and the smallest p.
struct Null_run {
  double rate_below_001 = 0.;
  double smallest = 1.;
};

Null_run null_run(const cgal_wm::Watermark_record& record, const cgal_wm::Informed_observation& obs, std::uint64_t seed)
{
  Null_run r;
  std::size_t low = 0;
  cgal_wm::Keyed_generator g(seed);
  const cgal_wm::Rademacher_tail null(obs.y);
  for (int t = 0; t < 1000; ++t) {
    const double pv = cgal_wm::decide_informed(record, obs, null, "random key " + std::to_string(g.next())).p_value;
    low += pv <= 0.01;
    r.smallest = std::min(r.smallest, pv);
  }
  r.rate_below_001 = double(low) / 1000.;
  return r;
}

// `n` draws of sum_k w_k y_k with fair random signs w_k, sorted, and the share of them at or
// above t: the Monte-Carlo reference of the Rademacher tails.
std::vector<double> sorted_random_sums(const std::vector<double>& y, std::size_t n, std::mt19937_64& gen)
{
  std::vector<double> sums(n);
  std::bernoulli_distribution coin;
  for (auto& s : sums) {
    s = 0.;
    for (double v : y) s += coin(gen) ? v : -v;
  }
  std::sort(sums.begin(), sums.end());
  return sums;
}

double share_at_or_above(const std::vector<double>& sorted, double t)
{
  return double(sorted.end() - std::lower_bound(sorted.begin(), sorted.end(), t)) / double(sorted.size());
}

} // namespace

TEST_CASE("weighted Rademacher tails: exact enumeration, bounds above it, Monte-Carlo below them",
          "[statistics][rademacher]")
{
  std::mt19937_64 gen(5);
  std::normal_distribution<double> normal;
  for (std::size_t K : {1u, 2u, 5u, 12u}) {
    std::vector<double> y(K);
    for (auto& v : y) v = normal(gen);
    double total = 0., energy = 0.;
    for (double v : y) total += std::abs(v), energy += v * v;
    // brute-force reference: all 2^K sign patterns
    std::vector<double> sums;
    for (std::size_t m = 0; m < (std::size_t(1) << K); ++m) {
      double s = 0.;
      for (std::size_t k = 0; k < K; ++k) s += ((m >> k) & 1) ? y[k] : -y[k];
      sums.push_back(s);
    }
    double previous = 1.;
    for (double t = -0.5 * total; t <= 1.1 * total; t += total / 37.) {
      const double exact = double(std::count_if(sums.begin(), sums.end(), [&](double s) { return s >= t; })) /
                           double(sums.size());
      INFO("K " << K << " t " << t);
      CHECK(cgal_wm::rademacher_tail_exact(y, t) == Approx(exact).margin(1e-15));
      const double h = cgal_wm::rademacher_tail_hoeffding(y, t), c = cgal_wm::rademacher_tail_chernoff(y, t);
      CHECK(c >= exact);
      CHECK(h >= c * (1. - 1e-12));
      CHECK(c <= previous * (1. + 1e-12)); // non-increasing in t
      previous = c;
      if (t > 0.) CHECK(h == Approx(std::exp(-t * t / (2. * energy))));
    }
    // every sign agreeing: the Chernoff bound is the exact 2^-K, above it 0
    CHECK(cgal_wm::rademacher_tail_chernoff(y, total) == Approx(std::exp2(-double(K))));
    CHECK(cgal_wm::rademacher_tail_chernoff(y, 1.01 * total) == 0.);
  }
  // Monte-Carlo with 250 weights of very unequal sizes: no empirical tail above the bound
  std::vector<double> y(250);
  for (std::size_t k = 0; k < y.size(); ++k) y[k] = std::exp(2. * normal(gen));
  const std::vector<double> sums = sorted_random_sums(y, 200000, gen);
  double sd = 0.;
  for (double v : y) sd += v * v;
  sd = std::sqrt(sd);
  for (double z : {0.5, 1., 2., 3., 3.5}) {
    const double t = z * sd;
    const double freq = share_at_or_above(sums, t);
    const double c = cgal_wm::rademacher_tail_chernoff(y, t);
    INFO("z " << z << ": empirical " << freq << ", Chernoff " << c);
    // 4 binomial standard errors of slack for the sampling error of the empirical tail
    CHECK(freq <= c + 4. * std::sqrt(c * (1. - c) / double(sums.size())));
  }
}

TEST_CASE("weighted Rademacher tails: erasures and degenerate input", "[statistics][rademacher]")
{
  const std::vector<double> y{0.3, -1.2, 0.7, 2.0, -0.1};
  std::vector<double> erased = y;
  erased.insert(erased.begin() + 2, {0., 0., std::numeric_limits<double>::quiet_NaN()});
  for (double t : {0.1, 1., 2.5, 4.}) {
    CHECK(cgal_wm::rademacher_tail_exact(erased, t) == cgal_wm::rademacher_tail_exact(y, t));
    CHECK(cgal_wm::rademacher_tail_chernoff(erased, t) == cgal_wm::rademacher_tail_chernoff(y, t));
    CHECK(cgal_wm::rademacher_tail_hoeffding(erased, t) == cgal_wm::rademacher_tail_hoeffding(y, t));
    CHECK(cgal_wm::rademacher_p_value(erased, t) == cgal_wm::rademacher_tail_exact(y, t));
  }
  const std::vector<double> zeros(40, 0.);
  CHECK(cgal_wm::rademacher_p_value(zeros, 0.) == 1.);
  CHECK(cgal_wm::rademacher_tail_chernoff(zeros, 1.) == 1.);
  CHECK(cgal_wm::rademacher_tail_hoeffding(std::vector<double>(), 1.) == 1.);
  CHECK(cgal_wm::rademacher_tail_chernoff(y, 0.) == 1.);
  CHECK(cgal_wm::rademacher_tail_chernoff(y, -3.) == 1.);
  CHECK_THROWS_AS(cgal_wm::rademacher_tail_exact(std::vector<double>(25, 1.), 1.), cgal_wm::Error);
  // equal weights: the sign test's binomial; 20 weights, T = 20 - 2 * 3 (3 signs wrong)
  const std::vector<double> ones(20, 1.);
  double binom = 0.;
  for (int k = 0; k <= 3; ++k) binom += std::exp(std::lgamma(21.) - std::lgamma(k + 1.) - std::lgamma(21. - k)) / std::exp2(20.);
  CHECK(cgal_wm::rademacher_tail_exact(ones, 14.) == Approx(binom));
}

TEST_CASE("weighted Rademacher tails: the lattice bound lies above the exact tail and close to it",
          "[statistics][rademacher]")
{
  std::mt19937_64 gen(11);
  std::normal_distribution<double> normal;
  // 17 to 22 weights, Gaussian and very unequal: exact enumeration against the lattice's
  // bracket, on a grid of thresholds and at sums the signs reach
  for (std::size_t K : {17u, 19u, 22u}) {
    for (int spread : {0, 1}) {
      std::vector<double> y(K);
      for (auto& v : y) v = spread ? std::exp(1.5 * normal(gen)) * (normal(gen) < 0. ? -1. : 1.) : normal(gen);
      const cgal_wm::Rademacher_tail tail(y);
      REQUIRE(tail.has_lattice());
      REQUIRE(tail.weights() == K);
      double total = 0.;
      for (double v : y) total += std::abs(v);
      std::vector<double> thresholds;
      for (double t = -0.2 * total; t <= 1.05 * total; t += total / 53.) thresholds.push_back(t);
      std::bernoulli_distribution coin;
      for (int r = 0; r < 20; ++r) {
        double s = 0.;
        for (double v : y) s += coin(gen) ? v : -v;
        thresholds.push_back(s);
      }
      for (double t : thresholds) {
        const double exact = cgal_wm::rademacher_tail_exact(y, t);
        INFO("K " << K << " spread " << spread << " t " << t << ": exact " << exact << ", lattice ["
                  << tail.lattice_lower_bound(t) << ", " << tail.lattice_bound(t) << "]");
        CHECK(tail.lattice_bound(t) >= exact);
        CHECK(tail.lattice_lower_bound(t) <= exact);
        CHECK(tail.p_value(t) >= exact);
        CHECK(tail.p_value(t) == std::min(tail.lattice_bound(t), cgal_wm::rademacher_tail_chernoff(y, t)));
        CHECK(tail.p_value(t) == cgal_wm::rademacher_p_value(y, t));
      }
    }
  }
  // equal weights: the sign test's binomial, which the lattice bound holds exactly; 40 weights,
  // T = 40 - 2 j (j signs wrong)
  {
    const std::vector<double> ones(40, 1.);
    const cgal_wm::Rademacher_tail tail(ones);
    double binom = 0.;
    for (int j = 0; j <= 10; ++j) {
      binom += std::exp(std::lgamma(41.) - std::lgamma(j + 1.) - std::lgamma(41. - j)) / std::exp2(40.);
      INFO("j " << j);
      CHECK(tail.lattice_bound(40. - 2. * j) == Approx(binom).epsilon(1e-9));
      // the lower bound rounds the threshold up, past the atom at t itself
      CHECK(tail.lattice_lower_bound(40. - 2. * j) <= binom);
    }
  }
  // 250 Gaussian weights (the informed detector's usual count): the bracket is narrow where
  // decisions are made, and the p-value a tenth of the Chernoff bound there
  std::vector<double> y(250);
  for (auto& v : y) v = normal(gen);
  double sd = 0.;
  for (double v : y) sd += v * v;
  sd = std::sqrt(sd);
  const cgal_wm::Rademacher_tail tail(y);
  REQUIRE(tail.has_lattice());
  for (double z : {3., 4., 5., 6.}) {
    const double t = z * sd, c = cgal_wm::rademacher_tail_chernoff(y, t);
    INFO("z " << z << ": lattice [" << tail.lattice_lower_bound(t) << ", " << tail.lattice_bound(t) << "], Chernoff "
              << c);
    CHECK(tail.lattice_bound(t) <= 1.5 * tail.lattice_lower_bound(t));
    CHECK(tail.p_value(t) <= c / 5.);
  }
  // very unequal weights, and a lattice too small for the default step: still above the
  // Monte-Carlo tail, and above the lower bound of the full lattice
  for (auto& v : y) v = std::exp(2. * normal(gen));
  const cgal_wm::Rademacher_tail wide(y), coarse(y, 4000);
  REQUIRE(coarse.lattice_step() > wide.lattice_step());
  const std::vector<double> sums = sorted_random_sums(y, 200000, gen);
  sd = 0.;
  for (double v : y) sd += v * v;
  sd = std::sqrt(sd);
  for (double z : {0.5, 1., 2., 3., 3.5}) {
    const double t = z * sd, freq = share_at_or_above(sums, t);
    INFO("z " << z << ": empirical " << freq << ", lattice " << wide.lattice_bound(t) << ", coarse "
              << coarse.lattice_bound(t));
    for (double b : {wide.p_value(t), coarse.p_value(t)})
      CHECK(freq <= b + 4. * std::sqrt(b * (1. - b) / double(sums.size())));
    CHECK(coarse.lattice_bound(t) >= wide.lattice_lower_bound(t));
  }
  // the lattice is built on the weights divided by the largest: scaled by 2^-1000 or 2^1000
  // (exactly, as powers of two), every bound is the same
  for (double f : {std::ldexp(1., -1000), std::ldexp(1., 1000)}) {
    std::vector<double> scaled = y;
    for (auto& v : scaled) v *= f;
    const cgal_wm::Rademacher_tail far(scaled);
    REQUIRE(far.has_lattice());
    for (double z : {1., 3., 5.}) {
      INFO("factor " << f << ", z " << z);
      CHECK(far.lattice_bound(z * sd * f) == wide.lattice_bound(z * sd));
      CHECK(far.p_value(z * sd * f) == wide.p_value(z * sd));
    }
  }
  // above 1000 weights no lattice: the Chernoff bound
  std::vector<double> many(1001);
  for (auto& v : many) v = normal(gen);
  const cgal_wm::Rademacher_tail big(many);
  CHECK_FALSE(big.has_lattice());
  CHECK(big.p_value(80.) == cgal_wm::rademacher_tail_chernoff(many, 80.));
  // at most 16 weights: the exact tail
  const std::vector<double> few{0.3, -1.2, 0.7, 2.0, -0.1, 0.05, 1.5};
  const cgal_wm::Rademacher_tail small(few);
  CHECK_FALSE(small.has_lattice());
  for (double t : {-1., 0.2, 1., 2.5, 4., 5.85, 6.})
    CHECK(small.p_value(t) == cgal_wm::rademacher_tail_exact(few, t));
}

TEST_CASE("the filter family: transposes, the attack's Laplacian, recovery of the attacker's filter",
          "[informed]")
{
  const Mesh m = test::load("head");
  const cgal_wm::Watermark_embedder<K> e(m);
  const auto marked = e.embed("owner");
  auto adj = cgal_wm::internal::vertex_adjacency(num_vertices(m), e.pyramid().fine_faces());
  std::vector<double> xyz;
  for (const auto& q : positions_of(m)) xyz.insert(xyz.end(), {q.x(), q.y(), q.z()});
  cgal_wm::internal::set_weighted_rows(adj, e.pyramid().fine_faces(), xyz);
  // head has a border: its rows move along the outline; every row is normalised
  std::size_t border = 0;
  for (std::size_t i = 0; i < adj.size(); ++i) {
    double sum = 0., uniform = 0.;
    for (std::size_t k = adj.begin[i]; k < adj.begin[i + 1]; ++k) {
      sum += adj.cotangent.weight[k];
      uniform += adj.outline.weight[k];
    }
    CHECK(sum == Approx(1.).epsilon(1e-12));
    CHECK(uniform == Approx(1.).epsilon(1e-12));
    const bool inside = adj.outline.scale[i] == 1.;
    CHECK(adj.fixed.scale[i] == (inside ? 1. : 0.));
    CHECK(adj.cotangent.scale[i] == (inside ? 1. : 0.5));
    if (!inside) CHECK(adj.outline.scale[i] == 2. / 3.);
    border += !inside;
  }
  CHECK(border > 0);
  std::mt19937_64 gen(1);
  std::normal_distribution<double> normal;
  std::vector<double> x(adj.size()), y(adj.size());
  for (auto& v : x) v = normal(gen);
  for (auto& v : y) v = normal(gen);
  for (const cgal_wm::Linear_filter f : {cgal_wm::Linear_filter{cgal_wm::Linear_filter::laplacian, 0.3, 0., 7},
                                         cgal_wm::Linear_filter{cgal_wm::Linear_filter::taubin, 0.5, -0.53, 5},
                                         cgal_wm::Linear_filter{cgal_wm::Linear_filter::cotangent, 0.9, 0., 3},
                                         cgal_wm::Linear_filter{cgal_wm::Linear_filter::taubin, 0.5, -0.53, 5,
                                                                cgal_wm::Linear_filter::outline},
                                         cgal_wm::Linear_filter{cgal_wm::Linear_filter::laplacian, 0.5, 0., 4,
                                                                cgal_wm::Linear_filter::fixed},
                                         cgal_wm::Linear_filter{cgal_wm::Linear_filter::bilaplacian, 0.25, 0., 3},
                                         cgal_wm::Linear_filter{cgal_wm::Linear_filter::relaxation, 0.5, 0., 4},
                                         cgal_wm::Linear_filter{cgal_wm::Linear_filter::relaxation, 0.5, 0., 4,
                                                                cgal_wm::Linear_filter::ring, 2.},
                                         cgal_wm::Linear_filter{cgal_wm::Linear_filter::laplacian, 0.3, 0., 2,
                                                                cgal_wm::Linear_filter::ring, -0.5}}) {
    auto hx = x, hty = y;
    cgal_wm::internal::apply_linear_filter(adj, f, hx, 1);
    cgal_wm::internal::apply_linear_filter(adj, f, hty, 1, true);
    double a = 0., b = 0.;
    for (std::size_t i = 0; i < x.size(); ++i) a += hx[i] * y[i], b += x[i] * hty[i];
    CHECK(a == Approx(b).epsilon(1e-12));
    // The filter search takes each fit's moments from the rows as the last step writes them:
    // every row once, in vertex order, final, on a reused workspace; the same fit bit for bit.
    std::vector<double> x3(3 * adj.size()), s3(3 * adj.size());
    for (auto& v : x3) v = normal(gen);
    for (auto& v : s3) v = normal(gen);
    std::vector<char> present(adj.size(), 1);
    for (std::size_t i = 0; i < present.size(); i += 5) present[i] = 0;
    const Eigen::Vector3d centre(0.1, -0.2, 0.3), shift(0.01, 0.02, -0.03);
    cgal_wm::internal::Filter_workspace work;
    for (int round = 0; round < 2; ++round) {
      auto whole = x3, seen = x3;
      cgal_wm::internal::apply_linear_filter(adj, f, whole, 3);
      std::vector<double> rows(x3.size(), std::nan(""));
      std::size_t next = 0;
      bool in_order = true;
      cgal_wm::internal::Frame_moment_sums sums(centre, shift);
      cgal_wm::internal::apply_linear_filter(adj, f, seen, 3, false, work, [&](std::size_t v, const double* row) {
        in_order = in_order && v == next++;
        std::copy(row, row + 3, rows.begin() + std::ptrdiff_t(3 * v));
        if (present[v]) sums.add(row, &s3[3 * v]);
      });
      CHECK(in_order);
      CHECK(next == adj.size());
      CHECK(seen == whole);
      CHECK(rows == whole);
      const auto fused = cgal_wm::internal::fit_frame(sums.moments(), true, centre, shift);
      const auto pass = cgal_wm::internal::fit_frame(whole, s3, present, true, centre, shift);
      CHECK(fused.second == pass.second);
      CHECK(fused.first.rotation == pass.first.rotation);
      CHECK(fused.first.translation == pass.first.translation);
      CHECK(fused.first.scale == pass.first.scale);
      x3.swap(s3);
    }
  }
  // the family's Laplacian is laplacian_smooth()
  Mesh smooth = with_positions(m, marked.positions);
  cgal_wm::laplacian_smooth(smooth, 0.5, 15);
  const auto family = filtered(e.pyramid(), marked.positions, {cgal_wm::Linear_filter::laplacian, 0.5, 0., 15});
  CHECK(test::max_distance(family, positions_of(smooth)) < 1e-12 * test::diagonal(m));
  // one step of the family's cotangent filter is one step of cotangent_smooth() (the attack
  // recomputes its weights before every further step; the filter keeps the original's)
  Mesh cot = m;
  cgal_wm::cotangent_smooth(cot, 0.9, 1);
  CHECK(test::max_distance(filtered(e.pyramid(), positions_of(m), {cgal_wm::Linear_filter::cotangent, 0.9, 0., 1}),
                           positions_of(cot)) < 1e-12 * test::diagonal(m));
  // the bi-Laplacian filter is OpenMesh's C1 smoothing (head has a border: its ring stays)
  Mesh c1 = m;
  openmesh_c1_smooth(c1, 10);
  const auto bilaplacian = filtered(e.pyramid(), positions_of(m), {cgal_wm::Linear_filter::bilaplacian, 0.25, 0., 10});
  CHECK(test::max_distance(bilaplacian, positions_of(c1)) < 1e-12 * test::diagonal(m));
  CHECK(test::max_distance(bilaplacian, positions_of(m)) > 1e-4 * test::diagonal(m));
  // one relaxation step is one step of relaxation_filter(), filtering and enhancement (the
  // attack recomputes the weights before every further step; the filter keeps the original's)
  for (const double factor : {0., 2.}) {
    Mesh relaxed = m;
    cgal_wm::relaxation_filter(relaxed, 1, factor);
    const auto member = filtered(e.pyramid(), positions_of(m),
                                 {cgal_wm::Linear_filter::relaxation, 0.5, 0., 1, cgal_wm::Linear_filter::ring, factor});
    CHECK(test::max_distance(member, positions_of(relaxed)) < 1e-12 * test::diagonal(m));
    CHECK(test::max_distance(member, positions_of(m)) > 1e-4 * test::diagonal(m));
  }
  // the detector finds the attacker's filter when it is in the family
  const cgal_wm::Informed_reference<K> ref(e.pyramid(), marked.record);
  auto obs = cgal_wm::observe_informed(ref, positions_of(smooth));
  CHECK(obs.filter.description() == "laplacian 0.5 x 15");
  Mesh cot3 = with_positions(m, marked.positions);
  cgal_wm::cotangent_smooth(cot3, 0.9, 3);
  obs = cgal_wm::observe_informed(ref, positions_of(cot3));
  CHECK(obs.filter.description() == "cotangent 0.9 x 3");
  const auto taubin = filtered(e.pyramid(), positions_of(m), {cgal_wm::Linear_filter::taubin, 0.5, -0.53, 30});
  obs = cgal_wm::observe_informed(ref, taubin);
  CHECK(obs.filter.description() == "taubin 0.5/-0.53 x 30");
  INFO("residual " << obs.residual_rms);
  CHECK(obs.residual_rms < 1e-12);
  for (const double factor : {0., 2.}) { // the paper's single-resolution attacks, 15 steps
    const auto relaxed = filtered(e.pyramid(), positions_of(m),
                                  {cgal_wm::Linear_filter::relaxation, 0.5, 0., 15, cgal_wm::Linear_filter::ring, factor});
    obs = cgal_wm::observe_informed(ref, relaxed);
    CHECK(obs.filter.description() == (factor == 0. ? "relaxation 0.5 x 15" : "relaxation 0.5 x 15, details x 2"));
    CHECK(obs.residual_rms < 1e-12);
    // members that differ in their detail factor only are searched as one task, from one run
    // of steps: each member's fit is the one of a search of its own, bit for bit
    using F = cgal_wm::Linear_filter;
    const std::vector<F> both = {F{F::relaxation, 0.5, 0., 1}, F{F::relaxation, 0.5, 0., 1, F::ring, 2.}};
    std::vector<double> S, O = ref.original();
    for (const auto& q : relaxed) S.insert(S.end(), {q.x(), q.y(), q.z()});
    const std::vector<char> present(relaxed.size(), 1);
    cgal_wm::internal::Filter_search together(ref.adjacency(), O, S, present, both, 20, true);
    CHECK(together.size() == 1);
    together.run(0);
    const auto fit = together.result();
    const std::vector<F> alone_family = {both[factor == 0. ? 0 : 1]};
    const auto alone = cgal_wm::internal::choose_filter(ref.adjacency(), O, S, present, alone_family, 20, true);
    CHECK(fit.filter.description() == alone.filter.description());
    CHECK(fit.cost == alone.cost);
    CHECK(fit.similarity.rotation == alone.similarity.rotation);
    CHECK(fit.similarity.scale == alone.similarity.scale);
  }
  CHECK(cgal_wm::observe_informed(ref, marked.positions).filter.description() == "identity");
  {
    // a family's search ends `search_patience` steps after its cost starts to rise, with the
    // fit of the search over every step
    using F = cgal_wm::Linear_filter;
    const unsigned patience = cgal_wm::Informed_detection_options::default_search_patience;
    REQUIRE(cgal_wm::Informed_detection_options().search_patience == patience);
    REQUIRE(patience > 0);
    const std::vector<char> present(ref.vertex_count(), 1);
    const std::vector<double>& O = ref.original();
    const auto smoothed = positions_of(smooth);
    for (const auto* copy : {&marked.positions, &smoothed}) {
      std::vector<double> S;
      for (const auto& q : *copy) S.insert(S.end(), {q.x(), q.y(), q.z()});
      const Eigen::Vector3d centre = cgal_wm::internal::present_mean(S, present);
      const Eigen::Vector3d shift = cgal_wm::internal::present_mean_difference(O, S, present);
      const F family{F::laplacian, 0.5, 0., 1};
      const auto every = cgal_wm::internal::search_family(ref.adjacency(), O, S, present, &family, 1, 60, true, centre, shift);
      const auto ended =
          cgal_wm::internal::search_family(ref.adjacency(), O, S, present, &family, 1, 60, true, centre, shift, patience);
      INFO((copy == &marked.positions ? "the marked copy" : "laplacian 0.5 x 15"));
      CHECK(every[0].steps_searched == 60);
      CHECK(ended[0].filter.steps == every[0].filter.steps);
      CHECK(ended[0].cost == every[0].cost);
      CHECK(ended[0].steps_searched == every[0].filter.steps + patience);
      CHECK(every[0].filter.steps == (copy == &marked.positions ? 1u : 15u));
    }
  }
  // bad input
  CHECK_THROWS_AS(cgal_wm::observe_informed(ref, std::vector<Point>(10)), cgal_wm::Mismatch_error);
  const Mesh other = test::load("elephant");
  const cgal_wm::Watermark_embedder<K> eo(other);
  CHECK_THROWS_AS(cgal_wm::Informed_reference<K>(eo.pyramid(), marked.record), cgal_wm::Record_error);
}

TEST_CASE("informed detection: the marked copy, wrong keys, the unmarked original, erasures", "[informed]")
{
  const Mesh m = test::load("elephant");
  const cgal_wm::Watermark_embedder<K> e(m);
  const auto marked = e.embed_message("owner", "ACME");
  const cgal_wm::Informed_reference<K> ref(e.pyramid(), marked.record);
  const auto r = cgal_wm::detect_informed(ref, marked.positions, "owner");
  INFO("T " << r.statistic << " z " << r.z << " p " << r.p_value);
  CHECK(r.detected);
  CHECK(r.p_value < 1e-20);
  CHECK(r.filter.family == cgal_wm::Linear_filter::identity);
  CHECK(r.message_valid);
  CHECK(r.message == "ACME");
  CHECK(r.bits == marked.record.bits);
  CHECK_FALSE(cgal_wm::detect_informed(ref, marked.positions, "someone else").detected);
  // the unmarked original: nothing differs from the reference, every y_k is 0, p = 1
  const auto plain = cgal_wm::detect_informed(ref, positions_of(m), "owner");
  CHECK(plain.p_value == 1.);
  CHECK(plain.erased == marked.record.bits);
  CHECK_FALSE(plain.message_valid);
  // a region missing: fewer y_k, still detected; the one-shot overload agrees
  std::vector<char> missing(num_vertices(m), 0);
  double mean_x = 0.;
  for (const auto& p : marked.positions) mean_x += p.x() / double(marked.positions.size());
  for (std::size_t i = 0; i < missing.size(); ++i) missing[i] = marked.positions[i].x() > mean_x;
  const auto part = cgal_wm::detect_informed(e.pyramid(), marked.record, "owner", marked.positions, &missing);
  INFO("with erasures: " << part.erased << " erased, z " << part.z);
  CHECK(part.erased > 0);
  CHECK(part.detected);
  CHECK(part.statistic == Approx(cgal_wm::detect_informed(ref, marked.positions, "owner", &missing).statistic));
  // a null tail prepared once decides as the overload that builds it, and one of other values
  // is refused
  const auto obs = cgal_wm::observe_informed(ref, marked.positions, &missing);
  const cgal_wm::Rademacher_tail null(obs.y);
  for (const std::string key : {"owner", "someone else", "a third"})
    CHECK(cgal_wm::decide_informed(marked.record, obs, null, key).p_value ==
          cgal_wm::decide_informed(marked.record, obs, key).p_value);
  CHECK_THROWS_AS(cgal_wm::decide_informed(marked.record, obs, cgal_wm::Rademacher_tail(std::vector<double>{1., 2.}), "owner"),
                  cgal_wm::Mismatch_error);
}

TEST_CASE("informed detection is calibrated on unmarked attacked copies (1,000 keys each)", "[informed][calibration]")
{
  const Mesh m = test::load("head");
  const cgal_wm::Watermark_embedder<K> e(m);
  const auto marked = e.embed("owner");
  const cgal_wm::Informed_reference<K> ref(e.pyramid(), marked.record);
  const auto o = positions_of(m);
  std::vector<std::pair<std::string, std::vector<Point>>> copies;
  copies.emplace_back("original", o);
  Mesh noisy = m;
  cgal_wm::add_uniform_noise(noisy, 0.0045, 11);
  copies.emplace_back("noise 0.45%", positions_of(noisy));
  Mesh lap = m;
  cgal_wm::laplacian_smooth(lap, 0.5, 15);
  copies.emplace_back("laplacian 0.5 x 15", positions_of(lap));
  Mesh relaxed = m; // in the family only roughly (the attack recomputes its weights every sweep)
  cgal_wm::relax_mesh(relaxed, CGAL::parameters::number_of_iterations(15));
  copies.emplace_back("15 relaxation sweeps", positions_of(relaxed));
  copies.emplace_back("taubin 10 + noise", filtered(e.pyramid(), positions_of(noisy), {cgal_wm::Linear_filter::taubin, 0.5, -0.53, 10}));
  copies.emplace_back("7-bit quantization", quantized(o, 7));
  Mesh cot = m;
  cgal_wm::cotangent_smooth(cot, 0.9, 3);
  copies.emplace_back("cotangent 0.9 x 3", positions_of(cot));
  copies.emplace_back("laplacian 0.5 x 10, border fixed",
                      filtered(e.pyramid(), o, {cgal_wm::Linear_filter::laplacian, 0.5, 0., 10, cgal_wm::Linear_filter::fixed}));
  Mesh c1 = noisy; // OpenMesh's bi-Laplacian of a noised copy
  openmesh_c1_smooth(c1, 10);
  copies.emplace_back("noise 0.45%, bi-laplacian x 10", positions_of(c1));
  Mesh marked_noisy = with_positions(m, marked.positions); // the null of a wrong key on a marked copy
  cgal_wm::add_uniform_noise(marked_noisy, 0.002, 12);
  copies.emplace_back("marked, noise 0.2%, other keys", positions_of(marked_noisy));
  for (const auto& [name, p] : copies) {
    const auto obs = cgal_wm::observe_informed(ref, p);
    const auto null = null_run(marked.record, obs, 2027);
    INFO(name << " (filter " << obs.filter.description() << "): rate of p <= 0.01 " << null.rate_below_001
              << ", smallest p " << null.smallest);
    CHECK(null.rate_below_001 <= 0.02);
    CHECK(null.smallest > 1e-6);
  }
}

TEST_CASE("noise-adaptive weights: the decorrelating values where the mark dominates, the matched filter where "
          "no strength is left above the noise",
          "[informed][weights]")
{
  // a small system: V positive definite, a > 0
  const Eigen::Index n = 6;
  Eigen::MatrixXd R(n, n);
  Eigen::VectorXd e(n), a(n);
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(-1., 1.);
  for (Eigen::Index i = 0; i < n; ++i) {
    e[i] = u(g);
    a[i] = 1. + 0.5 * u(g);
    for (Eigen::Index j = 0; j < n; ++j) R(i, j) = u(g);
  }
  const Eigen::MatrixXd V = R * R.transpose() + 0.5 * Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd matched = a.cwiseProduct(V.ldlt().solve(e));
  // no noise: a_k e_k / V_kk
  const Eigen::VectorXd high = cgal_wm::internal::noise_adaptive_values(V, e, a, 0.);
  for (Eigen::Index k = 0; k < n; ++k) CHECK(high[k] == Approx(a[k] * e[k] / V(k, k)).epsilon(1e-9));
  // the estimates hold no more than the noise: the matched filter A V^-1 e
  const Eigen::VectorXd low = cgal_wm::internal::noise_adaptive_values(V, e, a, 10. * e.dot(V.ldlt().solve(e)));
  for (Eigen::Index k = 0; k < n; ++k) CHECK(low[k] == Approx(matched[k]).epsilon(1e-9));
  // in between: u = (Q + l I)^-1 A V^-1 e over its precision, l = noise / t^2 with t^2 the
  // energy beyond the noise per unit of tr Q (Q = A V^-1 A)
  const Eigen::MatrixXd Vi = V.inverse(), Q = a.asDiagonal() * Vi * a.asDiagonal();
  const double energy = e.dot(Vi * e), noise = 0.05 * energy;
  const double l = noise / ((energy - double(n) * noise) / Q.trace());
  const Eigen::MatrixXd P = (Q + l * Eigen::MatrixXd::Identity(n, n)).inverse();
  const Eigen::VectorXd uv = P * matched;
  const Eigen::VectorXd mid = cgal_wm::internal::noise_adaptive_values(V, e, a, noise);
  for (Eigen::Index k = 0; k < n; ++k) CHECK(mid[k] == Approx(uv[k] / P(k, k)).epsilon(1e-9));

  // a marked copy: the weights change nothing where nothing but the mark is left, and gain
  // where noise covers it (camel at a vertex RMS of 1e-4)
  const Mesh m = test::load("camel");
  cgal_wm::Embedding_options opt;
  opt.target_rms = 1e-4;
  const cgal_wm::Watermark_embedder<K> em(m, opt);
  const auto marked = em.embed("owner");
  const cgal_wm::Informed_reference<K> ref(em.pyramid(), marked.record);
  cgal_wm::Informed_detection_options plain;
  plain.adapt_to_noise = false;
  // the residual limit trims the mark's own peaks, which leaves a little the fit calls noise:
  // off for this comparison of the weights alone
  cgal_wm::Informed_detection_options unlimited, plain_unlimited = plain;
  unlimited.residual_clip = plain_unlimited.residual_clip = 0.;
  const auto adaptive = cgal_wm::observe_informed(ref, marked.positions, nullptr, unlimited);
  const auto decorrelating = cgal_wm::observe_informed(ref, marked.positions, nullptr, plain_unlimited);
  double largest = 0., worst = 0.;
  for (std::size_t k = 0; k < adaptive.y.size(); ++k) {
    largest = std::max(largest, std::abs(decorrelating.y[k]));
    worst = std::max(worst, std::abs(adaptive.y[k] - decorrelating.y[k]));
  }
  INFO("unattacked: largest change " << worst << " of " << largest);
  CHECK(worst <= 1e-3 * largest);
  double gain = 0.;
  std::size_t detected_adaptive = 0, detected_decorrelating = 0;
  std::vector<std::vector<Point>> copies{quantized(marked.positions, 8), quantized(marked.positions, 7)};
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Mesh noisy = with_positions(m, marked.positions);
    cgal_wm::add_uniform_noise(noisy, 0.0025, seed);
    copies.push_back(positions_of(noisy));
  }
  for (const auto& p : copies) {
    const auto ra = cgal_wm::detect_informed(ref, p, "owner");
    const auto rd = cgal_wm::detect_informed(ref, p, "owner", nullptr, plain);
    INFO("z " << ra.z << " against " << rd.z);
    gain += ra.z - rd.z;
    detected_adaptive += ra.detected;
    detected_decorrelating += rd.detected;
    CHECK_FALSE(cgal_wm::detect_informed(ref, p, "someone else").detected);
  }
  INFO("mean gain in z " << gain / double(copies.size()) << "; detected " << detected_adaptive << " against "
                         << detected_decorrelating << " of " << copies.size());
  CHECK(gain > 0.);
  CHECK(detected_adaptive >= detected_decorrelating);
}

TEST_CASE("informed detection finds marks the sign test loses (noise, Laplacian, Taubin, quantization, "
          "cotangent smoothing)",
          "[informed][power]")
{
  for (const std::string name : {"fandisk", "camel"}) {
    const Mesh m = test::load(name);
    const cgal_wm::Watermark_embedder<K> e(m);
    const auto marked = e.embed_message("owner", "ACME");
    const cgal_wm::Watermark_detector<K> sign(m, marked.record);
    const cgal_wm::Informed_reference<K> ref(e.pyramid(), marked.record);
    Mesh noisy = with_positions(m, marked.positions), lap = noisy, cot = noisy;
    cgal_wm::add_uniform_noise(noisy, 0.0045, 21);
    cgal_wm::laplacian_smooth(lap, 0.5, 15);
    cgal_wm::cotangent_smooth(cot, 0.9, 3);
    const std::vector<std::pair<std::string, std::vector<Point>>> attacked{
        {"noise 0.45%", positions_of(noisy)},
        {"laplacian 0.5 x 15", positions_of(lap)},
        {"taubin 30", filtered(e.pyramid(), marked.positions, {cgal_wm::Linear_filter::taubin, 0.5, -0.53, 30})},
        {"7-bit quantization", quantized(marked.positions, 7)},
        {"cotangent 0.9 x 3", positions_of(cot)}};
    for (const auto& [attack, p] : attacked) {
      const auto s = sign.detect(p, "owner");
      const auto r = cgal_wm::detect_informed(ref, p, "owner");
      INFO(name << ", " << attack << ": sign test corr " << s.correlation << " p " << s.p_value << "; informed z "
                << r.z << " p " << r.p_value << " (" << r.filter.description() << "), message "
                << (r.message_valid ? r.message : "unreadable"));
      CHECK(r.p_value <= 1e-6);
      CHECK((r.message_valid ? r.message == "ACME" : r.message.empty()));
    }
  }
}

TEST_CASE("smoothing with other border rules, at a surface RMS of about 1e-4: cotangent smoothing, Taubin "
          "with VCG's border, a Laplacian with the border fixed, OpenMesh's bi-Laplacian",
          "[informed][power]")
{
  using F = cgal_wm::Linear_filter;
  for (const std::string name : {"head", "camel"}) { // head has a border, camel none
    const Marked_at_budget h(name);
    const auto& [m, e, marked, ref] = h;
    Mesh cot = with_positions(m, marked.positions), c1 = with_positions(m, marked.positions);
    cgal_wm::cotangent_smooth(cot, 0.9, 3);
    openmesh_c1_smooth(c1, 10);
    // the copy and the filter expected (on a mesh without a border, the rules coincide)
    const bool border = name == "head";
    const std::vector<std::pair<std::vector<Point>, F>> copies{
        {positions_of(cot), F{F::cotangent, 0.9, 0., 3}},
        {filtered(e.pyramid(), marked.positions, F{F::taubin, 0.5, -0.53, 30, F::outline}),
         F{F::taubin, 0.5, -0.53, 30, F::outline}},
        {filtered(e.pyramid(), marked.positions, F{F::laplacian, 0.5, 0., 10, F::fixed}),
         F{F::laplacian, 0.5, 0., 10, F::fixed}},
        {positions_of(c1), F{F::bilaplacian, 0.25, 0., 10}}};
    for (const auto& [p, expected] : copies) {
      const auto r = cgal_wm::detect_informed(ref, p, "owner");
      cgal_wm::Informed_detection_options without; // the family without these filters
      without.cotangent_lambdas.clear();
      without.taubin_outline = false;
      without.fixed_border_lambdas.clear();
      without.bilaplacian = false;
      const auto before = cgal_wm::detect_informed(ref, p, "owner", nullptr, without);
      INFO(name << ": z " << r.z << " p " << r.p_value << " (" << r.filter.description() << "); without them z "
                << before.z << " p " << before.p_value << " (" << before.filter.description() << ")");
      if (border) {
        CHECK(r.filter.description() == expected.description());
      } else { // rounding decides between rules that coincide
        CHECK(r.filter.family == expected.family);
        CHECK(r.filter.lambda == expected.lambda);
        CHECK(r.filter.steps == expected.steps);
      }
      CHECK(r.p_value <= 1e-6);
      CHECK(r.p_value <= before.p_value);
      CHECK_FALSE(cgal_wm::detect_informed(ref, p, "someone else").detected);
    }
  }
}

TEST_CASE("the paper's single-resolution filtering and enhancement are read through the relaxation members",
          "[informed]")
{
  // relaxation_filter() recomputes the relaxation weights from the copy before every sweep;
  // the family keeps the original's. Inside a closed mesh that fits the attack closely; along
  // a border, whose weights change most, it does not (on head the fit stops at 8 steps), and
  // the members only raise the evidence there.
  using F = cgal_wm::Linear_filter;
  for (const std::string name : {"head", "camel"}) { // head has a border, camel none
    const Marked_at_budget h(name);
    const auto& [m, e, marked, ref] = h;
    cgal_wm::Informed_detection_options without; // the family without the relaxation members
    without.relaxation_details.clear();
    for (const double factor : {0., 2.}) {
      Mesh copy = with_positions(m, marked.positions);
      cgal_wm::relaxation_filter(copy, 15, factor);
      const auto r = cgal_wm::detect_informed(ref, positions_of(copy), "owner");
      const auto before = cgal_wm::detect_informed(ref, positions_of(copy), "owner", nullptr, without);
      INFO(name << ", detail factor " << factor << ": z " << r.z << " p " << r.p_value << " ("
                << r.filter.description() << "); without the members z " << before.z << " p " << before.p_value
                << " (" << before.filter.description() << ")");
      CHECK(r.filter.family == F::relaxation);
      CHECK(r.filter.detail == factor);
      // (both may reach the floor 2^-bits, every sign right: there z still tells them apart)
      CHECK(r.p_value <= before.p_value);
      CHECK(r.z > before.z);
      if (name == "camel") {
        CHECK(r.filter.steps >= 13);
        CHECK(r.filter.steps <= 17);
        CHECK(r.p_value <= 1e-6);
      }
      CHECK_FALSE(cgal_wm::detect_informed(ref, positions_of(copy), "someone else").detected);
    }
  }
}

TEST_CASE("a smoothed copy that registration rescaled is read through a refitted similarity",
          "[informed][registration]")
{
  // head has a border, which uniform smoothing pulls in furthest; registration's trimmed
  // similarity fit leaves those vertices out and scales the shrunk copy back up, so the
  // registered copy is no longer H(O) for any filter H of the family
  const Mesh m = test::load("head");
  REQUIRE_FALSE(CGAL::is_closed(m));
  const cgal_wm::Watermark_embedder<K> e(m);
  const auto marked = e.embed("owner");
  const cgal_wm::Informed_reference<K> ref(e.pyramid(), marked.record);
  Mesh lap = with_positions(m, marked.positions);
  cgal_wm::laplacian_smooth(lap, 0.5, 15);
  const auto aligned = cgal_wm::align_copy(e.pyramid(), m, lap, marked.record.diagonal);
  REQUIRE(aligned.registered);
  INFO("registration scale " << aligned.transform.scale);
  CHECK(std::abs(aligned.transform.scale - 1.) > 1e-3);
  const auto r = cgal_wm::detect_informed(ref, aligned.positions, "owner");
  INFO("informed z " << r.z << " p " << r.p_value << " (" << r.filter.description() << "), fitted scale "
                     << cgal_wm::observe_informed(ref, aligned.positions).similarity.scale);
  CHECK(r.detected);
  // the refitted similarity finds the attacker's filter, as on the unregistered copy
  CHECK(r.filter.family == cgal_wm::Linear_filter::laplacian);
  CHECK(r.filter.lambda == 0.5);
  CHECK(r.filter.steps == 15);
  CHECK(cgal_wm::detect_informed(ref, positions_of(lap), "owner").filter.steps == 15);
  CHECK_FALSE(cgal_wm::detect_informed(ref, aligned.positions, "someone else").detected);
  // the same, with a similarity of the attacker's on top
  Mesh moved = lap;
  cgal_wm::apply_similarity(moved, cgal_wm::random_similarity(5, 2., 0.5, 2.));
  const auto moved_aligned = cgal_wm::align_copy(e.pyramid(), m, moved, marked.record.diagonal);
  CHECK(cgal_wm::detect_informed(ref, moved_aligned.positions, "owner").detected);
}

TEST_CASE("the surface reading: calibrated on copies of other connectivity, exact on the mark's own points, "
          "and it reads a remeshed copy the resampled positions lose",
          "[informed][surface]")
{
  const Marked_head h;
  const Mesh& m = h.m;
  const auto& e = h.e;
  const auto& marked = h.marked;
  const auto& ref = h.ref;
  const double diagonal = h.diagonal;
  auto suspect_points = [&](const Mesh& copy) { return h.aligned(copy, [](Mesh&) {}).suspect_points; };

  SECTION("the marked copy's own vertices: every sign, in any order")
  {
    const auto obs = cgal_wm::observe_on_surface(ref, marked.positions);
    const auto r = cgal_wm::decide_informed(marked.record, obs, "owner");
    INFO("z " << r.z << " p " << r.p_value);
    CHECK(r.erased == 0);
    CHECK(r.p_value < 1e-15);
    const auto w = cgal_wm::internal::informed_reference_bits(marked.record, "owner");
    std::size_t agree = 0;
    for (std::size_t k = 0; k < obs.y.size(); ++k) agree += w[k] * obs.y[k] > 0.;
    CHECK(agree == marked.record.bits);
    auto shuffled = marked.positions;
    std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(5));
    const auto again = cgal_wm::observe_on_surface(ref, shuffled);
    for (std::size_t k = 0; k < obs.y.size(); ++k) CHECK(again.y[k] == Approx(obs.y[k]).epsilon(1e-6));
    // the unmarked original's own vertices: nothing to read
    const auto plain = cgal_wm::decide_informed(marked.record, cgal_wm::observe_on_surface(ref, positions_of(m)), "owner");
    CHECK(plain.p_value == 1.);
    // a collage: two thirds of the points the unmarked original's (exactly on it), a third the
    // marked copy's; the median |d| is 0, and a cut at 6 x 0 dropped every marked point (p = 1;
    // kept, p is 2.6e-6 here)
    std::vector<Point> collage = positions_of(m);
    for (std::size_t i = 0; i < collage.size(); i += 3) collage[i] = marked.positions[i];
    const auto part = cgal_wm::decide_informed(marked.record, cgal_wm::observe_on_surface(ref, collage), "owner");
    INFO("collage z " << part.z << " p " << part.p_value);
    CHECK(part.p_value < 1e-4);
  }

  SECTION("a remeshed marked copy is detected, by the detector too")
  {
    Mesh remeshed = with_positions(m, marked.positions);
    cgal_wm::remesh_isotropically(remeshed);
    const auto a = cgal_wm::align_copy(e.pyramid(), m, remeshed, diagonal);
    const auto resampled = cgal_wm::detect_informed(ref, a.positions, "owner", &a.missing);
    const auto surface = cgal_wm::decide_informed(marked.record, cgal_wm::observe_on_surface(ref, a.suspect_points), "owner");
    INFO("resampled reading z " << resampled.z << " p " << resampled.p_value << "; surface reading z " << surface.z
                                << " p " << surface.p_value);
    CHECK(surface.p_value <= 1e-6);
    const cgal_wm::Watermark_detector<K> det(e, marked.record);
    const auto d = det.detect_copy(remeshed, "owner");
    CHECK(d.detected);
    CHECK(d.surface_p_value == surface.p_value);
    CHECK(d.informed_p_value == std::min(1., 2. * std::min(resampled.p_value, surface.p_value)));
    CHECK(d.p_value == cgal_wm::combined_p_value(d.sign_p_value, d.informed_p_value));
    CHECK_FALSE(det.detect_copy(remeshed, "someone else").detected);
  }

  SECTION("unmarked and wrong-key copies of other connectivity (1,000 keys each)")
  {
    std::vector<std::pair<std::string, std::vector<Point>>> copies;
    auto add = [&](const std::string& what, Mesh c, auto attack) {
      attack(c);
      copies.emplace_back(what, suspect_points(c));
    };
    add("remeshed", m, [](Mesh& c) { cgal_wm::remesh_isotropically(c); });
    add("lindstrom-turk to 1/2", m,
        [](Mesh& c) { cgal_wm::simplify(c, 0.5, cgal_wm::Simplification_placement::lindstrom_turk); });
    add("loop subdivision", m, [](Mesh& c) { cgal_wm::subdivide(c, cgal_wm::Subdivision_scheme::loop); });
    add("noise 0.45%, remeshed", m, [](Mesh& c) {
      cgal_wm::add_uniform_noise(c, 0.0045, 41);
      cgal_wm::remesh_isotropically(c);
    });
    add("marked, remeshed, other keys", with_positions(m, marked.positions),
        [](Mesh& c) { cgal_wm::remesh_isotropically(c); });
    for (const auto& [name, points] : copies) {
      const auto obs = cgal_wm::observe_on_surface(ref, points);
      const auto null = null_run(marked.record, obs, 2029);
      INFO(name << ": rate of p <= 0.01 " << null.rate_below_001 << ", smallest p " << null.smallest << ", residual "
                << obs.residual_rms);
      CHECK(null.rate_below_001 <= 0.02);
      CHECK(null.smallest > 1e-6);
    }
  }
}

TEST_CASE("the vertex reading: a Loop-subdivided copy read through Loop's mask, calibrated, and chosen only "
          "when it explains the copy better",
          "[informed][matched]")
{
  const Marked_head h;
  const Mesh& m = h.m;
  const auto& e = h.e;
  const auto& marked = h.marked;
  const auto& ref = h.ref;
  const cgal_wm::Watermark_detector<K> det(e, marked.record);
  auto aligned = [&](const Mesh& c, auto attack) { return h.aligned(c, attack); };
  auto loop = [](Mesh& c) { cgal_wm::subdivide(c, cgal_wm::Subdivision_scheme::loop); };
  auto remesh = [](Mesh& c) { cgal_wm::remesh_isotropically(c); };

  SECTION("Loop subdivision of the marked copy: every sign, and the detector uses it")
  {
    const auto a = aligned(with_positions(m, marked.positions), loop);
    const auto obs = cgal_wm::observe_matched(ref, a.suspect_points);
    const auto r = cgal_wm::decide_informed(marked.record, obs, "owner");
    const auto resampled = cgal_wm::observe_informed(ref, a.positions, &a.missing);
    INFO("vertex reading z " << r.z << " p " << r.p_value << " residual " << obs.residual_rms << " ("
                             << obs.present << " vertices); resampled residual " << resampled.residual_rms
                             << ", p " << cgal_wm::decide_informed(marked.record, resampled, "owner").p_value);
    CHECK(obs.filter.description() == "loop subdivision mask");
    CHECK(10 * obs.present >= 9 * ref.vertex_count());
    CHECK(obs.residual_rms < resampled.residual_rms);
    CHECK(r.p_value < 1e-15);
    const auto w = cgal_wm::internal::informed_reference_bits(marked.record, "owner");
    std::size_t agree = 0;
    for (std::size_t k = 0; k < obs.y.size(); ++k) agree += w[k] * obs.y[k] > 0.;
    CHECK(agree == marked.record.bits);
    const auto d = det.detect_copy(with_positions(m, marked.positions), "owner"); // same connectivity: not used
    CHECK(d.informed_filter != "loop subdivision mask");
    Mesh sub = with_positions(m, marked.positions);
    loop(sub);
    const auto ds = det.detect_copy(sub, "owner");
    INFO("detector: p " << ds.p_value << ", informed " << ds.informed_p_value << " (" << ds.informed_filter << ")");
    CHECK(ds.detected);
    CHECK(ds.informed_p_value == std::min(1., 2. * std::min(r.p_value, ds.surface_p_value)));
    CHECK_FALSE(det.detect_copy(sub, "someone else").detected);
  }

  SECTION("a remeshed copy keeps the resampled reading")
  {
    const auto a = aligned(with_positions(m, marked.positions), remesh);
    const auto obs = cgal_wm::observe_matched(ref, a.suspect_points);
    const auto resampled = cgal_wm::observe_informed(ref, a.positions, &a.missing);
    INFO("vertex reading residual " << obs.residual_rms << ", resampled " << resampled.residual_rms);
    CHECK(obs.residual_rms > resampled.residual_rms);
    Mesh c = with_positions(m, marked.positions);
    remesh(c);
    CHECK(det.detect_copy(c, "owner").informed_filter != "loop subdivision mask");
  }

  SECTION("unmarked and wrong-key copies (1,000 keys each)")
  {
    std::vector<std::pair<std::string, std::vector<Point>>> copies;
    copies.emplace_back("loop subdivision", aligned(m, loop).suspect_points);
    copies.emplace_back("remeshed", aligned(m, remesh).suspect_points);
    copies.emplace_back("noise 0.2%, loop subdivision", aligned(m, [&](Mesh& c) {
                          cgal_wm::add_uniform_noise(c, 0.002, 43);
                          loop(c);
                        }).suspect_points);
    copies.emplace_back("marked, loop subdivision, other keys", aligned(with_positions(m, marked.positions), loop).suspect_points);
    for (const auto& [name, points] : copies) {
      const auto obs = cgal_wm::observe_matched(ref, points);
      const auto null = null_run(marked.record, obs, 2031);
      INFO(name << ": rate of p <= 0.01 " << null.rate_below_001 << ", smallest p " << null.smallest << ", residual "
                << obs.residual_rms);
      CHECK(null.rate_below_001 <= 0.02);
      CHECK(null.smallest > 1e-6);
    }
  }
}

TEST_CASE("the filtered Gram matrix is that of the whole filtered responses, bit for bit", "[informed]")
{
  // filtered_gram() filters the responses a block of channels at a time and reads them in
  // place for the identity with nothing missing; each channel is filtered alone, so the
  // matrix must be the one of the straightforward computation in every bit.
  using F = cgal_wm::Linear_filter;
  const Marked_head h;
  const auto& ref = h.ref;
  const std::size_t N = ref.vertex_count(), M = h.marked.record.marked.size();
  REQUIRE(M > 16); // more than one block
  std::vector<char> all(N, 1), some(N, 1);
  for (std::size_t v = 0; v < N; v += 7) some[v] = 0;
  for (const F f : {F{}, F{F::laplacian, 0.5, 0., 4}, F{F::taubin, 0.5, -0.53, 3}, F{F::cotangent, 0.9, 0., 2},
                    F{F::laplacian, 0.5, 0., 3, F::fixed}, F{F::bilaplacian, 0.25, 0., 2}, F{F::relaxation, 0.5, 0., 2},
                    F{F::relaxation, 0.5, 0., 2, F::ring, 2.}}) {
    for (const auto* present : {&all, &some}) {
      INFO(f.description() << (present == &all ? ", all present" : ", some missing"));
      std::vector<double> x = ref.responses();
      cgal_wm::internal::apply_linear_filter(ref.adjacency(), f, x, M);
      for (std::size_t v = 0; v < N; ++v)
        if (!(*present)[v]) std::fill(x.begin() + std::ptrdiff_t(v * M), x.begin() + std::ptrdiff_t((v + 1) * M), 0.);
      const Eigen::Map<const Eigen::MatrixXd> X(x.data(), Eigen::Index(M), Eigen::Index(N));
      const Eigen::MatrixXd expected = cgal_wm::internal::outer_gram(X);
      CHECK(cgal_wm::internal::filtered_gram(ref, f, *present) == expected);
      // the symmetric rank update is X X^T, symmetric in every bit
      const Eigen::MatrixXd product = X * X.transpose();
      CHECK(expected == expected.transpose());
      CHECK((expected - product).norm() <= 1e-13 * product.norm());
    }
  }
}

TEST_CASE("the informed readings on several threads are the serial ones bit for bit", "[informed][threads]")
{
  // The filter search gives each family to a thread and keeps the first minimum in family
  // order; the vertex and surface readings split their nearest-point queries. Nothing of the
  // observation may move in any bit, whatever the thread count.
  using F = cgal_wm::Linear_filter;
  const Marked_head h;
  const auto& m = h.m;
  const auto& marked = h.marked;
  auto same = [](const cgal_wm::Informed_observation& a, const cgal_wm::Informed_observation& b) {
    return a.y == b.y && a.filter.description() == b.filter.description() && a.residual_rms == b.residual_rms &&
           a.present == b.present && a.similarity.scale == b.similarity.scale &&
           a.similarity.rotation == b.similarity.rotation && a.similarity.translation == b.similarity.translation;
  };
  cgal_wm::Informed_detection_options serial, threaded;
  // a copy the search must explain by a filter several steps deep, and one of other connectivity
  const auto smoothed = filtered(h.e.pyramid(), marked.positions, F{F::taubin, 0.5, -0.53, 10});
  Mesh loop_copy = with_positions(m, marked.positions);
  const auto a = h.aligned(loop_copy, [](Mesh& c) { cgal_wm::subdivide(c, cgal_wm::Subdivision_scheme::loop); });
  const auto base = cgal_wm::observe_informed(h.ref, smoothed, nullptr, serial);
  REQUIRE(base.filter.steps > 1);
  const auto base_resampled = cgal_wm::observe_informed(h.ref, a.positions, &a.missing, serial);
  const auto base_matched = cgal_wm::observe_matched(h.ref, a.suspect_points, serial);
  const auto base_surface = cgal_wm::observe_on_surface(h.ref, a.suspect_points, serial);
  for (unsigned threads : {2u, 3u, 11u}) {
    threaded.threads = threads;
    INFO(threads << " threads; serial filter " << base.filter.description());
    // the reference: other blocks of marked vertices, the same responses
    const cgal_wm::Informed_reference<K> ref(h.e.pyramid(), marked.record, threads);
    CHECK(ref.responses() == h.ref.responses());
    CHECK(ref.coarse_response() == h.ref.coarse_response());
    CHECK(ref.goal_to_offset() == h.ref.goal_to_offset());
    CHECK(same(cgal_wm::observe_informed(h.ref, smoothed, nullptr, threaded), base));
    CHECK(same(cgal_wm::observe_informed(h.ref, a.positions, &a.missing, threaded), base_resampled));
    CHECK(same(cgal_wm::observe_matched(h.ref, a.suspect_points, threaded), base_matched));
    CHECK(same(cgal_wm::observe_on_surface(h.ref, a.suspect_points, threaded), base_surface));
  }
  // the three readings as tasks sharing the threads (what the detector runs): with one thread,
  // with two, with more threads than tasks (the surface reading takes the spare ones), and with
  // no family to search
  for (unsigned threads : {1u, 2u, 16u}) {
    threaded.threads = threads;
    INFO(threads << " threads for the readings' tasks");
    const auto r = cgal_wm::internal::observe_readings(h.ref, a.positions, &a.missing, a.suspect_points, threaded);
    CHECK(same(r.resampled, base_resampled));
    CHECK(same(r.matched, base_matched));
    CHECK(same(r.on_surface, base_surface));
  }
  cgal_wm::Informed_detection_options no_family;
  no_family.laplacian_lambdas.clear();
  no_family.fixed_border_lambdas.clear();
  no_family.taubin = false;
  no_family.cotangent_lambdas.clear();
  no_family.bilaplacian = false;
  no_family.relaxation_details.clear();
  REQUIRE(cgal_wm::internal::filter_family(no_family).empty());
  no_family.threads = 2;
  const auto r0 = cgal_wm::internal::observe_readings(h.ref, a.positions, &a.missing, a.suspect_points, no_family);
  no_family.threads = 1;
  CHECK(same(r0.resampled, cgal_wm::observe_informed(h.ref, a.positions, &a.missing, no_family)));
  CHECK(r0.resampled.filter.family == F::identity);
  CHECK(same(r0.on_surface, base_surface));
  // and through the detector
  cgal_wm::Watermark_detector<K> det(h.e, marked.record);
  Mesh sub = with_positions(m, marked.positions);
  cgal_wm::subdivide(sub, cgal_wm::Subdivision_scheme::loop);
  const auto d1 = det.detect_copy(sub, "owner");
  det.set_extraction_threads(3);
  CHECK(det.extraction_threads() == 3);
  auto same_decision = [](const cgal_wm::Detection_result& a, const cgal_wm::Detection_result& b) {
    return a.p_value == b.p_value && a.informed_z == b.informed_z && a.surface_z == b.surface_z &&
           a.informed_filter == b.informed_filter;
  };
  CHECK(same_decision(det.detect_copy(sub, "owner"), d1));
  // A detector of its own on two threads builds its reference while the copy is resampled,
  // and reads the copy in its three ways at once; so does one testing the copy's points.
  std::vector<K::Point_3> points(sub.points().begin(), sub.points().end());
  det.set_extraction_threads(1);
  const auto p1 = det.detect_point_set(points, "owner");
  const Mesh same_connectivity = with_positions(m, smoothed);
  const auto s1 = det.detect_copy(same_connectivity, "owner");
  CHECK_FALSE(s1.resampled);
  for (unsigned threads : {2u, 3u}) {
    INFO(threads << " threads");
    auto fresh = [&] {
      cgal_wm::Watermark_detector<K> f(m, marked.record);
      f.set_extraction_threads(threads);
      return f;
    };
    CHECK(same_decision(fresh().detect_copy(sub, "owner"), d1));
    CHECK(same_decision(fresh().detect_point_set(points, "owner"), p1));
    // a copy of the original's connectivity is only registered: the reference is built when
    // the readings need it, on all the threads
    CHECK(same_decision(fresh().detect_copy(same_connectivity, "owner"), s1));
  }
}

TEST_CASE("parallel tasks: each runs once, whatever the threads, and the first error in task order is rethrown",
          "[informed][threads]")
{
  for (unsigned threads : {1u, 2u, 5u, 40u}) {
    INFO(threads << " threads");
    std::vector<std::atomic<int>> runs(23);
    cgal_wm::internal::parallel_tasks(runs.size(), threads, [&](std::size_t i) { ++runs[i]; });
    for (const auto& r : runs) CHECK(r.load() == 1);
    std::vector<std::atomic<int>> tried(9);
    try {
      cgal_wm::internal::parallel_tasks(tried.size(), threads, [&](std::size_t i) {
        ++tried[i];
        if (i == 3 || i == 6) throw std::runtime_error("task " + std::to_string(i));
      });
      FAIL("no exception");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()) == "task 3");
    }
    // a failing task does not stop the others
    for (const auto& r : tried) CHECK(r.load() == 1);
  }
  cgal_wm::internal::parallel_tasks(0, 4, [](std::size_t) { FAIL("a task of none"); });
}

TEST_CASE("a detector sharing a closed-loop embedder reads its responses, the same numbers", "[informed][embedder]")
{
  const Marked_head h;
  const auto& marked = h.marked;
  REQUIRE(marked.record.closed_loop);
  // the embedder computed the columns of every candidate of the record's level
  const auto& level = h.e.shared_original()->level(marked.record.level);
  const auto* responses = h.e.shared_responses()->find(level);
  REQUIRE(responses != nullptr);
  const auto cols = responses->known_columns(marked.record.marked);
  REQUIRE(cols.size() == marked.record.marked.size());
  cgal_wm::internal::Known_responses known;
  for (const auto* c : cols) known.fine.push_back(c->fine.data());
  known.J = cgal_wm::internal::coarse_response(*responses, marked.record.marked, cols);
  const cgal_wm::Informed_reference<K> read(h.e.pyramid(), marked.record, 1, &known);
  CHECK(read.responses() == h.ref.responses());
  CHECK(read.coarse_response() == h.ref.coarse_response());
  CHECK(read.goal_to_offset() == h.ref.goal_to_offset());
  // known responses of another record are not taken
  cgal_wm::internal::Known_responses short_one = known;
  short_one.fine.pop_back();
  const cgal_wm::Informed_reference<K> computed(h.e.pyramid(), marked.record, 1, &short_one);
  CHECK(computed.responses() == h.ref.responses());
  // and through the detector: the one sharing the embedder decides as one built from the mesh
  Mesh copy = with_positions(h.m, marked.positions);
  cgal_wm::add_uniform_noise(copy, 0.003, 5);
  cgal_wm::simplify(copy, 0.5, cgal_wm::Simplification_placement::lindstrom_turk);
  const auto shared = cgal_wm::Watermark_detector<K>(h.e, marked.record).detect_copy(copy, "owner");
  const auto rebuilt = cgal_wm::Watermark_detector<K>(h.m, marked.record).detect_copy(copy, "owner");
  INFO("p " << shared.p_value << ", informed z " << shared.informed_z);
  CHECK(shared.p_value == rebuilt.p_value);
  CHECK(shared.informed_z == rebuilt.informed_z);
  CHECK(shared.surface_z == rebuilt.surface_z);
}

// The marked head under uniform noise of 0.3 %: the detector's setters are checked on it.
static std::vector<Point> noisy_copy(const Marked_head& h)
{
  Mesh noisy = with_positions(h.m, h.marked.positions);
  cgal_wm::add_uniform_noise(noisy, 0.003, 17);
  return positions_of(noisy);
}

TEST_CASE("the detector's weights follow set_noise_adaptive_weights()", "[informed][weights]")
{
  const Marked_head h;
  const auto positions = noisy_copy(h);
  cgal_wm::Watermark_detector<K> det(h.e, h.marked.record);
  CHECK(det.noise_adaptive_weights());
  cgal_wm::Informed_detection_options adaptive, decorrelating;
  decorrelating.adapt_to_noise = false;
  const auto a = cgal_wm::decide_informed(h.marked.record, cgal_wm::observe_informed(h.ref, positions, nullptr, adaptive), "owner");
  const auto d =
      cgal_wm::decide_informed(h.marked.record, cgal_wm::observe_informed(h.ref, positions, nullptr, decorrelating), "owner");
  INFO("z adaptive " << a.z << ", decorrelating " << d.z);
  REQUIRE(a.z != d.z);
  CHECK(det.detect(positions, "owner").informed_z == a.z);
  det.set_noise_adaptive_weights(false);
  CHECK_FALSE(det.noise_adaptive_weights());
  CHECK(det.detect(positions, "owner").informed_z == d.z);
}

TEST_CASE("outlying values are limited, standardised, by a rule blind to the signs", "[informed][outliers]")
{
  // the limit: c times the median standardised magnitude, odd in y, scaled with the spreads
  const std::vector<double> spread{1., 2., 1., 4., 1., 1.};
  const std::vector<double> y{0.5, -1., 0.2, 40., -30., 0.};
  // standardised: 0.5, -0.5, 0.2, 10, -30 (and an erasure); median of the non-zero 0.5
  std::vector<double> limited = y;
  cgal_wm::internal::clip_outliers(limited, spread, 3.);
  CHECK(limited == std::vector<double>{0.5, -1., 0.2, 6., -1.5, 0.});
  std::vector<double> flipped{-0.5, 1., -0.2, -40., 30., 0.};
  cgal_wm::internal::clip_outliers(flipped, spread, 3.);
  for (std::size_t k = 0; k < y.size(); ++k) CHECK(flipped[k] == -limited[k]);
  for (double c : {0., -1.}) {
    std::vector<double> same = y;
    cgal_wm::internal::clip_outliers(same, spread, c);
    CHECK(same == y);
  }

  // What it is for: 240 bits read with the key's signs at the level of unit noise, 10 thrown
  // far off with random signs. Linear, the 10 decide T (z about 1); limited, the 240 do (z
  // about 10).
  cgal_wm::Keyed_generator g(std::uint64_t(7));
  std::vector<double> values, ones;
  std::vector<int> w;
  for (int k = 0; k < 250; ++k) {
    w.push_back(g.uniform01() < 0.5 ? -1 : 1);
    const double noise = std::sqrt(-2. * std::log(1. - g.uniform01())) * std::cos(6.283185307179586 * g.uniform01());
    values.push_back(k % 25 == 0 ? (g.uniform01() < 0.5 ? -60. : 60.) : w.back() + noise);
    ones.push_back(1.);
  }
  auto p_of = [&](const std::vector<double>& v) {
    double t = 0.;
    for (std::size_t k = 0; k < v.size(); ++k) t += w[k] * v[k];
    return cgal_wm::rademacher_p_value(v, t);
  };
  std::vector<double> clipped = values;
  cgal_wm::internal::clip_outliers(clipped, ones, 3.);
  INFO("p linear " << p_of(values) << ", limited " << p_of(clipped));
  CHECK(p_of(values) > 1e-3);
  CHECK(p_of(clipped) < 1e-12);

  // On a real reading: a marked copy under noise, where nothing is outlying, loses almost
  // nothing; a copy with a few marked vertices and their rings thrown far off stays
  // calibrated for other keys.
  const Marked_at_budget h("elephant");
  Mesh copy = with_positions(h.m, h.marked.positions);
  cgal_wm::add_uniform_noise(copy, 0.002, 23);
  cgal_wm::Informed_detection_options linear, limited_options;
  linear.outlier_clip = 0.;
  REQUIRE(limited_options.outlier_clip == 1.345 / 0.6744897501960817); // the documented default
  const auto& record = h.marked.record;
  const auto plain_lin = cgal_wm::decide_informed(record, cgal_wm::observe_informed(h.ref, positions_of(copy), nullptr, linear), "owner");
  const auto plain_lim =
      cgal_wm::decide_informed(record, cgal_wm::observe_informed(h.ref, positions_of(copy), nullptr, limited_options), "owner");
  INFO("noise only: p linear " << plain_lin.p_value << ", limited " << plain_lim.p_value);
  CHECK(plain_lin.detected);
  CHECK(plain_lim.detected);
  CHECK(plain_lim.p_value < 2. * plain_lin.p_value);
  std::vector<Point> p = positions_of(copy);
  const auto& adj = h.ref.adjacency();
  const double far = 0.01 * record.diagonal;
  for (std::size_t j = 0; j < record.marked.size(); j += 6) {
    const std::size_t v = record.marked[j].vertex;
    const K::Vector_3 d((2. * g.uniform01() - 1.) * far, (2. * g.uniform01() - 1.) * far, (2. * g.uniform01() - 1.) * far);
    p[v] = p[v] + d;
    for (std::size_t e = adj.begin[v]; e < adj.begin[v + 1]; ++e) p[adj.nbr[e]] = p[adj.nbr[e]] + 0.5 * d;
  }
  const auto null = null_run(record, cgal_wm::observe_informed(h.ref, p, nullptr, limited_options), 2031);
  INFO("disturbed, limited, other keys: rate of p <= 0.01 " << null.rate_below_001 << ", smallest p " << null.smallest);
  CHECK(null.rate_below_001 <= 0.02);
  CHECK(null.smallest > 1e-6);
}

TEST_CASE("the detector's outlier limits follow set_outlier_clip() and set_residual_clip()", "[informed][outliers]")
{
  const Marked_head h;
  cgal_wm::Watermark_detector<K> det(h.e, h.marked.record);
  CHECK(det.outlier_clip() == cgal_wm::Informed_detection_options().outlier_clip);
  CHECK(det.residual_clip() == cgal_wm::Informed_detection_options().residual_clip);
  // the detector reads `copy` as observe_informed() with `on`, and after `turn_off()` as with
  // `off`, which must read it differently
  auto follows = [&](const std::vector<Point>& copy, const cgal_wm::Informed_detection_options& on,
                     const cgal_wm::Informed_detection_options& off, auto turn_off) {
    const auto a = cgal_wm::decide_informed(h.marked.record, cgal_wm::observe_informed(h.ref, copy, nullptr, on), "owner");
    const auto b = cgal_wm::decide_informed(h.marked.record, cgal_wm::observe_informed(h.ref, copy, nullptr, off), "owner");
    INFO("z on " << a.z << ", off " << b.z);
    REQUIRE(a.z != b.z);
    CHECK(det.detect(copy, "owner").informed_z == a.z);
    turn_off();
    CHECK(det.detect(copy, "owner").informed_z == b.z);
  };
  cgal_wm::Informed_detection_options limited, linear, neither;
  linear.outlier_clip = 0.;
  neither.outlier_clip = 0.;
  neither.residual_clip = 0.;
  const auto positions = noisy_copy(h);
  follows(positions, limited, linear, [&] { det.set_outlier_clip(0.); });
  CHECK(det.outlier_clip() == 0.);
  // under uniform noise the residual limit does not bind, so a few vertices are thrown 2 % of
  // the diagonal off
  auto disturbed = positions;
  for (std::size_t v = 0; v < disturbed.size(); v += 97)
    disturbed[v] = disturbed[v] + K::Vector_3(0.02 * h.diagonal, -0.01 * h.diagonal, 0.);
  follows(disturbed, linear, neither, [&] { det.set_residual_clip(0.); });
  CHECK(det.residual_clip() == 0.);
}
