// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_ATTACKS_REMESHING_H
#define CGAL_WM_ATTACKS_REMESHING_H

/// \file attacks/remeshing.h
/// Attacks that change the connectivity: subdivision (CGAL's `Subdivision_method_3`),
/// isotropic remeshing (`Polygon_mesh_processing::isotropic_remeshing()`) and
/// vertex-clustering decimation, whose output is a triangle soup. (Edge-collapse
/// simplification is `simplify()` in attacks.h.) All are deterministic.

#include <cgal_wm/attacks/soup.h>
#include <cgal_wm/internal/attack_utils.h>

#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Subdivision_method_3/subdivision_masks_3.h>
#include <CGAL/Subdivision_method_3/subdivision_methods_3.h>

#include <algorithm>
#include <map>
#include <tuple>
#include <type_traits>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_attacks
/// A subdivision scheme of `subdivide()`.
enum class Subdivision_scheme {
  /// 1-to-4 split with the new vertices at edge midpoints and the old ones kept: the surface
  /// does not move (CGAL's `PTQ` refinement with the linear mask).
  midpoint,
  /// Kobbelt's √3 subdivision (`CGAL::Subdivision_method_3::Sqrt3_subdivision()`).
  sqrt3,
  /// Loop subdivision (`CGAL::Subdivision_method_3::Loop_subdivision()`).
  loop
};

namespace internal {

// CGAL's linear (midpoint) mask, keeping border vertices in place: in CGAL 5.5,
// Linear_mask_3::border_node() sets the new edge point but not the border vertex's point,
// and PTQ() then skips vertex_node() for that vertex, so its position was left uninitialised.
template <typename PolygonMesh, typename VertexPointMap>
class Midpoint_mask : public CGAL::Linear_mask_3<PolygonMesh, VertexPointMap> {
  using Base = CGAL::Linear_mask_3<PolygonMesh, VertexPointMap>;

public:
  Midpoint_mask(PolygonMesh* pmesh, VertexPointMap vpm) : Base(pmesh, vpm) {}
  // `edge` is the edge's halfedge on the mesh side, `vpt` the point of its target
  template <typename Halfedge, typename Point>
  void border_node(Halfedge edge, Point& ept, Point& vpt)
  {
    this->edge_node(edge, ept);
    vpt = get(this->vpmap, target(edge, *(this->pmesh)));
  }
};

} // namespace internal

/// \ingroup cgal_wm_attacks
/// Applies `steps` steps of `scheme` to `tm`. One midpoint or Loop step multiplies the face
/// count by 4, one √3 step by 3 (on a closed mesh). Wang et al.'s benchmark applies one step
/// of each.
/// \tparam TriangleMesh a model of `MutableFaceGraph`
/// \param tm the mesh, changed in place
/// \param scheme the subdivision scheme
/// \param steps subdivision steps
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `tm` is a triangle mesh and `1 <= steps <= 4`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void subdivide(TriangleMesh& tm, Subdivision_scheme scheme, unsigned steps = 1,
               const NamedParameters& np = CGAL::parameters::default_values())
{
  namespace SM3 = CGAL::Subdivision_method_3;
  internal::require_parameter(steps >= 1 && steps <= 4, "subdivide() takes 1 to 4 steps");
  internal::require_parameter(CGAL::is_triangle_mesh(tm), "subdivide() takes a triangle mesh");
  const auto vpm = internal::attack_point_map(tm, np);
  const auto p = CGAL::parameters::number_of_iterations(int(steps)).vertex_point_map(vpm);
  switch (scheme) {
  case Subdivision_scheme::midpoint:
    SM3::PTQ(tm, internal::Midpoint_mask<TriangleMesh, std::remove_const_t<decltype(vpm)>>(&tm, vpm), p);
    break;
  case Subdivision_scheme::sqrt3: SM3::Sqrt3_subdivision(tm, p); break;
  case Subdivision_scheme::loop: SM3::Loop_subdivision(tm, p); break;
  }
}

