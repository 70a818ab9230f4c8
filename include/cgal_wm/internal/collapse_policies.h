// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_COLLAPSE_POLICIES_H
#define CGAL_WM_INTERNAL_COLLAPSE_POLICIES_H

// Policies for CGAL::Surface_mesh_simplification::edge_collapse that turn it into the
// half-edge collapse ordering of the pyramid (docs/algorithm.md §3): a placement that keeps
// one endpoint, a triangle-quality filter and a stop predicate on the vertex count.

#include <cgal_wm/defaults.h>
#include <cgal_wm/internal/array3.h>

#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/internal/GarlandHeckbert_policy_base.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/tags.h>

#include <boost/optional.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace cgal_wm {
namespace internal {

// The endpoint a half-edge collapse must keep: 0 or 1 when exactly one endpoint of the edge
// is on the border (so that the border polygon only loses vertices and never moves inwards),
// -1 when the cost decides. `has_border` is false for a closed mesh (collapses never open
// one), which skips the test.
template <typename Profile>
int border_endpoint(const Profile& p, bool has_border)
{
  if (!has_border) return -1;
  const bool b0 = bool(CGAL::is_border(p.v0(), p.surface_mesh()));
  const bool b1 = bool(CGAL::is_border(p.v1(), p.surface_mesh()));
  return b0 == b1 ? -1 : b0 ? 0 : 1;
}

// Half-edge placement: returns the endpoint at which the cost functor (the Garland-Heckbert
// quadric of the pair) is smaller, or the one border_endpoint() keeps.
template <typename Cost>
struct Half_edge_placement {
  const Cost* cost;
  bool has_border = true;

  template <typename Profile>
  boost::optional<typename Profile::Point> operator()(const Profile& p) const
  {
    if (const int kept = border_endpoint(p, has_border); kept >= 0) return kept == 0 ? p.p0() : p.p1();
    const auto c0 = (*cost)(p, boost::optional<typename Profile::Point>(p.p0()));
    const auto c1 = (*cost)(p, boost::optional<typename Profile::Point>(p.p1()));
    if (!c0 && !c1) return boost::none;
    if (!c1) return p.p0();
    if (!c0) return p.p1();
    return (*c0 <= *c1) ? p.p0() : p.p1();
  }
};

// The half-edge placement of Half_edge_placement with the Garland-Heckbert plane cost of
// `GH` (CGAL's GarlandHeckbert_plane_policies), and that cost, computed together and with
// the vertex quadrics kept in half the memory; every quadric, cost and collapse has the bits
// GH gives it.
// - With the cost called as a black box, every edge update sums the endpoints' quadrics three
//   times: once for each endpoint's cost in the placement, and once more when edge_collapse
//   asks the cost of the endpoint chosen. Here the placement sums them once, evaluates both
//   endpoints with GH's expression, and leaves the chosen endpoint's cost in `memo`, which the
//   cost functor returns when edge_collapse asks for that edge and point right after.
// - GH keeps a 4x4 matrix (128 bytes) a vertex. A quadric is symmetric to the bit (a sum of
//   outer products p p^T and their multiples), so here a vertex keeps its 10 distinct values
//   (80 bytes), summed in GH's order, and a cost expands them back into the matrix GH would
//   have.
// Both functors share the memo and the quadrics through pointers: edge_collapse copies
// neither, but callers may.
template <typename TriangleMesh, typename GH>
struct Quadric_half_edge_policies {
  using vertex_descriptor = typename boost::graph_traits<TriangleMesh>::vertex_descriptor;
  using face_descriptor = typename boost::graph_traits<TriangleMesh>::face_descriptor;
  using halfedge_descriptor = typename boost::graph_traits<TriangleMesh>::halfedge_descriptor;
  using Mat_4 = typename GH::Mat_4;
  using Col_4 = typename GH::Col_4;
  using Quadric = std::array<double, 10>; // the upper triangle, row by row
  using Quadric_map = typename boost::property_map<TriangleMesh, CGAL::dynamic_vertex_property_t<Quadric>>::type;

  struct Memo {
    vertex_descriptor v0, v1;
    int endpoint = -1; // 0 or 1: the cost below is that of p0 or p1; -1: none
    double cost = 0.;
  };

  struct Shared {
    Quadric_map quadrics;
    typename GH::Quadric_calculator calculator;
    double discontinuity_multiplier;
    Memo memo;

