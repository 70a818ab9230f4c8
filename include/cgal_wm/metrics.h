// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_METRICS_H
#define CGAL_WM_METRICS_H

/// \file metrics.h
/// Imperceptibility measures: how far one surface is from another, relative to the
/// bounding-box diagonal of the reference.

#include <cgal_wm/internal/indexed_mesh.h>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Kernel_traits.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/boost/graph/properties.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_metrics Metrics

/// \ingroup cgal_wm_metrics
/// Distances between two surfaces, as fractions of the bounding-box diagonal of the first.
struct Surface_distance {
  /// Root mean square of the point-to-surface distances of the samples of both surfaces.
  double rms = 0.;
  /// Largest of those distances: a symmetric Hausdorff distance estimated on the samples.
  double max = 0.;
  /// The diagonal used for normalisation, in model units.
  double diagonal = 0.;
};

/// \ingroup cgal_wm_metrics
/// Length of the bounding-box diagonal of `tm`.
template <typename TriangleMesh>
double bounding_box_diagonal(const TriangleMesh& tm)
{
  const auto b = CGAL::Polygon_mesh_processing::bbox(tm);
  return std::sqrt(CGAL::square(b.xmax() - b.xmin()) + CGAL::square(b.ymax() - b.ymin()) +
                   CGAL::square(b.zmax() - b.zmin()));
}

/// \ingroup cgal_wm_metrics
/// Largest side of the axis-aligned bounding box of `tm` (the "largest dimension of the
/// object" in which the watermark threshold is expressed).
template <typename TriangleMesh>
double largest_bounding_box_side(const TriangleMesh& tm)
{
  const auto b = CGAL::Polygon_mesh_processing::bbox(tm);
  return std::max({b.xmax() - b.xmin(), b.ymax() - b.ymin(), b.zmax() - b.zmin()});
}

namespace internal {

template <typename TriangleMesh, typename Point>
void distances_to(const std::vector<Point>& samples, const TriangleMesh& target, std::vector<double>& out)
{
  using K = typename CGAL::Kernel_traits<Point>::Kernel;
  using Primitive = CGAL::AABB_face_graph_triangle_primitive<TriangleMesh>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
  Tree tree(faces(target).first, faces(target).second, target);
  tree.accelerate_distance_queries();
  for (const auto& p : samples) out.push_back(std::sqrt(CGAL::to_double(tree.squared_distance(p))));
}

} // namespace internal

/// \ingroup cgal_wm_metrics
/// Measures the distance between surfaces `a` (the reference) and `b` by sampling both (all
/// vertices plus `samples_per_face` random points per face on average, from a fixed seed) and
/// taking each sample's distance to the other surface through an AABB tree.
/// \tparam TriangleMesh a model of `FaceListGraph` with an internal point map
template <typename TriangleMesh>
Surface_distance surface_distance(const TriangleMesh& a, const TriangleMesh& b, double samples_per_face = 2.)
{
  namespace PMP = CGAL::Polygon_mesh_processing;
  using Point = typename boost::property_traits<
      typename boost::property_map<TriangleMesh, CGAL::vertex_point_t>::const_type>::value_type;
  Surface_distance d;
  d.diagonal = bounding_box_diagonal(a);
  std::vector<double> dist;
  for (int side = 0; side < 2; ++side) {
    const TriangleMesh& from = side ? b : a;
    const TriangleMesh& to = side ? a : b;
    std::vector<Point> pts;
    const std::size_t nf = static_cast<std::size_t>(std::distance(faces(from).first, faces(from).second));
    PMP::sample_triangle_mesh(from, std::back_inserter(pts),
                              CGAL::parameters::number_of_points_on_faces(std::size_t(samples_per_face * double(nf)))
                                  .do_sample_vertices(true)
                                  .do_sample_edges(false)
                                  .random_seed(12345u));
    internal::distances_to(pts, to, dist);
  }
  double s = 0.;
  for (double x : dist) {
    s += x * x;
    d.max = std::max(d.max, x);
  }
  if (!dist.empty()) d.rms = std::sqrt(s / double(dist.size()));
  if (d.diagonal > 0.) {
    d.rms /= d.diagonal;
    d.max /= d.diagonal;
  }
  return d;
}

} // namespace cgal_wm

#endif // CGAL_WM_METRICS_H
