// The allocator settings of mercator's own programs (the CLI, the benchmarks), never of the
// library: process-wide state that a program chooses for itself.
#pragma once

#include <cstdlib>  // defines __GLIBC__ (features.h) before the test below

#if __has_include(<gnu/libc-version.h>) && !defined(__GLIBC__)  // glibc, its macro not yet seen
#error "__GLIBC__ is not defined yet: the settings below would be compiled out"
#endif
#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace mercator::program {

//! Keeps freed memory in the process for the next stage. The pipelines allocate and free arrays
//! of tens to hundreds of MB stage by stage (kd-tree, E, the sparse systems, meshes); by default
//! glibc maps each above 32 MB on its own and unmaps it when freed, and trims the heap top, so
//! the kernel zeroes and faults those pages in again at every stage (10% of a 100k-point
//! triangulate by perf). glibc before 2.35 refuses a threshold above 32 MB: then 32 MB, fixed
//! (not the dynamic one that a trim threshold alone would leave at its 128 kB start).
inline void keep_freed_memory_for_reuse() {
#ifdef __GLIBC__
  if (mallopt(M_MMAP_THRESHOLD, 1 << 30) == 0) mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace mercator::program
