// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_PYRAMID_BUILD_H
#define CGAL_WM_INTERNAL_PYRAMID_BUILD_H

// The construction of a Mesh_pyramid (build_pyramid()), in stages: the input read through the
// vertex point map and checked, a working Surface_mesh of it, the collapses recorded by a
// visitor of CGAL's edge_collapse (weights on the finer level of every step, then the frame
// faces on the coarser one), and the assembly. Included at the end of pyramid.h.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/collapse_policies.h>
#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/internal/named_parameters.h>
#include <cgal_wm/internal/pyramid_rows.h>
#include <cgal_wm/internal/relaxation_weights.h>
#include <cgal_wm/pyramid.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Named_function_parameters.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Edge_collapse_visitor_base.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <string>
#include <utility>
#include <vector>

namespace cgal_wm {
namespace internal {

template <typename SM, typename IdMap>
struct Pyramid_recorder : CGAL::Surface_mesh_simplification::Edge_collapse_visitor_base<SM> {
  using vertex_descriptor = typename boost::graph_traits<SM>::vertex_descriptor;

  // Copied by value into edge_collapse: all state lives behind the pointers.
  Pyramid_rows* rows;
  std::vector<std::pair<vertex_descriptor, double>>* scratch;
  std::size_t* current_vertices;
  IdMap ids;
  Relaxation_options options;
  Index survivor = 0;
  bool* missed_collapse; // a collapse reported without OnCollapsing
  bool pending = false;

  template <typename Profile, typename Point>
  void OnCollapsing(const Profile& p, const boost::optional<Point>& placement)
  {
    const SM& sm = p.surface_mesh();
    // A placement at p0 keeps v0's position (and identity) on v1's handle: v1 is the one
    // removed. See docs/algorithm.md §3 and CGAL_NOTES on the surviving handle.
    const bool keep_v0 = (*placement == p.p0());
    const vertex_descriptor removed = keep_v0 ? p.v1() : p.v0();
    const vertex_descriptor kept = keep_v0 ? p.v0() : p.v1();
    rows->begin_step(get(ids, removed), get(ids, kept));
    std::vector<std::pair<vertex_descriptor, double>>& row = *scratch;
    const auto vpm = p.vertex_point_map();
    relaxation_weights(removed, sm, vpm, options, row);
    if (row.size() == 1 && row[0].first == removed) {
      // The removed vertex has no usable difference: subdivide it as its 1-ring average,
      // since it has no value of its own on the coarser level.
      row.clear();
      for (auto u : CGAL::vertices_around_target(removed, sm)) row.emplace_back(u, 1.);
      for (auto& e : row) e.second = 1. / double(row.size());
    }
    rows->add_row(get(ids, removed), row, ids);
    for (auto u : CGAL::vertices_around_target(removed, sm)) {
      relaxation_weights(u, sm, vpm, options, row);
      rows->add_row(get(ids, u), row, ids);
    }
    survivor = get(ids, kept);
    *missed_collapse = false;
    pending = true;
  }

  template <typename Profile>
  void OnCollapsed(const Profile& p, const vertex_descriptor& v_kept)
  {
    if (!pending) {
      *missed_collapse = true;
      return;
    }
    pending = false;
    const SM& sm = p.surface_mesh();
    put(ids, v_kept, survivor);
    for (auto h : CGAL::halfedges_around_target(v_kept, sm)) {
      if (CGAL::is_border(h, sm)) continue;
      // face (a, m, b) with h: a -> m and next(h): m -> b
      rows->add_frame_pair(get(ids, target(next(h, sm), sm)), get(ids, source(h, sm)));
    }
    rows->end_step();
    --*current_vertices;
  }
};

// The mesh the collapses run on: the input positions as doubles, with the input's vertex
// index of every vertex in the property `ids` (collapses move it to the surviving handle).
struct Pyramid_working_mesh {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
  using Id_map = Mesh::Property_map<Mesh::Vertex_index, Index>;

  template <typename Point>
  Pyramid_working_mesh(const std::vector<Point>& positions, const std::vector<Face_indices>& faces)
  {
    std::vector<Kernel::Point_3> points;
    points.reserve(positions.size());
    for (const auto& p : positions)
      points.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
    mesh = make_surface_mesh(points, faces);
    for (auto e : edges(mesh))
      if (mesh.point(source(e, mesh)) == mesh.point(target(e, mesh)))
        throw Invalid_mesh_error("cgal_wm: the mesh has zero-length edges; merge the duplicated vertices "
                                 "first (e.g. CGAL::Polygon_mesh_processing::remove_degenerate_edges)");
    ids = mesh.add_property_map<Mesh::Vertex_index, Index>("v:cgal_wm_id", 0).first;
    for (auto v : vertices(mesh)) put(ids, v, Index(v.idx()));
  }

