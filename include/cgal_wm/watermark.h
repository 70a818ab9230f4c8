// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_WATERMARK_H
#define CGAL_WM_WATERMARK_H

/// \file watermark.h
/// The watermark, all stages (docs/algorithm.md §4–5). Include this, or the stage you need:
///
/// | header | stage |
/// |---|---|
/// | defaults.h | the default values, written once |
/// | level_selection.h | the level ladder, the analysed level, choice of the marked vertices, weak responders |
/// | internal/closed_loop.h | the closed-loop solver (detail) |
/// | embedding.h | `Embedding_options`, `Watermark_embedder`, `embed_watermark()` |
/// | extraction.h | `Extractor` (sign, differential), `extract_watermark_bits()` |
/// | copy_alignment.h | `Copy_detection_options`, `fit_corresponding_similarity()`, `align_copy()` |
/// | detection.h | `Detection_result`, `decide_watermark()`, `Watermark_detector`, `detect_watermark()` |
/// | pyramid_io.h | `write_pyramid_file()`, `read_pyramid_file()`: an original's pyramid saved for later detections |

#include <cgal_wm/copy_alignment.h>
#include <cgal_wm/defaults.h>
#include <cgal_wm/detection.h>
#include <cgal_wm/embedding.h>
#include <cgal_wm/extraction.h>
#include <cgal_wm/level_selection.h>
#include <cgal_wm/pyramid_io.h>

/// \defgroup cgal_wm_watermark Watermark
/// Embedding, extraction and decision.

#endif // CGAL_WM_WATERMARK_H
