// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_INTERNAL_WATERMARK_ORIGINAL_H
#define CGAL_WM_INTERNAL_WATERMARK_ORIGINAL_H

// The original as embedding and detection share it: its pyramid, its digest and measures, the
// collapse filter the pyramid was built with, and the analysed levels, built once each.
// Watermark_embedder and Watermark_detector hold it through a shared pointer; it is immutable
// but for the level cache, which is safe to use from several threads.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/level_selection.h>
#include <cgal_wm/pyramid.h>
#include <cgal_wm/record.h>

#include <CGAL/Bbox_3.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/copy_face_graph.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <type_traits>

namespace cgal_wm {
namespace internal {

template <typename Kernel>
class Watermark_original {
public:
  // Builds the pyramid of `tm` down to `coarse_vertices` with the given collapse filter
  // (and `vertex_point_map` from `np`).
  template <typename TriangleMesh, typename NamedParameters>
  Watermark_original(const TriangleMesh& tm, std::size_t coarse_vertices, double min_triangle_angle,
                     double max_normal_change, const NamedParameters& np)
      : pyramid_(internal::build_pyramid_impl<Kernel>(
            tm, coarse_vertices,
            parameters::min_triangle_angle(min_triangle_angle, parameters::max_normal_change(max_normal_change, np)))),
        min_triangle_angle_(min_triangle_angle), max_normal_change_(max_normal_change)
  {
    measure();
  }

  // Takes a pyramid built before (e.g. read from a file); its settings give the filter.
  explicit Watermark_original(Mesh_pyramid<Kernel>&& pyramid)
      : pyramid_(std::move(pyramid)), min_triangle_angle_(pyramid_.settings().min_triangle_angle),
        max_normal_change_(pyramid_.settings().max_normal_change)
  {
    measure();
  }

  const Mesh_pyramid<Kernel>& pyramid() const { return pyramid_; }
  std::uint64_t digest() const { return digest_; }
  double largest_side() const { return largest_side_; }
  double diagonal() const { return diagonal_; }
  double min_triangle_angle() const { return min_triangle_angle_; }
  double max_normal_change() const { return max_normal_change_; }

  // The analysed level of `n` vertices, built on first request (once, even when several
  // threads ask at the same time) and kept. The levels share one walk down the collapse
  // sequence (a mesh of the original's size, kept with the levels).
  const Watermark_level<Kernel>& level(std::size_t n) const
  {
    Slot* slot;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      auto& s = levels_[n];
      if (!s) s = std::make_unique<Slot>();
      slot = s.get();
    }
    std::call_once(slot->once, [&] {
      std::vector<std::vector<Index>> rings;
      { // the walk is shared by the levels, which a search asks for finest first
        const std::lock_guard<std::mutex> lock(walk_mutex_);
        if (!walk_) walk_.emplace(pyramid_);
        rings = walk_->rings(pyramid_.steps_to(n), pyramid_.vertices_at(n));
      }
      slot->level = std::make_unique<const Watermark_level<Kernel>>(pyramid_, n, std::move(rings));
    });
    return *slot->level;
  }

private:
  void measure()
  {
    const auto& pos = pyramid_.original_positions();
    CGAL::Bbox_3 bb;
    for (const auto& p : pos) bb += p.bbox();
    largest_side_ = std::max({bb.xmax() - bb.xmin(), bb.ymax() - bb.ymin(), bb.zmax() - bb.zmin()});
    diagonal_ = std::sqrt(CGAL::square(bb.xmax() - bb.xmin()) + CGAL::square(bb.ymax() - bb.ymin()) +
                          CGAL::square(bb.zmax() - bb.zmin()));
    digest_ = mesh_digest(pos, pyramid_.fine_faces());
  }

  struct Slot {
    std::once_flag once;
    std::unique_ptr<const Watermark_level<Kernel>> level;
  };

  const Mesh_pyramid<Kernel> pyramid_;
  double min_triangle_angle_, max_normal_change_;
  double largest_side_ = 0., diagonal_ = 0.;
  std::uint64_t digest_ = 0;
  mutable std::mutex mutex_;
  mutable std::map<std::size_t, std::unique_ptr<Slot>> levels_;
  mutable std::mutex walk_mutex_; // taken after a slot's once, never with mutex_
  mutable std::optional<Level_walk<Mesh_pyramid<Kernel>>> walk_;
};

// Whether `tm` (positions read through the `vertex_point_map` of `np`) is the original of
// `record`: same vertex and face counts and the same digest.
template <typename Kernel, typename TriangleMesh, typename NamedParameters>
bool is_original_of(const TriangleMesh& tm, const Watermark_record& record, const NamedParameters& np)
{
  const auto vpm = CGAL::parameters::choose_parameter(CGAL::parameters::get_parameter(np, CGAL::internal_np::vertex_point),
                                                      get_const_property_map(CGAL::vertex_point, tm));
  const auto pos = read_positions<TriangleMesh, decltype(vpm), typename Kernel::Point_3>(tm, vpm);
  const auto fs = read_faces(tm, make_vertex_indices(tm));
  return pos.size() == record.vertices && fs.size() == record.faces && mesh_digest(pos, fs) == record.original_digest;
}

// Checks that `pyramid` (e.g. read from a file) is the pyramid of `tm`, positions read through
// the `vertex_point_map` of `np`: built with these angles and the weights `np` asks for, from
// the same positions (bit for bit, in the same vertex order) and faces. Which level it must
// reach is for the caller to check.
// \throws Mismatch_error naming the first difference.
template <typename Kernel, typename TriangleMesh, typename NamedParameters>
void check_pyramid_of(const Mesh_pyramid<Kernel>& pyramid, const TriangleMesh& tm, double min_triangle_angle,
                      double max_normal_change, const NamedParameters& np)
{
  const Pyramid_settings& st = pyramid.settings();
  const Relaxation_options relaxation = relaxation_options(np);
  if (st.min_triangle_angle != min_triangle_angle || st.max_normal_change != max_normal_change ||
      st.uniform_weights != relaxation.uniform || st.relax_boundary != relaxation.relax_boundary)
    throw Mismatch_error("cgal_wm: the pyramid given was built with other angles or weights");
  const auto vpm = point_map_of(tm, np);
  if (read_positions<TriangleMesh, decltype(vpm), typename Kernel::Point_3>(tm, vpm) != pyramid.original_positions())
    throw Mismatch_error("cgal_wm: the pyramid given was not built from this original (positions differ)");
  try {
    check_same_connectivity(pyramid, tm);
  } catch (const Mismatch_error&) {
    throw Mismatch_error("cgal_wm: the pyramid given was not built from this original (faces differ)");
  }
}

// The pyramid's original as a mesh of type `TriangleMesh`, vertex i the pyramid's vertex i.
template <typename TriangleMesh, typename Kernel>
TriangleMesh original_mesh(const Mesh_pyramid<Kernel>& pyramid)
{
  auto sm = make_surface_mesh(pyramid.original_positions(), pyramid.fine_faces());
  if constexpr (std::is_same_v<TriangleMesh, decltype(sm)>) {
    return sm;
  } else {
    TriangleMesh tm;
    CGAL::copy_face_graph(sm, tm);
    return tm;
  }
}

} // namespace internal
} // namespace cgal_wm

#endif // CGAL_WM_INTERNAL_WATERMARK_ORIGINAL_H
