// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_PYRAMID_H
#define CGAL_WM_PYRAMID_H

/// \file pyramid.h
/// The Burt–Adelson mesh pyramid: a progressive sequence of half-edge collapses ordered by
/// Garland–Heckbert quadrics, with Guskov's non-uniform relaxation as presmoothing and
/// subdivision operator and details in local frames (docs/algorithm.md §3).
///
/// Vertices are named by their index in the order of `vertices(tm)` of the mesh the pyramid
/// was built from; positions are passed around as `std::vector<Point_3>` in that order. A level
/// is named by its number of vertices: level `fine_vertex_count()` is the input,
/// level `coarse_vertex_count()` the coarsest.

#include <cgal_wm/defaults.h>
#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/indexed_mesh.h>
#include <cgal_wm/internal/named_parameters.h>
#include <cgal_wm/internal/pyramid_rows.h>
#include <cgal_wm/positions.h>
#include <cgal_wm/relaxation.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Kernel_traits.h>
#include <CGAL/Named_function_parameters.h>
#include <CGAL/boost/graph/Euler_operations.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_pyramid Pyramid
/// Multiresolution analysis, synthesis and filtering of triangle meshes.

/// \ingroup cgal_wm_pyramid
/// The result of analysing positions down to some level of a `Mesh_pyramid`.
template <typename Kernel>
struct Pyramid_analysis {
  using Point_3 = typename Kernel::Point_3;   ///< the kernel's point
  using Vector_3 = typename Kernel::Vector_3; ///< the kernel's vector
  /// The level reached, as a vertex count.
  std::size_t level = 0;
  /// One position per fine vertex. Vertices present at `level` hold their analysed
  /// (presmoothed) position there; a vertex removed on the way holds its position at the level
  /// where it was removed, which synthesis never reads.
  std::vector<Point_3> positions;
  /// The details of the steps above `level`, one per row of each step (see
  /// `Mesh_pyramid::step_rows()`), in local-frame coordinates (tangent, bitangent, normal).
  std::vector<Vector_3> details;
};

/// \ingroup cgal_wm_pyramid
/// The settings a `Mesh_pyramid` was built with: the named parameters of `build_pyramid()`
/// as they were resolved (defaults filled in), kept with the pyramid so that a saved pyramid
/// (pyramid_io.h) can be checked against the settings a caller expects.
struct Pyramid_settings {
  /// The coarse level asked for, as a vertex count (the pyramid may stop above it).
  std::size_t coarse_vertices = 0;
  double min_triangle_angle = defaults::min_triangle_angle; ///< `min_triangle_angle`, degrees
  double max_normal_change = defaults::max_normal_change;   ///< `max_normal_change`, degrees
  bool uniform_weights = false;                             ///< `uniform_weights`
  bool relax_boundary = true;                               ///< `relax_boundary`

  /// Field-by-field equality (the angles compared exactly).
  friend bool operator==(const Pyramid_settings& a, const Pyramid_settings& b)
  {
    return a.coarse_vertices == b.coarse_vertices && a.min_triangle_angle == b.min_triangle_angle &&
           a.max_normal_change == b.max_normal_change && a.uniform_weights == b.uniform_weights &&
           a.relax_boundary == b.relax_boundary;
  }
  /// Negation of `==`.
  friend bool operator!=(const Pyramid_settings& a, const Pyramid_settings& b) { return !(a == b); }
};

template <typename Kernel>
class Mesh_pyramid;

namespace internal {
template <typename Kernel>
struct Pyramid_file;
template <typename Kernel, typename TriangleMesh, typename NamedParameters>
Mesh_pyramid<Kernel> build_pyramid_impl(const TriangleMesh& tm, std::size_t coarse_vertices,
                                        const NamedParameters& np);
} // namespace internal

/// \ingroup cgal_wm_pyramid
/// A recorded Burt–Adelson pyramid: the collapse sequence and every relaxation weight it
/// needs, computed once from the positions of the mesh it was built from.
///
/// Every analysis with a pyramid is the same fixed linear operator on positions (plus the
/// detail computation in local frames): this is what lets detection replay the original's
/// pyramid on a suspect mesh. Build one with `build_pyramid()`.
///
/// \tparam Kernel a CGAL kernel with `double`-convertible coordinates (default `Epick`)
template <typename Kernel = CGAL::Exact_predicates_inexact_constructions_kernel>
class Mesh_pyramid {
public:
  using Point_3 = typename Kernel::Point_3;   ///< the kernel's point
  using Vector_3 = typename Kernel::Vector_3; ///< the kernel's vector
  using Index = internal::Index;              ///< a vertex, by its index in `vertices(tm)`
  using Face = internal::Face_indices;        ///< a face, as three vertex indices
  using Analysis = Pyramid_analysis<Kernel>;  ///< the result of an analysis

