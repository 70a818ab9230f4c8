// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_METRICS_H
#define CGAL_WM_METRICS_H

/// \file metrics.h
/// Imperceptibility measures: how far one surface is from another, relative to the
/// bounding-box diagonal of the reference.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/internal/geometry.h>
#include <cgal_wm/internal/geometry_parameters.h>
#include <cgal_wm/internal/indexed_mesh.h>

#include <CGAL/Named_function_parameters.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/boost/graph/named_params_helper.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <random>
#include <vector>

namespace cgal_wm {

/// \defgroup cgal_wm_metrics Metrics

namespace internal {
// Option values of surface_distance(), initialised to its defaults.
struct Surface_distance_settings {
  double samples_per_face = 2.;
  unsigned random_seed = 12345u;
};
} // namespace internal

/// \ingroup cgal_wm_metrics
/// The defaults of the named parameters of `surface_distance()`, by name
/// (`metrics_defaults.samples_per_face`, `metrics_defaults.random_seed`).
inline constexpr internal::Surface_distance_settings metrics_defaults{};

/// \ingroup cgal_wm_metrics
/// Length of the bounding-box diagonal of `tm`.
/// \tparam TriangleMesh a model of `VertexListGraph`
/// \param tm the mesh
/// \param np optional named parameters:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the mesh's points}
///     \cgalParamDefault{`get_const_property_map(CGAL::vertex_point\, tm)`}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
double bounding_box_diagonal(const TriangleMesh& tm, const NamedParameters& np = CGAL::parameters::default_values())
{
  return internal::diagonal_of(internal::bbox_of(tm, internal::point_map_of(tm, np)));
}

/// \ingroup cgal_wm_metrics
/// Largest side of the axis-aligned bounding box of `tm` (the "largest dimension of the
/// object" in which the watermark threshold is expressed).
/// \tparam TriangleMesh a model of `VertexListGraph`
/// \param tm the mesh
/// \param np optional named parameters: `vertex_point_map`, as for `bounding_box_diagonal()`
template <typename TriangleMesh, typename NamedParameters = CGAL::parameters::Default_named_parameters>
double largest_bounding_box_side(const TriangleMesh& tm, const NamedParameters& np = CGAL::parameters::default_values())
{
  return internal::largest_side_of(internal::bbox_of(tm, internal::point_map_of(tm, np)));
}

namespace internal {

// Checks what sampling and distance queries need of one side of surface_distance() besides
// finite coordinates: faces, and a positive, finite total area (the area-weighted sampler draws
// from [0, total area), which must be a finite, non-empty interval).
template <typename TriangleMesh, typename VertexPointMap>
void check_measurable(const TriangleMesh& tm, const VertexPointMap& vpm, const char* what)
{
  if (faces(tm).first == faces(tm).second)
    throw Invalid_mesh_error(std::string("cgal_wm: ") + what + " has no faces; no surface distance can be measured");
  const double area =
      CGAL::to_double(CGAL::Polygon_mesh_processing::area(tm, CGAL::parameters::vertex_point_map(vpm)));
  if (!(area > 0.) || !std::isfinite(area))
    throw Invalid_mesh_error(std::string("cgal_wm: ") + what + " has " + (area > 0. ? "an infinite" : "zero") +
                             " surface area; no surface distance can be measured");
}

// The corners of every face of `tm` in the order of `faces(tm)`, from the face's halfedge.
template <typename TriangleMesh, typename VertexPointMap>
std::vector<std::array<typename boost::property_traits<VertexPointMap>::value_type, 3>>
face_corners(const TriangleMesh& tm, const VertexPointMap& vpm)
{
  std::vector<std::array<typename boost::property_traits<VertexPointMap>::value_type, 3>> corners;
  for (auto f : faces(tm)) {
    const auto h = halfedge(f, tm);
    corners.push_back({get(vpm, source(h, tm)), get(vpm, target(h, tm)), get(vpm, target(next(h, tm), tm))});
  }
  return corners;
}

// One random sample on a face: the face (its position in `faces(tm)`) and the point's
// coordinates along the face's two edges from its first corner.
struct Area_draw {
  std::size_t face;
  double u, w;
};

template <typename Point>
Point draw_point(const std::array<Point, 3>& c, const Area_draw& d)
{
  return c[0] + d.u * (c[1] - c[0]) + d.w * (c[2] - c[0]);
}

// `samples_per_face` x (number of faces) draws, uniform by area over the faces of `corners`,
// from a std::mt19937_64 seeded with `seed`. Degenerate faces are never drawn.
template <typename Point>
std::vector<Area_draw> area_draws(const std::vector<std::array<Point, 3>>& corners, double samples_per_face,
                                  unsigned seed)
{
  std::vector<double> cumulative; // running sum of the face areas
  double total = 0.;
  for (const auto& c : corners) {
    total += std::sqrt(CGAL::to_double(CGAL::squared_area(c[0], c[1], c[2])));
    cumulative.push_back(total);
  }
  std::vector<Area_draw> draws;
  const auto count = std::size_t(samples_per_face * double(corners.size()));
  if (!(total > 0.) || count == 0) return draws;
  std::mt19937_64 gen(seed);
  auto unit = [&gen] { return double(gen() >> 11) * 0x1.0p-53; }; // [0, 1), the same on every platform
  draws.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double at = unit() * total;
    const std::size_t f = std::min<std::size_t>(
        std::size_t(std::upper_bound(cumulative.begin(), cumulative.end(), at) - cumulative.begin()), corners.size() - 1);
    double u = unit(), w = unit();
    if (u + w > 1.) {
      u = 1. - u;
      w = 1. - w;
    }
    draws.push_back({f, u, w});
  }
  return draws;
}

// The vertices of `from` and the points of area_draws() on its faces, so that the same meshes
// and seed always give the same samples. (CGAL 5.5's sample_triangle_mesh() seeds only the
// choice of the face: the point within it comes from CGAL's default generator, which differs
// from run to run.)
template <typename TriangleMesh, typename VertexPointMap>
std::vector<typename boost::property_traits<VertexPointMap>::value_type>
area_samples(const TriangleMesh& tm, const VertexPointMap& vpm, double samples_per_face, unsigned seed)
{
  std::vector<typename boost::property_traits<VertexPointMap>::value_type> samples;
  for (auto v : vertices(tm)) samples.push_back(get(vpm, v));
  const auto corners = face_corners(tm, vpm);
  for (const auto& d : area_draws(corners, samples_per_face, seed)) samples.push_back(draw_point(corners[d.face], d));
  return samples;
}

// Samples of `from` (area_samples()), each with its distance to the surface of `to`.
template <typename TriangleMesh, typename VpmFrom, typename VpmTo>
void sample_distances(const TriangleMesh& from, const VpmFrom& vpm_from, const TriangleMesh& to, const VpmTo& vpm_to,
                      double samples_per_face, unsigned seed, std::vector<double>& out)
{
  const auto samples = area_samples(from, vpm_from, samples_per_face, seed);
  Face_tree<TriangleMesh, VpmTo> tree(faces(to).first, faces(to).second, to, vpm_to);
  tree.accelerate_distance_queries();
  for (const auto& p : samples) out.push_back(std::sqrt(CGAL::to_double(tree.squared_distance(p))));
}

} // namespace internal

