// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_GEOMETRY_H
#define CGAL_WM_INTERNAL_GEOMETRY_H

// Geometry shared by registration, resampling, metrics and detection: point conversions, the
// AABB tree of a mesh's faces and the normal of a nearest-point hit, a k-d tree that reports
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

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_GEOMETRY_H
