// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_PYRAMID_LEVELS_H
#define CGAL_WM_INTERNAL_PYRAMID_LEVELS_H

// The connectivity of an intermediate level of a Mesh_pyramid, for extract_level_mesh():
// the recorded collapses replayed on the input connectivity.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/indexed_mesh.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/iterator.h>

#include <cstddef>
#include <vector>

namespace cgal_wm {
namespace internal {

// The faces of the level reached after the first S collapses of `pyramid`, as vertex-index
// triples; throws Mismatch_error if the sequence does not apply to the pyramid's own mesh.
template <typename Pyramid>
std::vector<Face_indices> level_faces(const Pyramid& pyramid, std::size_t S)
{
  if (S == pyramid.number_of_steps()) return pyramid.coarse_faces();
  using SM = CGAL::Surface_mesh<CGAL::Exact_predicates_inexact_constructions_kernel::Point_3>;
  std::vector<SM::Point> pts(pyramid.fine_vertex_count(), SM::Point(0, 0, 0));
  SM sm = make_surface_mesh(pts, pyramid.fine_faces());
  std::vector<SM::Vertex_index> handle(pts.size());
  auto id = sm.add_property_map<SM::Vertex_index, Index>("v:cgal_wm_id", 0).first;
  for (auto v : vertices(sm)) {
    handle[v.idx()] = v;
    id[v] = Index(v.idx());
  }
  for (std::size_t s = 0; s < S; ++s) {
    const auto& st = pyramid.steps()[s];
    const auto h = halfedge(handle[st.removed], handle[st.survivor], sm);
    if (!h.second || !CGAL::Euler::does_satisfy_link_condition(edge(h.first, sm), sm))
      throw Mismatch_error("cgal_wm: the pyramid's collapse sequence does not apply to its own mesh");
    // The connectivity of a half-edge collapse does not depend on the direction; only the
    // identity of the surviving handle does, and it is set here.
    const auto kept = CGAL::Euler::collapse_edge(edge(h.first, sm), sm);
    id[kept] = st.survivor;
    handle[st.survivor] = kept;
  }
  std::vector<Face_indices> out;
  for (auto f : faces(sm)) {
    Face_indices t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(halfedge(f, sm), sm)) t[k++] = id[v];
    out.push_back(t);
  }
  return out;
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_PYRAMID_LEVELS_H