  /// One half-edge collapse: vertex `removed` (the paper's n) goes into its neighbour
  /// `survivor` (m), which keeps its position.
  using Step = internal::Pyramid_step;

  Mesh_pyramid() = default;

  /// Number of vertices of the input mesh.
  std::size_t fine_vertex_count() const { return original_.size(); }
  /// Number of vertices of the coarsest level.
  std::size_t coarse_vertex_count() const { return original_.size() - rows_.steps.size(); }
  /// Number of collapses, `fine_vertex_count() - coarse_vertex_count()`.
  std::size_t number_of_steps() const { return rows_.steps.size(); }
  /// The collapses, finest first: step `s` takes level `fine_vertex_count() - s` to the level
  /// below.
  const std::vector<Step>& steps() const { return rows_.steps; }
  /// The rows of step `s`, as `[first, last)` into the weight rows: the first row is the
  /// removed vertex, the others its 1-ring on the finer level of the step.
  std::pair<std::size_t, std::size_t> step_rows(std::size_t s) const
  {
    return {rows_.step_row_begin[s], rows_.step_row_begin[s + 1]};
  }
  /// The vertex of a weight row.
  Index row_vertex(std::size_t r) const { return rows_.row_vertex(r); }
  /// The relaxation weights of a row: `(vertex, weight)` pairs computed on the finer level of
  /// the step, from the original positions.
  std::vector<std::pair<Index, double>> row_weights(std::size_t r) const { return rows_.row_entries(r); }
  /// Total number of weight rows (and of details of a complete analysis).
  std::size_t number_of_rows() const { return rows_.number_of_rows(); }

  /// The positions of the input mesh.
  const std::vector<Point_3>& original_positions() const { return original_; }
  /// The faces of the input mesh as vertex-index triples.
  const std::vector<Face>& fine_faces() const { return fine_faces_; }
  /// The faces of the coarsest level.
  const std::vector<Face>& coarse_faces() const { return coarse_faces_; }
  /// The analysis of the input mesh down to the coarsest level: `analyze(original_positions())`,
  /// computed on each call (one pass over the rows, about the cost of a synthesis; the
  /// pyramid does not keep it, which saves about 160 bytes a vertex).
  Analysis original_analysis() const { return analyze(original_); }
  /// The settings the pyramid was built with.
  const Pyramid_settings& settings() const { return settings_; }

  /// Number of steps between the input and `level`; throws `Mismatch_error` when the pyramid
  /// has no such level.
  std::size_t steps_to(std::size_t level) const
  {
    if (level < coarse_vertex_count() || level > fine_vertex_count())
      throw Mismatch_error("cgal_wm: level " + std::to_string(level) + " is not in the pyramid [" +
                           std::to_string(coarse_vertex_count()) + ", " +
                           std::to_string(fine_vertex_count()) + "]");
    return fine_vertex_count() - level;
  }

  /// `true` when vertex `v` is present at `level`.
  bool is_present(Index v, std::size_t level) const
  {
    return removal_step_[v] >= steps_to(level);
  }
  /// The vertices present at `level`, in increasing index order.
  std::vector<Index> vertices_at(std::size_t level) const
  {
    const std::size_t s = steps_to(level);
    std::vector<Index> out;
    out.reserve(level);
    for (Index v = 0; v < removal_step_.size(); ++v)
      if (removal_step_[v] >= s) out.push_back(v);
    return out;
  }

  /// Analyses `fine` (one position per fine vertex) down to `level` with the recorded
  /// sequence and weights: presmoothing, downsampling, subdivision and details at every step.
  /// \pre `fine.size() == fine_vertex_count()` (else `Mismatch_error`)
  Analysis analyze(const std::vector<Point_3>& fine, std::size_t level) const
  {
    return run_analysis(fine, level, true);
  }
  /// Same as `analyze(fine, coarse_vertex_count())`.
  Analysis analyze(const std::vector<Point_3>& fine) const { return analyze(fine, coarse_vertex_count()); }

  /// Replays the original's analysis on `fine` down to `level` without computing details:
  /// the returned positions at `level` are a linear function of `fine`, directly comparable
  /// vertex by vertex with those of the original. Detection uses this.
  /// \pre `fine.size() == fine_vertex_count()` (else `Mismatch_error`)
  std::vector<Point_3> replay(const std::vector<Point_3>& fine, std::size_t level) const
  {
    return run_analysis(fine, level, false).positions;
  }
  /// Same as `replay(fine, coarse_vertex_count())`.
  std::vector<Point_3> replay(const std::vector<Point_3>& fine) const { return replay(fine, coarse_vertex_count()); }

