// ctest openmp_host: a host program with OpenMP and SuiteSparse hooks of its own (built with
// -fopenmp) runs mercator's factorizations, then checks that nothing of its process changed: its
// `#pragma omp parallel` regions get omp_get_max_threads() threads, SuiteSparse's hooks are its
// own, OpenBLAS keeps its thread count (also while a split factorization runs); and that our
// factorizations called from inside its parallel regions give the serial answer.
#include <mercator/numerics/linear_solver.hpp>

#include <SuiteSparse_config.h>
#include <dlfcn.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace {

int failures = 0;
int checks = 0;

void check(bool ok, const std::string& what) {
  ++checks;
  if (!ok) {
    ++failures;
    std::printf("FAILED: %s\n", what.c_str());
  }
}

std::atomic<long> host_allocations{0};
void* host_malloc(size_t n) {
  ++host_allocations;
  return std::malloc(n);
}
void* host_calloc(size_t n, size_t size) {
  ++host_allocations;
  return std::calloc(n, size);
}
void* host_realloc(void* p, size_t n) {
  return std::realloc(p, n);
}
void host_free(void* p) {
  std::free(p);
}

//! The 5-point Laplacian of an m x m grid with Dirichlet boundary (symmetric positive definite);
//! skew > 0 adds a non-symmetric convection term of that size (same pattern).
mercator::SparseMatrix grid_laplacian(int m, double skew = 0.0) {
  std::vector<Eigen::Triplet<double>> t;
  const auto id = [m](int i, int j) { return i * m + j; };
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      t.emplace_back(id(i, j), id(i, j), 4.0);
      if (i > 0) t.emplace_back(id(i, j), id(i - 1, j), -1.0 - skew);
      if (i + 1 < m) t.emplace_back(id(i, j), id(i + 1, j), -1.0 + skew);
      if (j > 0) t.emplace_back(id(i, j), id(i, j - 1), -1.0);
      if (j + 1 < m) t.emplace_back(id(i, j), id(i, j + 1), -1.0);
    }
  mercator::SparseMatrix A(m * m, m * m);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

double residual(const mercator::SparseMatrix& A, const Eigen::MatrixXd& B,
                const Eigen::MatrixXd& X) {
  return (B - A * X).norm() / B.norm();
}

}  // namespace

int main() {
  omp_set_num_threads(3);  // the host's choice, whatever the machine has
  const int threads = omp_get_max_threads();
  SuiteSparse_config.malloc_func = host_malloc;
  SuiteSparse_config.calloc_func = host_calloc;
  SuiteSparse_config.realloc_func = host_realloc;
  SuiteSparse_config.free_func = host_free;
  const auto printf_before = SuiteSparse_config.printf_func;
  const auto hypot_before = SuiteSparse_config.hypot_func;
  const auto get_blas_threads =
      reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  const auto set_blas_threads =
      reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (set_blas_threads) set_blas_threads(2);  // the host's choice
  const int blas_before = get_blas_threads ? get_blas_threads() : 0;

  // Our factorizations: CHOLMOD whole (3,600 unknowns) and split on two threads (40,000), and
  // the supernodal LU of a non-symmetric system.
  mercator::SolverOptions spd;
  spd.symmetric = true;
  const mercator::SparseMatrix small = grid_laplacian(60), large = grid_laplacian(200);
  const Eigen::MatrixXd b_small = Eigen::MatrixXd::Ones(small.rows(), 2);
  const Eigen::MatrixXd b_large = Eigen::MatrixXd::Ones(large.rows(), 1);
  const auto whole = mercator::solve_linear(small, b_small, spd);
  // A host thread samples OpenBLAS's thread count while the split factorization runs.
  std::atomic<bool> solving{true};
  std::atomic<int> least_blas_threads{blas_before};
  std::thread watcher([&] {
    while (solving && get_blas_threads)
      least_blas_threads = std::min(least_blas_threads.load(), get_blas_threads());
  });
  const auto split = mercator::solve_linear(large, b_large, spd);
  solving = false;
  watcher.join();
  const mercator::SparseMatrix convection = grid_laplacian(60, 0.25);
  const auto lu = mercator::solve_linear(convection, b_small);
  check(whole.stats.method == "cholmod-supernodal", "whole method " + whole.stats.method);
  check(split.stats.method == "cholmod-supernodal-split", "split method " + split.stats.method);
  check(residual(small, b_small, whole.x) < 1e-12, "whole residual");
  check(residual(large, b_large, split.x) < 1e-12, "split residual");
  check(residual(convection, b_small, lu.x) < 1e-12, "LU residual (" + lu.stats.method + ")");

  // The host's process afterwards.
  check(SuiteSparse_config.malloc_func == host_malloc, "SuiteSparse malloc_func replaced");
  check(SuiteSparse_config.calloc_func == host_calloc, "SuiteSparse calloc_func replaced");
  check(SuiteSparse_config.realloc_func == host_realloc, "SuiteSparse realloc_func replaced");
  check(SuiteSparse_config.free_func == host_free, "SuiteSparse free_func replaced");
  check(SuiteSparse_config.printf_func == printf_before, "SuiteSparse printf_func replaced");
  check(SuiteSparse_config.hypot_func == hypot_before, "SuiteSparse hypot_func replaced");
  check(host_allocations > 0, "CHOLMOD allocated through the host's hooks");
  if (get_blas_threads) check(get_blas_threads() == blas_before, "OpenBLAS thread count changed");
  check(least_blas_threads == blas_before,
        "OpenBLAS thread count set to " + std::to_string(least_blas_threads) + " during a solve");
  check(omp_get_max_threads() == threads, "omp_get_max_threads changed");
  std::set<int> ranks;
  int team = 0;
#pragma omp parallel
  {
#pragma omp critical
    {
      ranks.insert(omp_get_thread_num());
      team = omp_get_num_threads();
    }
  }
  check(team == threads, "the host's parallel region ran " + std::to_string(team) +
                             " threads, not " + std::to_string(threads));
  check(static_cast<int>(ranks.size()) == threads, "distinct thread numbers in the region");

  // Our factorization inside the host's parallel region, on every thread: the serial answer.
  std::vector<double> difference(static_cast<size_t>(threads), -1.0);
#pragma omp parallel
  {
    const auto r = mercator::solve_linear(small, b_small, spd);
    difference[static_cast<size_t>(omp_get_thread_num())] = (r.x - whole.x).norm() / whole.x.norm();
  }
  for (int t = 0; t < threads; ++t)
    check(difference[static_cast<size_t>(t)] >= 0.0 && difference[static_cast<size_t>(t)] < 1e-12,
          "thread " + std::to_string(t) + ": solution differs by " +
              std::to_string(difference[static_cast<size_t>(t)]));

  std::printf("%d passed, %d failed\n", checks - failures, failures);
  return failures == 0 ? 0 : 1;
}