/// \ingroup cgal_wm_attacks
/// Isotropic remeshing with `CGAL::Polygon_mesh_processing::isotropic_remeshing()` to a target
/// edge length of `edge_length_factor` times the mean edge length of `tm` (1 = the mean edge
/// length), `iterations` iterations, borders remeshed too (not protected). Every vertex
/// moves and the connectivity changes.
/// \param tm the mesh, changed in place
/// \param edge_length_factor the target edge length, a multiple of the mean edge length
/// \param iterations remeshing iterations
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `tm` is a triangle mesh, `0.1 <= edge_length_factor <= 10`, `1 <= iterations <= 20`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void remesh_isotropically(TriangleMesh& tm, double edge_length_factor = 1., unsigned iterations = 3,
                          const NamedParameters& np = CGAL::parameters::default_values())
{
  internal::require_parameter(edge_length_factor >= 0.1 && edge_length_factor <= 10.,
                              "remesh_isotropically() takes an edge length factor in [0.1, 10]");
  internal::require_parameter(iterations >= 1 && iterations <= 20, "remesh_isotropically() takes 1 to 20 iterations");
  internal::require_parameter(CGAL::is_triangle_mesh(tm), "remesh_isotropically() takes a triangle mesh");
  const auto vpm = internal::attack_point_map(tm, np);
  double sum = 0.;
  std::size_t n = 0;
  for (auto e : edges(tm)) {
    const auto a = internal::as_vec3(get(vpm, source(e, tm))), b = internal::as_vec3(get(vpm, target(e, tm)));
    sum += std::sqrt(CGAL::square(a[0] - b[0]) + CGAL::square(a[1] - b[1]) + CGAL::square(a[2] - b[2]));
    ++n;
  }
  if (n == 0) return;
  CGAL::Polygon_mesh_processing::isotropic_remeshing(
      faces(tm), edge_length_factor * sum / double(n), tm,
      CGAL::parameters::number_of_iterations(iterations).vertex_point_map(vpm));
}

/// \ingroup cgal_wm_attacks
/// Vertex-clustering decimation (Rossignac–Borrel): the bounding box is cut into cubic cells
/// of side `cell_fraction` times its diagonal, the vertices of each cell are replaced by their
/// mean, and a triangle survives when its three vertices fall into three different cells
/// (once per cell triple). The result is, by design, a triangle soup: it usually has
/// non-manifold edges and vertices. A pipeline's usual cell is 1 % of the diagonal.
/// \param tm the mesh
/// \param cell_fraction the side of a cell, a fraction of the bounding-box diagonal
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin \cgalParamNBegin{vertex_point_map} \cgalParamDescription{the points of `tm`}
///   \cgalParamDefault{the internal point map of `tm`} \cgalParamNEnd \cgalNamedParamsEnd
/// \pre `1e-4 <= cell_fraction <= 0.5`
/// \throws Error otherwise.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
auto cluster_vertices(const TriangleMesh& tm, double cell_fraction,
                      const NamedParameters& np = CGAL::parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  internal::require_parameter(cell_fraction >= 1e-4 && cell_fraction <= 0.5,
                              "cluster_vertices() takes a cell size in [1e-4, 0.5] of the diagonal");
  const auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                                    get_const_property_map(CGAL::vertex_point, tm));
  using Point = typename boost::property_traits<std::remove_const_t<decltype(vpm)>>::value_type;
  const std::vector<internal::Vec3> p = internal::vertex_coordinates(tm, vpm);
  const CGAL::Bbox_3 b = internal::coordinates_bbox(p);
  const double cell = cell_fraction * internal::diagonal(b);
  std::map<std::tuple<long, long, long>, std::size_t> cell_of;
  std::vector<std::size_t> cluster(p.size());
  std::vector<internal::Vec3> sum;
  std::vector<std::size_t> count;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto key = std::make_tuple(long(std::floor((p[i][0] - b.xmin()) / cell)),
                                     long(std::floor((p[i][1] - b.ymin()) / cell)),
                                     long(std::floor((p[i][2] - b.zmin()) / cell)));
    const auto it = cell_of.emplace(key, sum.size()).first;
    if (it->second == sum.size()) {
      sum.push_back({{0., 0., 0.}});
      count.push_back(0);
    }
    cluster[i] = it->second;
    for (int c = 0; c < 3; ++c) sum[it->second][c] += p[i][c];
    ++count[it->second];
  }
  Triangle_soup<Point> soup;
  for (std::size_t k = 0; k < sum.size(); ++k)
    soup.points.emplace_back(sum[k][0] / double(count[k]), sum[k][1] / double(count[k]), sum[k][2] / double(count[k]));
  const auto vim = internal::make_vertex_indices(tm);
  std::map<std::array<std::size_t, 3>, bool> seen;
  for (const auto& f : internal::read_faces(tm, vim)) {
    const std::array<std::size_t, 3> t{{cluster[f[0]], cluster[f[1]], cluster[f[2]]}};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    std::array<std::size_t, 3> sorted = t;
    std::sort(sorted.begin(), sorted.end());
    if (seen.emplace(sorted, true).second) soup.triangles.push_back(t);
  }
  return soup;
}

} // namespace cgal_wm

#endif // CGAL_WM_ATTACKS_REMESHING_H
