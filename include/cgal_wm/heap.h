// Copyright (c) 2026 The cgal_wm authors. SPDX-License-Identifier: GPL-3.0-or-later
#ifndef CGAL_WM_HEAP_H
#define CGAL_WM_HEAP_H

/// \file heap.h
/// An opt-in setting of the C library's allocator for programs that detect or fingerprint
/// large meshes. A detection allocates and frees buffers of tens of megabytes again and again
/// (the N x M responses of the marked vertices and their filtered copies, the fields of the
/// filter search, the design matrices of the surface reading). glibc serves every block above
/// its mapping threshold (at most 32 MB, adjusted as blocks come and go) with a fresh mapping
/// and returns it to the system when freed, so every such buffer is paid again in page faults
/// as it is first written. Keeping freed memory in the heap removes that cost: on a
/// 103k-vertex original, `bench_detection` (which calls this unless given `--system-heap`)
/// measures a detection 12-16 % faster on two threads and 17-22 % faster on one, and a
/// detector read from a saved pyramid ready in 0.75 s instead of 1.1 s, for 6-8 % more peak
/// memory.
/// The `cgal_wm` command calls it at start. Nothing in the library calls it: it changes the
/// whole process, which is the program's choice.

#include <cstdlib> // the C library's own header first: it defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace cgal_wm {

/// \ingroup cgal_wm_watermark
/// On glibc, serves blocks of up to 1 GiB from the heap rather than from fresh mappings and
/// keeps up to 1 GiB of freed memory at the heap's top instead of returning it to the system
/// (`mallopt(M_MMAP_THRESHOLD)`, `mallopt(M_TRIM_THRESHOLD)`; this also stops glibc's own
/// adjustment of the threshold). Call it once, early, before threads start. Blocks a thread
/// other than the main one allocates above the size of a thread arena (64 MiB) are still
/// mapped. Elsewhere it does nothing.
/// \return whether the setting was made
inline bool reuse_freed_memory()
{
#if defined(__GLIBC__)
  constexpr int limit = 1 << 30;
  return mallopt(M_MMAP_THRESHOLD, limit) == 1 && mallopt(M_TRIM_THRESHOLD, limit) == 1;
#else
  return false;
#endif
}

} // namespace cgal_wm

#endif // CGAL_WM_HEAP_H