  // The faces left, as input vertex indices.
  std::vector<Face_indices> faces_by_id() const
  {
    std::vector<Face_indices> out;
    for (auto f : faces(mesh)) {
      Face_indices t{};
      int k = 0;
      for (auto v : CGAL::vertices_around_face(halfedge(f, mesh), mesh)) t[k++] = get(ids, v);
      out.push_back(t);
    }
    return out;
  }

  Mesh mesh;
  Id_map ids;
};

// Collapses `w` down to `coarse_vertices` vertices (or until no collapse is allowed) with the
// Garland-Heckbert half-edge collapses of docs/algorithm.md §3, recording every step in `rows`.
inline void record_collapses(Pyramid_working_mesh& w, const Pyramid_settings& settings, Pyramid_rows& rows)
{
  namespace SMS = CGAL::Surface_mesh_simplification;
  using SM = Pyramid_working_mesh::Mesh;
  SM& sm = w.mesh;
  const std::size_t coarse_vertices = settings.coarse_vertices;
  const Quality_filter filter(settings.min_triangle_angle, settings.max_normal_change);
  const bool closed = CGAL::is_closed(sm); // collapses never open a closed mesh
  std::size_t current = num_vertices(sm);
  bool missed = false;
  using GH = SMS::GarlandHeckbert_plane_policies<SM, Pyramid_working_mesh::Kernel>;
  const Quadric_half_edge_policies<SM, GH> policies(sm, !closed);
  rows.reserve(current - coarse_vertices, current);
  std::vector<std::pair<SM::Vertex_index, double>> scratch;
  Vertex_count_stop stop{&current, coarse_vertices};
  Pyramid_recorder<SM, Pyramid_working_mesh::Id_map> visitor;
  visitor.rows = &rows;
  visitor.scratch = &scratch;
  visitor.current_vertices = &current;
  visitor.ids = w.ids;
  visitor.options.uniform = settings.uniform_weights;
  visitor.options.relax_boundary = settings.relax_boundary;
  visitor.options.may_have_border = !closed;
  visitor.missed_collapse = &missed;
  SMS::edge_collapse(sm, stop,
                     CGAL::parameters::get_cost(policies.cost())
                         .get_placement(policies.placement())
                         .filter(filter)
                         .visitor(visitor));
  rows.end_recording();
  if (missed)
    throw Invalid_mesh_error("cgal_wm: the simplification collapsed an edge outside the recorded sequence "
                             "(zero-length edge); clean the mesh first");
}

// build_pyramid() with the point kernel given: its implementation, and the constructor of
// Mesh_pyramid (the only function that fills one).
template <typename Kernel, typename TriangleMesh, typename NamedParameters>
Mesh_pyramid<Kernel> build_pyramid_impl(const TriangleMesh& tm, std::size_t coarse_vertices,
                                        const NamedParameters& np)
{
  const auto vpm = point_map_of(tm, np);
  check_input_mesh(tm, vpm);
  Mesh_pyramid<Kernel> pyr;
  pyr.original_ = read_positions<TriangleMesh, decltype(vpm), typename Kernel::Point_3>(tm, vpm);
  pyr.fine_faces_ = read_faces(tm, make_vertex_indices(tm));
  const std::size_t N = pyr.original_.size();
  if (coarse_vertices == 0 || coarse_vertices >= N)
    throw Invalid_mesh_error("cgal_wm: the coarse level must have between 1 and " + std::to_string(N - 1) +
                             " vertices for this mesh of " + std::to_string(N) + " vertices (asked: " +
                             std::to_string(coarse_vertices) + ")");
  {
    using CGAL::parameters::choose_parameter;
    using CGAL::parameters::get_parameter;
    const Relaxation_options relaxation = relaxation_options(np);
    pyr.settings_.coarse_vertices = coarse_vertices;
    pyr.settings_.min_triangle_angle =
        choose_parameter(get_parameter(np, internal_np::min_triangle_angle), defaults::min_triangle_angle);
    pyr.settings_.max_normal_change =
        choose_parameter(get_parameter(np, internal_np::max_normal_change), defaults::max_normal_change);
    pyr.settings_.uniform_weights = relaxation.uniform;
    pyr.settings_.relax_boundary = relaxation.relax_boundary;
  }
  Pyramid_working_mesh w(pyr.original_, pyr.fine_faces_);
  record_collapses(w, pyr.settings_, pyr.rows_);
  pyr.coarse_faces_ = w.faces_by_id();
  pyr.removal_step_.assign(N, Index(pyr.rows_.steps.size()));
  for (std::size_t s = 0; s < pyr.rows_.steps.size(); ++s) pyr.removal_step_[pyr.rows_.steps[s].removed] = Index(s);
  return pyr;
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_PYRAMID_BUILD_H