/// \ingroup cgal_wm_metrics
/// Distances between two surfaces `a` and `b`, as fractions of the bounding-box diagonal of
/// `a`: pooled over the samples of both surfaces, and each way.
struct Surface_distance {
  /// Root mean square of the point-to-surface distances of the samples of both surfaces.
  double rms = 0.;
  /// Largest of those distances: a symmetric Hausdorff distance estimated on the samples.
  double max = 0.;
  /// The diagonal used for normalisation, in model units.
  double diagonal = 0.;
  /// One-sided: RMS of the distances from the samples of `a` to the surface of `b`.
  double rms_a_to_b = 0.;
  /// One-sided: RMS of the distances from the samples of `b` to the surface of `a`.
  double rms_b_to_a = 0.;
  /// One-sided: largest distance from a sample of `a` to the surface of `b`.
  double max_a_to_b = 0.;
  /// One-sided: largest distance from a sample of `b` to the surface of `a`.
  double max_b_to_a = 0.;
  /// The larger of the two one-sided RMS distances, the measure of a surface-RMS budget
  /// (`Embedding_options::target_surface_rms`).
  double larger_rms() const { return std::max(rms_a_to_b, rms_b_to_a); }
};

namespace internal {

// The distances of the samples of `a` to `b` (`ab`) and of `b` to `a` (`ba`), in model units,
// summarised relative to `diagonal` (not normalised when it is 0).
inline Surface_distance summarize_distances(const std::vector<double>& ab, const std::vector<double>& ba,
                                            double diagonal)
{
  Surface_distance d;
  d.diagonal = diagonal;
  const double unit = diagonal > 0. ? diagonal : 1.;
  auto side = [unit](const std::vector<double>& x, double& rms, double& max, double& sum) {
    for (double v : x) {
      sum += v * v;
      max = std::max(max, v);
    }
    rms = x.empty() ? 0. : std::sqrt(sum / double(x.size())) / unit;
    max /= unit;
  };
  double s_ab = 0., s_ba = 0.;
  side(ab, d.rms_a_to_b, d.max_a_to_b, s_ab);
  side(ba, d.rms_b_to_a, d.max_b_to_a, s_ba);
  const std::size_t n = ab.size() + ba.size();
  d.rms = n ? std::sqrt((s_ab + s_ba) / double(n)) / unit : 0.;
  d.max = std::max(d.max_a_to_b, d.max_b_to_a);
  return d;
}

// surface_distance() of one reference surface to many surfaces with its connectivity (the
// marked candidates of a surface-RMS search), the same samples and distances: the reference's
// samples and AABB tree are made once, and every query starts from the sample's counterpart
// on the other surface (the same vertex, or the same point of the same face), a point of that
// surface, which spares the search for a starting point. `points` and `triangles` must form
// an oriented 2-manifold. Queries only read the trees: measure() may run on several threads.
template <typename Point>
class Surface_meter {
public:
  Surface_meter(const std::vector<Point>& points, const std::vector<Face_indices>& triangles)
      : mesh_(make_surface_mesh(points, triangles)), vpm_(get(CGAL::vertex_point, mesh_)),
        corners_(face_corners(mesh_, vpm_)),
        draws_(area_draws(corners_, metrics_defaults.samples_per_face, metrics_defaults.random_seed)),
        tree_(faces(mesh_).first, faces(mesh_).second, mesh_, vpm_), diagonal_(diagonal_of(bbox_of(mesh_, vpm_)))
  {
    tree_.build();
  }
  // the tree points into mesh_
  Surface_meter(const Surface_meter&) = delete;
  Surface_meter& operator=(const Surface_meter&) = delete;

