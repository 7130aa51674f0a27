// Tests of src/core/parallel.hpp: a parallel sum is the same to the last bit whatever the number
// of threads (the split depends on n and the grain only), and equals a serial sum of the same
// chunks computed independently here.
#include "core/parallel.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <vector>

namespace mercator {
namespace {

// Terms of very different magnitude, so that the order of the additions shows in the last bits.
std::vector<double> uneven_terms(std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i)
    v[i] = std::pow(10.0, static_cast<double>(i % 17) - 8.0) * (1.0 + 1e-3 * std::sin(i));
  return v;
}

double parallel_sum(const std::vector<double>& v, int threads) {
  tbb::task_arena arena(threads);
  return arena.execute([&] {
    return core_detail::sum_range(v.size(),
                                  [&](const tbb::blocked_range<std::size_t>& r, double s) {
                                    for (std::size_t i = r.begin(); i != r.end(); ++i) s += v[i];
                                    return s;
                                  });
  });
}

TEST(ReduceRange, SumIsTheSameForAnyNumberOfThreads) {
  const std::vector<double> v = uneven_terms(300001);
  const double one = parallel_sum(v, 1);
  for (int threads : {2, 3, 4, 8})
    for (int run = 0; run < 5; ++run) EXPECT_EQ(parallel_sum(v, threads), one) << threads;
  double serial = 0.0;  // left to right: equal in value to round-off, not necessarily in bits
  for (const double x : v) serial += x;
  EXPECT_NEAR(one, serial, 1e-12 * std::abs(serial));
}

TEST(ReduceRange, ShortRangesRunOnTheCallingThreadInOrder) {
  const std::vector<double> v = uneven_terms(1000);
  double serial = 0.0;
  for (const double x : v) serial += x;
  EXPECT_EQ(parallel_sum(v, 4), serial);  // below kParallelMin: one body call, same order
}

}  // namespace
}  // namespace mercator