    static void add(Quadric& q, const Mat_4& m)
    {
      for (int i = 0, k = 0; i < 4; ++i)
        for (int j = i; j < 4; ++j, ++k) q[k] = q[k] + m(i, j);
    }
    static Quadric sum(const Quadric& a, const Quadric& b)
    {
      Quadric q;
      for (int k = 0; k < 10; ++k) q[k] = a[k] + b[k];
      return q;
    }
    // The combined quadric of an edge's endpoints, as the matrix GH sums.
    Mat_4 combined(vertex_descriptor v0, vertex_descriptor v1) const
    {
      const Quadric q = sum(get(quadrics, v0), get(quadrics, v1));
      Mat_4 m;
      for (int i = 0, k = 0; i < 4; ++i)
        for (int j = i; j < 4; ++j, ++k) m(i, j) = m(j, i) = q[k];
      return m;
    }
    template <typename Point>
    static double cost_at(const Mat_4& m, const Point& x)
    {
      const Col_4 pt = GH::point_to_homogenous_column(x);
      return double((pt.transpose() * m * pt)(0, 0)); // GH's expression
    }
  };

  struct Placement {
    Shared* shared;
    bool has_border = true;

    template <typename Profile>
    boost::optional<typename Profile::Point> operator()(const Profile& p) const
    {
      int kept = border_endpoint(p, has_border);
      const Mat_4 m = shared->combined(p.v0(), p.v1());
      double cost = 0.;
      if (kept < 0) {
        const double c0 = Shared::cost_at(m, p.p0()), c1 = Shared::cost_at(m, p.p1());
        kept = c0 <= c1 ? 0 : 1;
        cost = kept == 0 ? c0 : c1;
      } else {
        cost = Shared::cost_at(m, kept == 0 ? p.p0() : p.p1());
      }
      shared->memo = Memo{p.v0(), p.v1(), kept, cost};
      return kept == 0 ? p.p0() : p.p1();
    }
  };

  struct Cost {
    Shared* shared;

    // edge_collapse keeps the vertex quadrics up to date through these (it calls them on the
    // cost functor it is given), in GH's order; a collapse also ends what the memo knows.
    using Update_tag = CGAL::Tag_true;
    template <typename VertexPointMap, typename GeomTraits>
    void initialize(const TriangleMesh& tm, const VertexPointMap vpm, const GeomTraits& gt) const
    {
      for (vertex_descriptor v : vertices(tm)) put(shared->quadrics, v, Quadric{});
      for (face_descriptor f : faces(tm)) {
        const Mat_4 face = shared->calculator.construct_quadric_from_face(f, tm, vpm, gt);
        for (halfedge_descriptor h : halfedges_around_face(halfedge(f, tm), tm)) {
          const vertex_descriptor vs = source(h, tm), vt = target(h, tm);
          Quadric qs = get(shared->quadrics, vs);
          Shared::add(qs, face);
          if (is_border_edge(h, tm)) {
            const Mat_4 edge = shared->discontinuity_multiplier * shared->calculator.construct_quadric_from_edge(h, tm, vpm, gt);
            Shared::add(qs, edge);
            Quadric qt = get(shared->quadrics, vt);
            Shared::add(qt, edge);
            put(shared->quadrics, vt, qt);
          }
          put(shared->quadrics, vs, qs);
        }
      }
      shared->memo.endpoint = -1;
    }
    template <typename Profile>
    void update_after_collapse(const Profile& p, const vertex_descriptor v_kept) const
    {
      put(shared->quadrics, v_kept, Shared::sum(get(shared->quadrics, p.v0()), get(shared->quadrics, p.v1())));
      shared->memo.endpoint = -1;
    }

    template <typename Profile>
    boost::optional<typename Profile::FT> operator()(const Profile& p,
                                                     const boost::optional<typename Profile::Point>& placement) const
    {
      if (!placement) return boost::none;
      const Memo& memo = shared->memo;
      if (memo.endpoint >= 0 && memo.v0 == p.v0() && memo.v1 == p.v1() &&
          *placement == (memo.endpoint == 0 ? p.p0() : p.p1()))
        return typename Profile::FT(memo.cost);
      return typename Profile::FT(Shared::cost_at(shared->combined(p.v0(), p.v1()), *placement));
    }
  };

