//! \file parallel.hpp
//! Flat loops shared by the modules: TBB only where it pays off. The first TBB call of a process
//! costs about 8 ms (scheduler and worker start-up), more than a whole linear map of a mesh with
//! a few thousand vertices, so short ranges run on the calling thread.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <functional>

namespace mercator::core_detail {

//! Ranges of this many elements or more run in parallel; shorter ones on the calling thread.
inline constexpr std::ptrdiff_t kParallelMin = 20000;

//! True when a loop over n elements should use TBB.
template <class Index>
constexpr bool runs_in_parallel(Index n) {
  return static_cast<std::ptrdiff_t>(n) >= kParallelMin;
}

//! body(tbb::blocked_range<Index>) over [0, n), split into chunks of at least `grain` when long.
template <class Index, class Body>
void for_range(Index n, const Body& body, Index grain = 1) {
  if (n <= 0) return;
  const tbb::blocked_range<Index> all(0, n, grain);
  if (runs_in_parallel(n))
    tbb::parallel_for(all, body);
  else
    body(all);
}

//! Chunks of a parallel reduction hold at most this many elements (and more than half as many).
inline constexpr std::ptrdiff_t kReduceGrain = 4096;

//! body(range, init) over [0, n), the partial results of a split combined by join. The split
//! depends on n and grain only (tbb::parallel_deterministic_reduce), not on the thread schedule:
//! floating-point sums, and what is decided from them, are the same in every run.
template <class T, class Index, class Body, class Join>
T reduce_range(Index n, T init, const Body& body, const Join& join, Index grain = 1) {
  if (n <= 0) return init;
  if (!runs_in_parallel(n)) return body(tbb::blocked_range<Index>(0, n, grain), init);
  const auto chunk = static_cast<Index>(std::max<std::ptrdiff_t>(grain, kReduceGrain));
  return tbb::parallel_deterministic_reduce(tbb::blocked_range<Index>(0, n, chunk), init, body,
                                            join);
}

//! Sum of body(range, 0.0) over [0, n).
template <class Index, class Body>
double sum_range(Index n, const Body& body, Index grain = 1) {
  return reduce_range(n, 0.0, body, std::plus<>(), grain);
}

//! least = min(least, i), safe against other threads doing the same (records the first failing
//! element of a parallel check).
template <class Index>
void keep_least(std::atomic<Index>& least, Index i) {
  Index seen = least.load();
  while (i < seen && !least.compare_exchange_weak(seen, i)) {
  }
}

}  // namespace mercator::core_detail