  /// Synthesises the fine positions from an analysis (possibly edited: moved coarse
  /// positions, scaled details). Synthesis of an unmodified analysis reproduces the analysed
  /// positions up to rounding.
  /// \pre `a` comes from this pyramid (else `Mismatch_error`)
  std::vector<Point_3> synthesize(const Analysis& a) const
  {
    const std::size_t S = steps_to(a.level);
    if (a.positions.size() != fine_vertex_count() || a.details.size() != rows_.step_row_begin[S])
      throw Mismatch_error("cgal_wm: the analysis does not belong to this pyramid");
    std::vector<P3> s(a.positions.size());
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = internal::to_array(a.positions[i]);
    rows_.synthesize(s, S, a.details);
    std::vector<Point_3> out;
    out.reserve(s.size());
    for (const auto& p : s) out.emplace_back(p[0], p[1], p[2]);
    return out;
  }

  /// \name Linear operators on multi-channel scalar signals
  /// Both act in place on `values`, `channels` doubles per fine vertex (vertex-major). They are
  /// the linear parts of the pyramid: presmoothing only (`replay_channels`) and subdivision
  /// with zero details (`subdivide_channels`); with one channel per coordinate, replay gives
  /// the same numbers as `replay()`. The watermark embedding uses them to compute how a coarse
  /// edit reaches the re-analysed coarse level.
  /// @{

  /// Presmoothing of every step from the finest level down to `level`.
  void replay_channels(std::vector<double>& values, std::size_t channels, std::size_t level) const
  {
    rows_.replay_channels(values, channels, signal_steps(values, channels, level));
  }

  /// Synthesis with all details zero from `level` up to the finest level.
  void subdivide_channels(std::vector<double>& values, std::size_t channels, std::size_t level) const
  {
    rows_.subdivide_channels(values, channels, signal_steps(values, channels, level));
  }
  /// @}

private:
  using P3 = internal::Pyramid_rows::P3;

  template <typename K, typename TM, typename NP>
  friend Mesh_pyramid<K> internal::build_pyramid_impl(const TM&, std::size_t, const NP&);
  friend struct internal::Pyramid_file<Kernel>;

  std::size_t signal_steps(const std::vector<double>& values, std::size_t channels, std::size_t level) const
  {
    const std::size_t S = steps_to(level);
    if (values.size() != channels * fine_vertex_count())
      throw Mismatch_error("cgal_wm: signal size does not match the pyramid");
    return S;
  }

  Analysis run_analysis(const std::vector<Point_3>& fine, std::size_t level, bool with_details) const
  {
    if (fine.size() != fine_vertex_count())
      throw Mismatch_error("cgal_wm: " + std::to_string(fine.size()) + " positions given to a pyramid of " +
                           std::to_string(fine_vertex_count()) + " vertices");
    const std::size_t S = steps_to(level);
    std::vector<P3> s(fine.size());
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = internal::to_array(fine[i]);
    Analysis a;
    a.level = level;
    if (with_details) a.details.resize(rows_.step_row_begin[S]);
    rows_.analyze(s, S, with_details ? &a.details : nullptr);
    a.positions.reserve(s.size());
    for (const auto& p : s) a.positions.emplace_back(p[0], p[1], p[2]);
    return a;
  }

  std::vector<Point_3> original_;
  std::vector<Face> fine_faces_, coarse_faces_;
  std::vector<Index> removal_step_; // step that removes each vertex; number_of_steps() if never
  internal::Pyramid_rows rows_;     // the collapse sequence and its weight rows
  Pyramid_settings settings_;
};