  // surface_distance(reference, the reference with its vertices moved to `moved`).
  Surface_distance measure(const std::vector<Point>& moved) const
  {
    CGAL_precondition(moved.size() == mesh_.number_of_vertices());
    Mesh b = mesh_;
    const auto vpm_b = get(CGAL::vertex_point, b);
    for (auto v : vertices(b)) put(vpm_b, v, moved[std::size_t(v)]);
    const auto corners_b = face_corners(b, vpm_b);
    Tree tree_b(faces(b).first, faces(b).second, b, vpm_b);
    tree_b.build();
    auto distance = [](const Tree& tree, const Point& p, const Point& hint) {
      return std::sqrt(CGAL::to_double(tree.squared_distance(p, hint)));
    };
    std::vector<double> ab, ba;
    const std::size_t n = moved.size();
    ab.reserve(n + draws_.size());
    for (std::size_t i = 0; i < n; ++i) ab.push_back(distance(tree_b, mesh_.point(Vertex(typename Mesh::size_type(i))), moved[i]));
    for (const auto& d : draws_)
      ab.push_back(distance(tree_b, draw_point(corners_[d.face], d), draw_point(corners_b[d.face], d)));
    const auto draws_b = area_draws(corners_b, metrics_defaults.samples_per_face, metrics_defaults.random_seed);
    ba.reserve(n + draws_b.size());
    for (std::size_t i = 0; i < n; ++i) ba.push_back(distance(tree_, moved[i], mesh_.point(Vertex(typename Mesh::size_type(i)))));
    for (const auto& d : draws_b)
      ba.push_back(distance(tree_, draw_point(corners_b[d.face], d), draw_point(corners_[d.face], d)));
    return summarize_distances(ab, ba, diagonal_);
  }

private:
  using Mesh = CGAL::Surface_mesh<Point>;
  using Vertex = typename Mesh::Vertex_index;
  using Vpm = typename boost::property_map<Mesh, CGAL::vertex_point_t>::type;
  using Tree = Face_tree<Mesh, Vpm>;
  Mesh mesh_;
  Vpm vpm_;
  std::vector<std::array<Point, 3>> corners_;
  std::vector<Area_draw> draws_;
  Tree tree_;
  double diagonal_;
};

} // namespace internal

