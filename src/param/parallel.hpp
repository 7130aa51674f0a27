//! \file parallel.hpp
//! Flat loops of the param module: TBB only where it pays off. The first TBB call of a process
//! costs about 8 ms (scheduler and worker start-up), more than the whole linear map of a mesh
//! with a few thousand vertices, so small ranges run serially on the calling thread.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

namespace mercator::param_detail {

//! Below this many elements a loop runs serially.
inline constexpr int kParallelMin = 20000;

//! body(tbb::blocked_range<int>) over [0, n).
template <class Body>
void parallel_range(int n, const Body& body) {
  if (n <= 0) return;
  if (n < kParallelMin)
    body(tbb::blocked_range<int>(0, n));
  else
    tbb::parallel_for(tbb::blocked_range<int>(0, n), body);
}

//! Sum of body(range, 0.0) over [0, n).
template <class Body>
double parallel_sum(int n, const Body& body) {
  if (n <= 0) return 0.0;
  if (n < kParallelMin) return body(tbb::blocked_range<int>(0, n), 0.0);
  return tbb::parallel_reduce(tbb::blocked_range<int>(0, n), 0.0, body,
                              [](double a, double b) { return a + b; });
}

}  // namespace mercator::param_detail