/// \ingroup cgal_wm_pyramid
/// Builds the Burt–Adelson pyramid of `tm` down to `coarse_vertices` vertices.
///
/// The collapses are half-edge collapses chosen by CGAL's `edge_collapse` with the
/// Garland–Heckbert plane quadric cost evaluated at the kept endpoint; collapses that would
/// fold a triangle or create a needle or cap (see the named parameters) are refused. When the
/// refusals leave no collapsible edge before the requested level, the pyramid stops there:
/// check `coarse_vertex_count()`. The relaxation weights of every step are computed on the
/// finer mesh of the step from the input positions and recorded.
///
/// \tparam TriangleMesh a model of `FaceListGraph` and `HalfedgeGraph`
/// \param tm the input mesh
/// \param coarse_vertices the number of vertices of the coarsest level
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the points of `tm`}
///     \cgalParamDefault{the internal point map of `tm`}
///   \cgalParamNEnd
///   \cgalParamNBegin{cgal_wm::parameters::uniform_weights}
///     \cgalParamDescription{`bool`: the connectivity-only divided differences (+1\, +1\, -1\, -1) instead of the geometric ones}
///     \cgalParamDefault{`false`}
///   \cgalParamNEnd
///   \cgalParamNBegin{cgal_wm::parameters::relax_boundary}
///     \cgalParamDescription{`bool`: relax border vertices along the border in presmoothing and subdivision (`true`) or keep them fixed}
///     \cgalParamDefault{`true`}
///   \cgalParamNEnd
///   \cgalParamNBegin{cgal_wm::parameters::min_triangle_angle}
///     \cgalParamDescription{`double`\, degrees: a collapse may not create a triangle whose smallest angle is below this and below the smallest angle of the triangles it replaces}
///     \cgalParamDefault{`defaults::min_triangle_angle` (10)}
///   \cgalParamNEnd
///   \cgalParamNBegin{cgal_wm::parameters::max_normal_change}
///     \cgalParamDescription{`double`\, degrees: a collapse may not turn the normal of a surviving triangle by more than this}
///     \cgalParamDefault{`defaults::max_normal_change` (60)}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \return the pyramid; its vertex indices follow the order of `vertices(tm)`.
/// \throws Invalid_mesh_error if `tm` is empty, not a triangle mesh, not manifold, has isolated
///   vertices or zero-length edges, or if `coarse_vertices` is not in `[1, num_vertices(tm))`.
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
auto build_pyramid(const TriangleMesh& tm, std::size_t coarse_vertices,
                   const NamedParameters& np = CGAL::parameters::default_values())
{
  using VPM = typename CGAL::GetVertexPointMap<TriangleMesh, NamedParameters>::const_type;
  using Kernel = typename CGAL::Kernel_traits<typename boost::property_traits<VPM>::value_type>::Kernel;
  return internal::build_pyramid_impl<Kernel>(tm, coarse_vertices, np);
}

/// \ingroup cgal_wm_pyramid
/// Checks that `tm` has the vertex count and the faces (as vertex-index triples in the order
/// of `vertices(tm)`, up to face order and rotation) of the mesh `pyramid` was built from.
/// \throws Mismatch_error naming the first difference.
template <typename Kernel, typename TriangleMesh>
void check_same_connectivity(const Mesh_pyramid<Kernel>& pyramid, const TriangleMesh& tm)
{
  const auto nv = static_cast<std::size_t>(std::distance(vertices(tm).first, vertices(tm).second));
  if (nv != pyramid.fine_vertex_count())
    throw Mismatch_error("cgal_wm: the mesh has " + std::to_string(nv) + " vertices, the pyramid's mesh " +
                         std::to_string(pyramid.fine_vertex_count()) +
                         "; it needs the original's connectivity (resample it first)");
  auto canonical = [](std::vector<internal::Face_indices> fs) {
    for (auto& f : fs) std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
    std::sort(fs.begin(), fs.end());
    return fs;
  };
  std::vector<internal::Face_indices> mine;
  try {
    mine = internal::read_faces(tm, internal::make_vertex_indices(tm));
  } catch (const Invalid_mesh_error& e) {
    throw Mismatch_error(e.what());
  }
  if (canonical(mine) != canonical(pyramid.fine_faces()))
    throw Mismatch_error("cgal_wm: the mesh's faces differ from those of the pyramid's mesh; it needs the "
                         "original's connectivity and vertex order (resample it first)");
}

/// \ingroup cgal_wm_pyramid
/// Replays the analysis of `pyramid` on `tm` (a mesh with the original's connectivity and
/// vertex order, e.g. after resampling) down to `level`, and returns its positions there.
/// \param pyramid the pyramid
/// \param tm the mesh
/// \param level the level, as a vertex count
/// \param np optional named parameters among those below
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the points of `tm`}
///     \cgalParamDefault{the internal point map of `tm`}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \throws Mismatch_error if `tm` does not have the original's connectivity.
template <typename Kernel, typename TriangleMesh,
          typename NamedParameters = CGAL::parameters::Default_named_parameters>
std::vector<typename Kernel::Point_3>
replay_analysis(const Mesh_pyramid<Kernel>& pyramid, const TriangleMesh& tm, std::size_t level,
                const NamedParameters& np = CGAL::parameters::default_values())
{
  check_same_connectivity(pyramid, tm);
  std::vector<typename Kernel::Point_3> fine;
  for (const auto& p : get_positions(tm, np)) fine.emplace_back(CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z()));
  return pyramid.replay(fine, level);
}

} // namespace cgal_wm

#include <cgal_wm/internal/pyramid_build.h>
#include <cgal_wm/pyramid_levels.h>

#endif // CGAL_WM_PYRAMID_H