/// \ingroup cgal_wm_metrics
/// Measures the distance between surfaces `a` (the reference) and `b` by sampling both (all
/// vertices plus `samples_per_face` random points per face on average, drawn uniformly by area
/// with `std::mt19937_64` from a fixed seed, so that the result is the same on every run) and
/// taking each sample's distance to the other surface through an AABB tree.
/// \tparam TriangleMesh a model of `FaceListGraph` (both meshes)
/// \param a, b the two meshes
/// \param np_a optional named parameters of `a` and of the measure:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the points of `a`}
///     \cgalParamDefault{`get_const_property_map(CGAL::vertex_point\, a)`}
///   \cgalParamNEnd
///   \cgalParamNBegin{samples_per_face}
///     \cgalParamDescription{random samples per face on average\, on each surface}
///     \cgalParamDefault{2}
///   \cgalParamNEnd
///   \cgalParamNBegin{random_seed}
///     \cgalParamDescription{seed of the sampler}
///     \cgalParamDefault{12345}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \param np_b optional named parameters of `b`:
/// \cgalNamedParamsBegin
///   \cgalParamNBegin{vertex_point_map}
///     \cgalParamDescription{the points of `b` (same point type as those of `a`)}
///     \cgalParamDefault{`get_const_property_map(CGAL::vertex_point\, b)`}
///   \cgalParamNEnd
/// \cgalNamedParamsEnd
/// \throws Invalid_mesh_error when either mesh has no faces, a non-finite coordinate, or a
///   total area that is zero or overflows (so that the call always returns or throws)
template <typename TriangleMesh, typename NamedParametersA = CGAL::parameters::Default_named_parameters,
          typename NamedParametersB = CGAL::parameters::Default_named_parameters>
Surface_distance surface_distance(const TriangleMesh& a, const TriangleMesh& b,
                                  const NamedParametersA& np_a = CGAL::parameters::default_values(),
                                  const NamedParametersB& np_b = CGAL::parameters::default_values())
{
  const double per_face = internal::parameter_or(np_a, internal_np::samples_per_face, metrics_defaults.samples_per_face);
  const unsigned seed = internal::parameter_or(np_a, CGAL::internal_np::random_seed, metrics_defaults.random_seed);
  const auto [vpm_a, vpm_b] = internal::checked_point_maps(a, np_a, "the first mesh", b, np_b, "the second mesh");
  internal::check_measurable(a, vpm_a, "the first mesh");
  internal::check_measurable(b, vpm_b, "the second mesh");
  if (!(per_face >= 0.) || !std::isfinite(per_face))
    throw Error("cgal_wm: surface_distance() takes a finite, non-negative number of samples per face");
  std::vector<double> ab, ba;
  internal::sample_distances(a, vpm_a, b, vpm_b, per_face, seed, ab);
  internal::sample_distances(b, vpm_b, a, vpm_a, per_face, seed, ba);
  return internal::summarize_distances(ab, ba, internal::diagonal_of(internal::bbox_of(a, vpm_a)));
}

} // namespace cgal_wm

#endif // CGAL_WM_METRICS_H
