// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_PYRAMID_LEVELS_H
#define CGAL_WM_INTERNAL_PYRAMID_LEVELS_H

// The connectivity of the intermediate levels of a Mesh_pyramid, for extract_level_mesh() and
// the level search: the recorded collapses replayed on the input connectivity.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/indexed_mesh.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/iterator.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace cgal_wm {
namespace internal {

// The neighbours of each of `n` vertices in `faces`, in increasing index order.
inline std::vector<std::vector<Index>> face_rings(std::size_t n, const std::vector<Face_indices>& faces)
{
  std::vector<std::vector<Index>> ring(n);
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) {
      ring[f[k]].push_back(f[(k + 1) % 3]);
      ring[f[k]].push_back(f[(k + 2) % 3]);
    }
  for (auto& r : ring) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  return ring;
}

// The connectivity of the levels of `pyramid`. The coarsest level's is the pyramid's own
// (`coarse_faces()`, nothing replayed); any other is reached by replaying the collapse
// sequence on the input connectivity, checked step by step. The walk goes down: reaching S
// steps after S' <= S collapses only the steps in between, so the levels of a search finest
// first cost one pass of the sequence in all; asking for a finer level than the current one
// starts over. Throws Mismatch_error if the sequence does not apply to the pyramid's own
// mesh. Not thread safe; the pyramid must outlive the walk. Once it has replayed a step it
// holds a Surface_mesh of the input's size.
template <typename Pyramid>
class Level_walk {
public:
  explicit Level_walk(const Pyramid& pyramid) : pyramid_(&pyramid) {}

  // The faces of the level after the first S collapses (S <= number_of_steps()), as
  // vertex-index triples.
  std::vector<Face_indices> faces(std::size_t S)
  {
    if (S == pyramid_->number_of_steps()) return pyramid_->coarse_faces();
    go_to(S);
    std::vector<Face_indices> out;
    out.reserve(sm_.number_of_faces());
    for (auto f : CGAL::faces(sm_)) {
      Face_indices t{};
      int k = 0;
      for (auto v : CGAL::vertices_around_face(halfedge(f, sm_), sm_)) t[k++] = id_[v];
      out.push_back(t);
    }
    return out;
  }

  // The 1-rings on the level after the first S collapses, one per fine vertex, each in
  // increasing index order; those of the vertices not in `present` (the level's) are empty.
  std::vector<std::vector<Index>> rings(std::size_t S, const std::vector<Index>& present)
  {
    const std::size_t N = pyramid_->fine_vertex_count();
    if (S == pyramid_->number_of_steps()) return face_rings(N, pyramid_->coarse_faces());
    go_to(S);
    std::vector<std::vector<Index>> out(N);
    for (Index v : present) {
      for (auto u : CGAL::vertices_around_target(halfedge(handle_[v], sm_), sm_)) out[v].push_back(id_[u]);
      std::sort(out[v].begin(), out[v].end());
    }
    return out;
  }

private:
  using SM = CGAL::Surface_mesh<CGAL::Exact_predicates_inexact_constructions_kernel::Point_3>;

  // Collapses the first S steps (S <= number_of_steps()).
  void go_to(std::size_t S)
  {
    if (!started_ || S < done_) restart();
    for (; done_ < S; ++done_) {
      const auto& st = pyramid_->steps()[done_];
      const auto h = halfedge(handle_[st.removed], handle_[st.survivor], sm_);
      if (!h.second || !CGAL::Euler::does_satisfy_link_condition(edge(h.first, sm_), sm_))
        throw Mismatch_error("cgal_wm: the pyramid's collapse sequence does not apply to its own mesh");
      // The connectivity of a half-edge collapse does not depend on the direction; only the
      // identity of the surviving handle does, and it is set here.
      const auto kept = CGAL::Euler::collapse_edge(edge(h.first, sm_), sm_);
      id_[kept] = st.survivor;
      handle_[st.survivor] = kept;
    }
  }

  void restart()
  {
    std::vector<SM::Point> pts(pyramid_->fine_vertex_count(), SM::Point(0, 0, 0));
    sm_ = make_surface_mesh(pts, pyramid_->fine_faces());
    handle_.assign(pts.size(), SM::Vertex_index());
    id_ = sm_.template add_property_map<SM::Vertex_index, Index>("v:cgal_wm_id", 0).first;
    for (auto v : vertices(sm_)) {
      handle_[v.idx()] = v;
      id_[v] = Index(v.idx());
    }
    done_ = 0;
    started_ = true;
  }

  const Pyramid* pyramid_;
  SM sm_;
  std::vector<SM::Vertex_index> handle_;
  typename SM::template Property_map<SM::Vertex_index, Index> id_;
  std::size_t done_ = 0;
  bool started_ = false;
};

// The faces of the level reached after the first S collapses of `pyramid`, as vertex-index
// triples; throws Mismatch_error if the sequence does not apply to the pyramid's own mesh.
template <typename Pyramid>
std::vector<Face_indices> level_faces(const Pyramid& pyramid, std::size_t S)
{
  return Level_walk<Pyramid>(pyramid).faces(S);
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_PYRAMID_LEVELS_H
