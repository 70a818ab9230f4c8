// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_PYRAMID_LEVELS_H
#define CGAL_WM_PYRAMID_LEVELS_H

/// \file pyramid_levels.h
/// Working with the levels of a `Mesh_pyramid`: multiresolution filtering and enhancement
/// over a range of levels, and the mesh of one level. Included by pyramid.h.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/internal/pyramid_levels.h>
#include <cgal_wm/pyramid.h>

#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/number_utils.h>

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_pyramid
/// Multiresolution filtering and enhancement: multiplies by `factor` the details of every
/// step whose finer level lies in `(coarsest_level, finest_level]`, and resynthesises.
/// `factor = 0` removes those details (filtering), `factor = 2` doubles them (enhancement).
///
/// \param pyramid the pyramid
/// \param fine positions with the pyramid's connectivity (often `original_positions()`)
/// \param factor the detail scale
/// \param coarsest_level, finest_level the range of levels, as vertex counts;
///   `coarse_vertex_count() <= coarsest_level <= finest_level <= fine_vertex_count()`
/// \return the new fine positions.
/// \throws Mismatch_error if a level is outside the pyramid or `fine` has the wrong size.
template <typename Kernel>
std::vector<typename Kernel::Point_3>
scale_details(const Mesh_pyramid<Kernel>& pyramid, const std::vector<typename Kernel::Point_3>& fine,
              double factor, std::size_t coarsest_level, std::size_t finest_level)
{
  if (coarsest_level > finest_level) std::swap(coarsest_level, finest_level);
  const std::size_t s_begin = pyramid.steps_to(finest_level);
  const std::size_t s_end = pyramid.steps_to(coarsest_level);
  auto a = pyramid.analyze(fine, coarsest_level);
  for (std::size_t s = s_begin; s < s_end; ++s) {
    const auto [r0, r1] = pyramid.step_rows(s);
    for (std::size_t r = r0; r < r1; ++r) a.details[r] = a.details[r] * factor;
  }
  return pyramid.synthesize(a);
}

/// \ingroup cgal_wm_pyramid
/// Builds a mesh of level `a.level` of `pyramid` with the positions of `a` into `out`
/// (cleared first) and its internal point map (clearing a mesh may remove its other property
/// maps, so none is taken). Intermediate levels are obtained by replaying the recorded
/// collapses on the input connectivity.
/// \tparam TriangleMesh a model of `MutableFaceGraph`
/// \return the pyramid vertex index of each vertex of `out`, in the order of `vertices(out)`.
template <typename Kernel, typename TriangleMesh>
std::vector<internal::Index> extract_level_mesh(const Mesh_pyramid<Kernel>& pyramid,
                                                const Pyramid_analysis<Kernel>& a, TriangleMesh& out)
{
  using Index = internal::Index;
  const std::size_t S = pyramid.steps_to(a.level);
  if (a.positions.size() != pyramid.fine_vertex_count())
    throw Mismatch_error("cgal_wm: the analysis does not belong to this pyramid");
  const std::vector<internal::Face_indices> level_faces = internal::level_faces(pyramid, S);
  clear(out);
  auto vpm = get(CGAL::vertex_point, out);
  using Target = typename boost::property_traits<decltype(vpm)>::value_type;
  using vd = typename boost::graph_traits<TriangleMesh>::vertex_descriptor;
  const std::vector<Index> present = pyramid.vertices_at(a.level);
  std::vector<vd> handle(pyramid.fine_vertex_count());
  for (Index v : present) {
    handle[v] = add_vertex(out);
    const auto& p = a.positions[v];
    put(vpm, handle[v], Target(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())));
  }
  for (const auto& f : level_faces) {
    const std::array<vd, 3> tri{{handle[f[0]], handle[f[1]], handle[f[2]]}};
    CGAL::Euler::add_face(tri, out);
  }
  return present;
}

} // namespace cgal_wm

#endif // CGAL_WM_PYRAMID_LEVELS_H
