// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_ATTACKS_REMARKING_H
#define CGAL_WM_ATTACKS_REMARKING_H

/// \file attacks/remarking.h
/// Multiple watermarking: a second owner marks the copy with this library and a key of their
/// own. It is the only attack that calls the embedder.

#include <cgal_wm/internal/attack_utils.h>
#include <cgal_wm/pyramid.h>
#include <cgal_wm/watermark.h>

#include <CGAL/Kernel_traits.h>

#include <string>

namespace cgal_wm {

/// \ingroup cgal_wm_attacks
/// Embeds a second watermark of `bits` bits with strength `strength` and the key `key` into
/// `tm` (its own pyramid; closed loop and threshold 0.03 as by default). `coarse_fraction`
/// sets the level as a fraction of the vertex count; 0 searches it as the first owner's
/// embedding does, which lands on the same level for the same bit count. The paper's Table 1
/// type A is 350 bits at α = 0.04 on a coarser level, type B 250 bits at α = 0.08 on the same
/// level. The connectivity is unchanged.
/// \tparam TriangleMesh a model of `FaceListGraph` with an internal point map
/// \pre `16 <= bits <= 4096`, `0 < strength <= 1`, `coarse_fraction` is 0 or in `(0, 0.5]`
/// \throws Error otherwise, or the embedder's errors on a mesh it cannot mark.
template <typename TriangleMesh>
void add_second_watermark(TriangleMesh& tm, const std::string& key, std::size_t bits, double strength,
                          double coarse_fraction = 0.)
{
  internal::require_parameter(bits >= 16 && bits <= 4096, "add_second_watermark() takes 16 to 4096 bits");
  internal::require_parameter(strength > 0. && strength <= 1., "add_second_watermark() takes a strength in (0, 1]");
  internal::require_parameter(coarse_fraction == 0. || (coarse_fraction > 0. && coarse_fraction <= 0.5),
                              "add_second_watermark() takes a coarse fraction of 0 (searched) or in (0, 0.5]");
  using Point = typename boost::property_traits<
      typename boost::property_map<TriangleMesh, CGAL::vertex_point_t>::type>::value_type;
  using Kernel = typename CGAL::Kernel_traits<Point>::Kernel;
  Embedding_options o;
  o.bits = bits;
  o.strength = strength;
  const std::size_t n = static_cast<std::size_t>(std::distance(vertices(tm).first, vertices(tm).second));
  if (coarse_fraction > 0.) o.coarse_vertices = std::max<std::size_t>(16, std::size_t(coarse_fraction * double(n)));
  const Watermark_embedder<Kernel> embedder(tm, o);
  set_positions(tm, embedder.embed(key).positions);
}

} // namespace cgal_wm

#endif // CGAL_WM_ATTACKS_REMARKING_H
