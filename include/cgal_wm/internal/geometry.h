// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_GEOMETRY_H
#define CGAL_WM_INTERNAL_GEOMETRY_H

// Geometry shared by registration, resampling, metrics and detection: point conversions, the
// AABB tree of a mesh's faces and the normal of a nearest-point hit, k-d trees that report
// vertex indices, bounding boxes, RMS displacement and 1-rings by index.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/indexed_mesh.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Bbox_3.h>
#include <CGAL/Kernel_traits.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/boost/graph/properties.h>
#include <CGAL/property_map.h>

#include <boost/iterator/counting_iterator.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace cgal_wm {
namespace internal {

// --- points ---------------------------------------------------------------------------------

template <typename Point>
Eigen::Vector3d to_eigen(const Point& p)
{
  return Eigen::Vector3d(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
}

template <typename Point>
Point to_point(const Eigen::Vector3d& x)
{
  return Point(x.x(), x.y(), x.z());
}

// The same point with double coordinates, as a `Point` (e.g. an exact kernel's point rounded).
template <typename Point, typename Input>
Point to_double_point(const Input& p)
{
  return Point(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
}

template <typename Point>
std::vector<Eigen::Vector3d> to_eigen(const std::vector<Point>& points)
{
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(to_eigen(p));
  return out;
}

template <typename TriangleMesh, typename VertexPointMap>
auto point_vector(const TriangleMesh& tm, const VertexPointMap& vpm)
{
  using Point = typename boost::property_traits<VertexPointMap>::value_type;
  std::vector<Point> out;
  for (auto v : vertices(tm)) out.push_back(get(vpm, v));
  return out;
}

// Throws Invalid_mesh_error when a coordinate of `tm` is not finite (NaN or infinite), which
// the exact predicates behind the AABB and k-d trees cannot take.
template <typename TriangleMesh, typename VertexPointMap>
void check_finite_coordinates(const TriangleMesh& tm, const VertexPointMap& vpm, const char* what)
{
  for (auto v : vertices(tm))
    if (!to_eigen(get(vpm, v)).allFinite())
      throw Invalid_mesh_error(std::string("cgal_wm: ") + what + " has a vertex with a non-finite coordinate");
}

// The point maps of the two meshes of a two-mesh algorithm (np_a and np_b as CGAL's
// functions of two meshes take them), after checking that their coordinates are finite.
template <typename TriangleMesh, typename NamedParametersA, typename NamedParametersB>
auto checked_point_maps(const TriangleMesh& a, const NamedParametersA& np_a, const char* what_a, const TriangleMesh& b,
                        const NamedParametersB& np_b, const char* what_b)
{
  const auto vpm_a = point_map_of(a, np_a);
  const auto vpm_b = point_map_of(b, np_b);
  check_finite_coordinates(a, vpm_a, what_a);
  check_finite_coordinates(b, vpm_b, what_b);
  return std::make_pair(vpm_a, vpm_b);
}

// --- bounding boxes -------------------------------------------------------------------------

template <typename TriangleMesh, typename VertexPointMap>
CGAL::Bbox_3 bbox_of(const TriangleMesh& tm, const VertexPointMap& vpm)
{
  CGAL::Bbox_3 b;
  for (auto v : vertices(tm)) b += get(vpm, v).bbox();
  return b;
}

inline double diagonal_of(const CGAL::Bbox_3& b)
{
  return std::sqrt(CGAL::square(b.xmax() - b.xmin()) + CGAL::square(b.ymax() - b.ymin()) +
                   CGAL::square(b.zmax() - b.zmin()));
}

inline double largest_side_of(const CGAL::Bbox_3& b)
{
  return std::max({b.xmax() - b.xmin(), b.ymax() - b.ymin(), b.zmax() - b.zmin()});
}

// --- displacement ---------------------------------------------------------------------------

// RMS (and, through `max_out`, largest) distance between a[i] and b[i], relative to `diagonal`.
template <typename P>
double rms_displacement(const std::vector<P>& a, const std::vector<P>& b, double diagonal, double* max_out = nullptr)
{
  double s = 0., m = 0.;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d2 = CGAL::to_double(CGAL::squared_distance(a[i], b[i]));
    s += d2;
    m = std::max(m, d2);
  }
  if (max_out) *max_out = std::sqrt(m) / diagonal;
  return std::sqrt(s / double(std::max<std::size_t>(1, a.size()))) / diagonal;
}

// --- connectivity ---------------------------------------------------------------------------

// Neighbours of every vertex by index (vertex i is the i-th of `vertices(tm)`), in the order of
// `edges(tm)`.
template <typename TriangleMesh, typename VertexIndexMap>
std::vector<std::vector<std::size_t>> one_rings(const TriangleMesh& tm, const VertexIndexMap& vim)
{
  std::vector<std::vector<std::size_t>> rings(static_cast<std::size_t>(num_vertices(tm)));
  for (auto e : edges(tm)) {
    const std::size_t a = get(vim, source(e, tm)), b = get(vim, target(e, tm));
    rings[a].push_back(b);
    rings[b].push_back(a);
  }
  return rings;
}

// --- search structures ----------------------------------------------------------------------

// AABB tree over the faces of `TriangleMesh` (points through `VertexPointMap`).
template <typename TriangleMesh, typename VertexPointMap>
using Face_tree = CGAL::AABB_tree<CGAL::AABB_traits<
    typename CGAL::Kernel_traits<typename boost::property_traits<VertexPointMap>::value_type>::Kernel,
    CGAL::AABB_face_graph_triangle_primitive<TriangleMesh, VertexPointMap>>>;

// Builds an AABB tree and its search tree for distance queries now, so that concurrent queries
// only read it. The search tree takes its points first, in the order the primitives were
// inserted: that is the order a lazy build takes them in, since build() then reorders the
// primitives, and the order decides where a search at equal distance starts (hence which of
// two equally near faces it reports). Every tree queried by parallel_for() is finished here.
template <typename Tree>
void finish_distance_tree(Tree& tree)
{
  tree.accelerate_distance_queries();
  tree.build();
}

// The traversal traits of a nearer-first closest-point search (see
// closest_point_and_primitive() below). A face replaces the best hit as in CGAL's own search
// (`Projection_traits`): when its closest point is no farther and is a different point.
// A box is opened when its squared distance, in doubles, is within 10⁻¹² (relative) of the
// best one, so that rounding never closes a box the exact test would open.
template <typename Tree>
class Nearest_first_projection {
  using Traits = typename Tree::AABB_traits;
  using Point = typename Tree::Point;
  using Hit = typename Tree::Point_and_primitive_id;

public:
  using Priority = double; // minus the squared distance to the box: the nearer box first

  Nearest_first_projection(const Point& q, const Hit& start, const Traits& traits)
      : q_(to_eigen(q)), hit_(start), traits_(traits), bound_(widened(squared(q_ - to_eigen(start.first))))
  {
  }

  constexpr bool go_further() const { return true; }

  template <typename Primitive>
  void intersection(const Point& query, const Primitive& primitive)
  {
    // a face whose bounding box lies beyond the bound cannot hold a nearer point: CGAL's
    // projection would return the bound unchanged
    const auto t = CGAL::internal::Primitive_helper<Traits>::get_datum(primitive, traits_);
    Eigen::Vector3d lo = to_eigen(t.vertex(0)), hi = lo;
    for (int k = 1; k < 3; ++k) {
      const Eigen::Vector3d v = to_eigen(t.vertex(k));
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    if (box_distance(lo, hi) > bound_) return;
    const Point c = traits_.closest_point_object()(query, primitive, hit_.first);
    if (!traits_.equal_3_object()(c, hit_.first)) {
      hit_ = Hit(c, primitive.id());
      bound_ = widened(squared(q_ - to_eigen(c)));
    }
  }

  template <typename Node>
  bool do_intersect(const Point&, const Node& node) const
  {
    return box_distance(node.bbox()) <= bound_;
  }

  template <typename Node>
  std::pair<bool, Priority> do_intersect_with_priority(const Point&, const Node& node) const
  {
    const double d = box_distance(node.bbox());
    return {d <= bound_, -d};
  }

  const Hit& hit() const { return hit_; }

private:
  static double squared(const Eigen::Vector3d& v) { return v.squaredNorm(); }
  static double widened(double d) { return d * (1. + 1e-12); }
  double box_distance(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const
  {
    return (lo - q_).cwiseMax(q_ - hi).cwiseMax(0.).squaredNorm();
  }
  double box_distance(const CGAL::Bbox_3& b) const
  {
    return box_distance(Eigen::Vector3d(b.xmin(), b.ymin(), b.zmin()), Eigen::Vector3d(b.xmax(), b.ymax(), b.zmax()));
  }

  Eigen::Vector3d q_;
  Hit hit_;
  const Traits& traits_;
  double bound_;
};

// The point of `tree` nearest to `q` and its primitive, as `tree.closest_point_and_primitive(q,
// start)` finds them, but with the children of every node visited nearer box first
// (`AABB_tree::traversal_with_priority()`): the bound shrinks sooner and fewer faces are
// tested. `start` is any hit (a point of the tree's primitives and its id); without one, the
// tree's own search tree gives it. Among equally near faces the search may report another one
// than CGAL's depth-first order would; the point is the same up to rounding.
template <typename Tree>
typename Tree::Point_and_primitive_id closest_point_and_primitive(const Tree& tree, const typename Tree::Point& q,
                                                                  const typename Tree::Point_and_primitive_id& start)
{
  Nearest_first_projection<Tree> search(q, start, tree.traits());
  tree.traversal_with_priority(q, search);
  return search.hit();
}

template <typename Tree>
typename Tree::Point_and_primitive_id closest_point_and_primitive(const Tree& tree, const typename Tree::Point& q)
{
  return closest_point_and_primitive(tree, q, tree.best_hint(q));
}

// Unit normal (as doubles) of face `f`, zero for a degenerate face.
template <typename TriangleMesh, typename VertexPointMap>
Eigen::Vector3d unit_face_normal(typename boost::graph_traits<TriangleMesh>::face_descriptor f, const TriangleMesh& tm,
                                 const VertexPointMap& vpm)
{
  const auto h = halfedge(f, tm);
  const auto& p0 = get(vpm, source(h, tm));
  const auto& p1 = get(vpm, target(h, tm));
  const auto& p2 = get(vpm, target(next(h, tm), tm));
  const Eigen::Vector3d n = to_eigen(CGAL::cross_product(p1 - p0, p2 - p0));
  const double len = n.norm();
  return len > 0. ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

// A k-d tree over a vector of points that reports the index of the nearest point, so that
// coincident points stay distinct (a coordinate-to-index map would merge them).
template <typename Point>
class Indexed_point_tree {
  using Kernel = typename CGAL::Kernel_traits<Point>::Kernel;
  using Point_map = typename CGAL::Pointer_property_map<Point>::const_type;
  using Traits = CGAL::Search_traits_adapter<std::size_t, Point_map, CGAL::Search_traits_3<Kernel>>;
  using Search = CGAL::Orthogonal_k_neighbor_search<Traits>;

public:
  // `points` must outlive the tree and stay unchanged. \pre `points` is not empty
  explicit Indexed_point_tree(const std::vector<Point>& points)
      : map_(CGAL::make_property_map(points)),
        tree_(boost::counting_iterator<std::size_t>(0), boost::counting_iterator<std::size_t>(points.size()),
              typename Search::Tree::Splitter(), Traits(map_))
  {
    tree_.build(); // now, so that concurrent searches share a finished tree
  }

  // Index of the point nearest to `q`. \pre the tree is not empty
  std::size_t nearest(const Point& q) const { return nearest(q, 1).front(); }

  // Indices of the `k` points nearest to `q` (fewer if the tree has fewer), closest first.
  std::vector<std::size_t> nearest(const Point& q, std::size_t k) const
  {
    const Search search(tree_, q, static_cast<unsigned>(k), 0., true, typename Search::Distance(map_));
    std::vector<std::size_t> out;
    for (const auto& hit : search) out.push_back(hit.first);
    return out;
  }

private:
  Point_map map_;
  typename Search::Tree tree_;
};

// An exact nearest-point search over a fixed set of points, for many queries that each start
// near a known point (the ICP steps of registration's screening move every point a little):
// points copied in tree order, leaves of at most `leaf_size` points, median splits across
// the widest side of each range's box, and every node's tight bounding box, which prunes well
// also for queries far from the points. The last answer bounds the next search from its first
// visit. A point at the same distance as the best one found so far does not replace it, so
// among equally near points the start, then the first in tree order, is reported.
class Nearest_point_tree {
public:
  static constexpr std::size_t none = std::size_t(-1);

  // \pre `points` is not empty and its coordinates are finite
  explicit Nearest_point_tree(const std::vector<Eigen::Vector3d>& points) : points_(points), order_(points.size())
  {
    for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = i;
    nodes_.reserve(4 * (points.size() / leaf_size + 1));
    build(0, order_.size());
    sorted_.reserve(points.size());
    for (std::size_t i : order_) sorted_.push_back(points_[i]);
  }

  // Index (into the constructor's `points`) of a point nearest to `q`; `start`, an index or
  // `none`, is a guess that only prunes the search.
  std::size_t nearest(const Eigen::Vector3d& q, std::size_t start = none) const
  {
    Best b;
    if (start != none) {
      b.index = start;
      b.distance = (points_[start] - q).squaredNorm();
    }
    visit(0, q, b);
    return b.index;
  }

private:
  static constexpr std::size_t leaf_size = 32;
  struct Node {
    Eigen::Vector3d min, max;        // bounding box of the node's points
    std::size_t lo = 0, hi = 0;      // its points: sorted_[lo, hi)
    std::size_t left = 0, right = 0; // children (none in a leaf)
  };
  struct Best {
    std::size_t index = none;
    double distance = std::numeric_limits<double>::infinity();
  };

  static double box_distance(const Node& n, const Eigen::Vector3d& q)
  {
    return (n.min - q).cwiseMax(q - n.max).cwiseMax(0.).squaredNorm();
  }

  // Makes the node of order_[lo, hi) and returns its index.
  std::size_t build(std::size_t lo, std::size_t hi)
  {
    const std::size_t k = nodes_.size();
    nodes_.emplace_back();
    Eigen::Vector3d mn = points_[order_[lo]], mx = mn;
    for (std::size_t i = lo + 1; i < hi; ++i) {
      mn = mn.cwiseMin(points_[order_[i]]);
      mx = mx.cwiseMax(points_[order_[i]]);
    }
    nodes_[k].min = mn;
    nodes_[k].max = mx;
    nodes_[k].lo = lo;
    nodes_[k].hi = hi;
    nodes_[k].left = nodes_[k].right = none;
    if (hi - lo <= leaf_size) return k;
    int axis;
    (mx - mn).maxCoeff(&axis);
    const std::size_t mid = lo + (hi - lo) / 2;
    std::nth_element(order_.begin() + std::ptrdiff_t(lo), order_.begin() + std::ptrdiff_t(mid),
                     order_.begin() + std::ptrdiff_t(hi),
                     [&](std::size_t a, std::size_t b) { return points_[a][axis] < points_[b][axis]; });
    const std::size_t left = build(lo, mid);
    const std::size_t right = build(mid, hi);
    nodes_[k].left = left;
    nodes_[k].right = right;
    return k;
  }

  void visit(std::size_t k, const Eigen::Vector3d& q, Best& b) const
  {
    const Node& n = nodes_[k];
    if (n.left == none) {
      for (std::size_t i = n.lo; i < n.hi; ++i) {
        const double d = (sorted_[i] - q).squaredNorm();
        if (d < b.distance) {
          b.distance = d;
          b.index = order_[i];
        }
      }
      return;
    }
    double dl = box_distance(nodes_[n.left], q), dr = box_distance(nodes_[n.right], q);
    std::size_t first = n.left, second = n.right;
    if (dr < dl) {
      std::swap(first, second);
      std::swap(dl, dr);
    }
    if (dl < b.distance) visit(first, q, b);
    if (dr < b.distance) visit(second, q, b);
  }

  std::vector<Eigen::Vector3d> points_, sorted_;
  std::vector<std::size_t> order_;
  std::vector<Node> nodes_;
};

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_GEOMETRY_H
