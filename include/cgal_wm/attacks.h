// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_ATTACKS_H
#define CGAL_WM_ATTACKS_H

/// \file attacks.h
/// Attacks a watermark has to survive, as library functions with explicit parameters and a
/// seed, so that robustness figures can be reproduced. Single-resolution filtering is
/// `relax_mesh()` (relaxation.h) and multiresolution filtering `scale_details()` (pyramid.h).

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/random.h>
#include <cgal_wm/registration.h>

#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_ratio_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/boost/graph/Euler_operations.h>

#include <CGAL/Bbox_3.h>
#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <algorithm>
#include <cstdint>

namespace cgal_wm {

/// \defgroup cgal_wm_attacks Attacks

/// \ingroup cgal_wm_attacks
/// Adds independent uniform noise in `[-amplitude, amplitude] * largest_side` to every
/// coordinate of every vertex, where `largest_side` is the largest side of the mesh's
/// bounding box (the paper's noise attack uses `amplitude = 0.0045`). The noise is drawn from
/// `Keyed_generator(seed)`, vertex by vertex in the order of `vertices(tm)`, x then y then z.
/// \param np optional named parameters: `vertex_point_map` (default: internal point map).
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
void add_uniform_noise(TriangleMesh& tm, double amplitude, std::uint64_t seed,
                       const NamedParameters& np = CGAL::parameters::default_values())
{
  using CGAL::parameters::choose_parameter;
  using CGAL::parameters::get_parameter;
  auto vpm = choose_parameter(get_parameter(np, CGAL::internal_np::vertex_point),
                              get_property_map(CGAL::vertex_point, tm));
  using Point = typename boost::property_traits<decltype(vpm)>::value_type;
  CGAL::Bbox_3 bb;
  for (auto v : vertices(tm)) bb += get(vpm, v).bbox();
  const double a = amplitude * std::max({bb.xmax() - bb.xmin(), bb.ymax() - bb.ymin(), bb.zmax() - bb.zmin()});
  Keyed_generator g(seed);
  for (auto v : vertices(tm)) {
    const Point p = get(vpm, v);
    const double dx = a * (2. * g.uniform01() - 1.), dy = a * (2. * g.uniform01() - 1.),
                 dz = a * (2. * g.uniform01() - 1.);
    put(vpm, v, Point(CGAL::to_double(p.x()) + dx, CGAL::to_double(p.y()) + dy, CGAL::to_double(p.z()) + dz));
  }
}

/// \ingroup cgal_wm_attacks
/// A copy of `tm` whose vertices are stored in a random order (Fisher–Yates with
/// `Keyed_generator(seed)`); the surface is unchanged.
/// \tparam TriangleMesh a model of `MutableFaceGraph` with an internal point map
template <typename TriangleMesh>
TriangleMesh reorder_vertices(const TriangleMesh& tm, std::uint64_t seed)
{
  using vd = typename boost::graph_traits<TriangleMesh>::vertex_descriptor;
  const auto vim = internal::make_vertex_indices(tm);
  std::vector<vd> old;
  for (auto v : vertices(tm)) old.push_back(v);
  std::vector<std::size_t> perm(old.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  Keyed_generator g(seed);
  g.shuffle(perm);
  TriangleMesh out;
  std::vector<vd> fresh(old.size());
  for (std::size_t k = 0; k < perm.size(); ++k) {
    fresh[perm[k]] = add_vertex(out);
    put(get(CGAL::vertex_point, out), fresh[perm[k]], get(CGAL::vertex_point, tm, old[perm[k]]));
  }
  for (const auto& f : internal::read_faces(tm, vim)) {
    const std::array<vd, 3> t{{fresh[f[0]], fresh[f[1]], fresh[f[2]]}};
    CGAL::Euler::add_face(t, out);
  }
  return out;
}

/// \ingroup cgal_wm_attacks
/// A random similarity: rotation from a uniform random unit quaternion, scale log-uniform in
/// [`min_scale`, `max_scale`], translation uniform in a cube of side `translation`, all drawn
/// from `Keyed_generator(seed)`.
inline Similarity random_similarity(std::uint64_t seed, double translation = 1., double min_scale = 0.1,
                                    double max_scale = 10.)
{
  Keyed_generator g(seed);
  Eigen::Quaterniond q;
  do {
    q = Eigen::Quaterniond(2. * g.uniform01() - 1., 2. * g.uniform01() - 1., 2. * g.uniform01() - 1.,
                           2. * g.uniform01() - 1.);
  } while (q.norm() > 1. || q.norm() < 0.1);
  q.normalize();
  Similarity s;
  s.rotation = q.toRotationMatrix();
  s.scale = std::exp(std::log(min_scale) + g.uniform01() * (std::log(max_scale) - std::log(min_scale)));
  s.translation = Eigen::Vector3d(g.uniform01() - 0.5, g.uniform01() - 0.5, g.uniform01() - 0.5) * translation;
  return s;
}

/// \ingroup cgal_wm_attacks
/// Removes the part of `tm` beyond a plane perpendicular to axis `axis` (0, 1, 2 for x, y, z)
/// that cuts `fraction` of the bounding box's extent away from its `from_max` (or minimum)
/// side; the cut surface is left open. (The paper's cropping removes a quarter.)
/// \throws Error when CGAL's clipping fails (it does on camel.off).
template <typename TriangleMesh>
void crop(TriangleMesh& tm, int axis, double fraction, bool from_max)
{
  using Point = typename boost::property_traits<
      typename boost::property_map<TriangleMesh, CGAL::vertex_point_t>::type>::value_type;
  using K = typename CGAL::Kernel_traits<Point>::Kernel;
  const auto b = CGAL::Polygon_mesh_processing::bbox(tm);
  const double lo = b.min(axis), hi = b.max(axis);
  const double cut = from_max ? hi - fraction * (hi - lo) : lo + fraction * (hi - lo);
  double n[3] = {0., 0., 0.};
  n[axis] = from_max ? 1. : -1.; // clip() keeps the negative side
  const typename K::Plane_3 plane(n[0], n[1], n[2], from_max ? -cut : cut);
  try {
    CGAL::Polygon_mesh_processing::clip(tm, plane, CGAL::parameters::clip_volume(false));
  } catch (const std::exception& e) {
    // CGAL's clipping can fail on self-intersecting or very thin input (camel's legs)
    throw Error(std::string("cgal_wm: cropping failed inside CGAL's clip(): ") + e.what());
  }
}

/// \ingroup cgal_wm_attacks
/// QEM simplification with CGAL's default (Lindstrom–Turk) policies until about `keep` of the
/// edges (hence of the vertices) are left: the paper's "simplification A" removes 7/8.
template <typename TriangleMesh>
void simplify(TriangleMesh& tm, double keep)
{
  namespace SMS = CGAL::Surface_mesh_simplification;
  SMS::Count_ratio_stop_predicate<TriangleMesh> stop(keep);
  SMS::edge_collapse(tm, stop);
}

} // namespace cgal_wm

#endif // CGAL_WM_ATTACKS_H
