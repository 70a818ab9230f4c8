// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_EXTRACTION_H
#define CGAL_WM_EXTRACTION_H

/// \file extraction.h
/// Extraction of watermark bits from a suspect in the original's connectivity
/// (docs/algorithm.md §5): replay the original's pyramid on the suspect down to the watermark
/// level and read each marked coordinate's offset from the original's analysed position.

#include <cgal_wm/exceptions.h>
#include <cgal_wm/level_selection.h>
#include <cgal_wm/record.h>

#include <string>
#include <vector>

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// How a bit is read from a marked coordinate's coarse offset. The record stores the name
/// (`extractor_name()`).
enum class Extractor {
  /// The sign of the offset (the paper's extractor).
  sign,
  /// The sign of the offset minus the mean offset of the vertex's 1-ring on the watermark
  /// level (never marked themselves): cancels any deformation that is smooth at the coarse
  /// scale, such as a translation or a gentle bend, at the price of some noise.
  differential
};

/// \ingroup cgal_wm_watermark
/// The name of `e` as a record stores it: "sign" or "differential".
inline std::string extractor_name(Extractor e) { return e == Extractor::differential ? "differential" : "sign"; }

/// \ingroup cgal_wm_watermark
/// The extractor called `name` ("sign" or "differential").
/// \throws Error for any other name.
inline Extractor extractor_from_name(const std::string& name)
{
  if (name == "sign") return Extractor::sign;
  if (name == "differential") return Extractor::differential;
  throw Error("cgal_wm: unknown extractor '" + name + "' (sign or differential)");
}

/// \ingroup cgal_wm_watermark
/// Extracts the bits of `record` from `suspect` (positions in the original's connectivity and
/// vertex order) with `extractor`: +1 or -1 per bit, in record order, 0 for an erasure (an
/// offset exactly zero, or a vertex flagged in `missing`; a missing neighbour is left out of
/// the differential mean).
/// \param level the original analysed on `record.level` (the reference positions and rings)
/// \param missing one flag per vertex, or `nullptr`
/// \pre `level.vertex_count() == record.level`, `suspect.size() == record.vertices`
template <typename Kernel>
std::vector<int> extract_watermark_bits(const Watermark_level<Kernel>& level,
                                        const std::vector<typename Kernel::Point_3>& suspect,
                                        const Watermark_record& record, Extractor extractor,
                                        const std::vector<char>* missing = nullptr)
{
  using Index = internal::Index;
  const auto coarse = level.pyramid().replay(suspect, record.level);
  const auto& reference = level.coarse_positions();
  auto offset = [&](Index v, unsigned c) {
    return CGAL::to_double(coarse[v][c]) - CGAL::to_double(reference[v][c]);
  };
  auto is_missing = [&](Index v) { return missing && (*missing)[v]; };
  std::vector<int> out;
  out.reserve(record.bits);
  for (const Marked_vertex& m : record.marked) {
    for (unsigned c = 0; c < m.bits; ++c) {
      if (is_missing(m.vertex)) {
        out.push_back(0);
        continue;
      }
      double d = offset(m.vertex, c);
      if (extractor == Extractor::differential) {
        double mean = 0.;
        std::size_t k = 0;
        for (Index u : level.ring(m.vertex))
          if (!is_missing(u)) {
            mean += offset(u, c);
            ++k;
          }
        if (k) d -= mean / double(k);
      }
      out.push_back(d > 0. ? 1 : (d < 0. ? -1 : 0));
    }
  }
  return out;
}

} // namespace cgal_wm

#endif // CGAL_WM_EXTRACTION_H