  // `discontinuity_multiplier` weighs the border edges' quadrics, as GH's argument of that name.
  Quadric_half_edge_policies(TriangleMesh& tm, bool has_border, double discontinuity_multiplier = 100.)
      : shared_{get(CGAL::dynamic_vertex_property_t<Quadric>(), tm), {}, discontinuity_multiplier, {}},
        placement_{&shared_, has_border}, cost_{&shared_}
  {
  }
  Quadric_half_edge_policies(const Quadric_half_edge_policies&) = delete; // the functors point at shared_
  Quadric_half_edge_policies& operator=(const Quadric_half_edge_policies&) = delete;

  const Placement& placement() const { return placement_; }
  const Cost& cost() const { return cost_; }

private:
  Shared shared_;
  Placement placement_;
  Cost cost_;
};

// Refuses collapses that would fold a surviving triangle (normal turned by more than
// `max_normal_change`) or create a needle or cap: a new triangle whose smallest angle is below
// both `min_angle` and the smallest angle of the triangles around the edge before the collapse
// (so a mesh that starts with bad triangles can still be simplified).
// Both angles are in degrees; the defaults are those of build_pyramid().
struct Quality_filter {
  double cos_min_angle;
  double cos_max_normal_change;

  explicit Quality_filter(double min_angle = defaults::min_triangle_angle,
                          double max_normal_change = defaults::max_normal_change)
      : cos_min_angle(std::cos(min_angle * M_PI / 180.)), cos_max_normal_change(std::cos(max_normal_change * M_PI / 180.))
  {
  }

  // Cosine of the smallest angle of triangle abc (the largest corner cosine); 1 when degenerate.
  static double smallest_angle_cosine(const std::array<double, 3>& a, const std::array<double, 3>& b,
                                      const std::array<double, 3>& c)
  {
    const std::array<double, 3>* p[3] = {&a, &b, &c};
    double m = -1.;
    for (int i = 0; i < 3; ++i) {
      const auto u = sub(*p[(i + 1) % 3], *p[i]);
      const auto v = sub(*p[(i + 2) % 3], *p[i]);
      const double l = std::sqrt(dot(u, u) * dot(v, v));
      if (!(l > 0.)) return 1.;
      m = std::max(m, dot(u, v) / l);
    }
    return m;
  }

  static std::array<double, 3> normal(const std::array<double, 3>& a, const std::array<double, 3>& b,
                                      const std::array<double, 3>& c)
  {
    const auto u = sub(b, a), v = sub(c, a);
    return {{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]}};
  }

  template <typename Profile>
  boost::optional<typename Profile::Point>
  operator()(const Profile& p, const boost::optional<typename Profile::Point>& placement) const
  {
    if (!placement) return placement;
    const auto target = to_array(*placement);
    const auto vpm = p.vertex_point_map();
    // New triangles are checked against the requested angle first; only when one fails is the
    // limit relaxed to the worst angle already present around the edge (computed lazily).
    double worst_new = -1.;
    for (const auto& t : p.triangles()) {
      const auto vs = {t.v0, t.v1, t.v2};
      int on_edge = 0;
      for (auto v : vs) on_edge += (v == p.v0() || v == p.v1());
      if (on_edge != 1) continue; // a face removed by the collapse
      std::array<double, 3> before[3], after[3];
      int i = 0;
      for (auto v : vs) {
        before[i] = to_array(get(vpm, v));
        after[i] = (v == p.v0() || v == p.v1()) ? target : before[i];
        ++i;
      }
      const auto nb = normal(before[0], before[1], before[2]);
      const auto na = normal(after[0], after[1], after[2]);
      const double la = norm(na), lb = norm(nb);
      if (!(la > 0.)) return boost::none;
      if (lb > 0. && dot(na, nb) < cos_max_normal_change * la * lb) return boost::none;
      worst_new = std::max(worst_new, smallest_angle_cosine(after[0], after[1], after[2]));
    }
    if (worst_new > cos_min_angle) {
      double worst_old = -1.;
      for (const auto& t : p.triangles())
        worst_old = std::max(worst_old, smallest_angle_cosine(to_array(get(vpm, t.v0)), to_array(get(vpm, t.v1)),
                                                              to_array(get(vpm, t.v2))));
      if (worst_new > worst_old) return boost::none;
    }
    return placement;
  }
};

// Stops once the mesh has `target` vertices; `current` is kept up to date by the visitor.
struct Vertex_count_stop {
  const std::size_t* current;
  std::size_t target;
  template <typename FT, typename Profile>
  bool operator()(const FT&, const Profile&, std::size_t, std::size_t) const
  {
    return *current <= target;
  }
};

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_COLLAPSE_POLICIES_H
