//! \file numerics_test_util.hpp
//! Test matrices shared by the numerics tests.
#pragma once

#include <mercator/numerics/linear_solver.hpp>

#include <cstdlib>
#include <random>
#include <vector>

namespace mercator::test {

//! Laplacian-plus-identity of an m x m grid triangulated with one diagonal per square (the
//! 6-neighbour graph of a regular triangle mesh), SPD.
inline SparseMatrix triangulated_grid(int m) {
  std::vector<Eigen::Triplet<double>> t;
  const int n = m * m;
  std::vector<double> diag(static_cast<size_t>(n), 1.0);
  auto edge = [&](int a, int b) {
    t.emplace_back(a, b, -1.0);
    t.emplace_back(b, a, -1.0);
    diag[static_cast<size_t>(a)] += 1.0;
    diag[static_cast<size_t>(b)] += 1.0;
  };
  for (int y = 0; y < m; ++y)
    for (int x = 0; x < m; ++x) {
      const int v = y * m + x;
      if (x + 1 < m) edge(v, v + 1);
      if (y + 1 < m) edge(v, v + m);
      if (x + 1 < m && y + 1 < m) edge(v, v + m + 1);
    }
  for (int i = 0; i < n; ++i) t.emplace_back(i, i, diag[static_cast<size_t>(i)]);
  SparseMatrix A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

//! rows x cols entries uniform in [-1, 1] (seeded).
inline Eigen::MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::MatrixXd B(rows, cols);
  for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = uni(rng);
  return B;
}

}  // namespace mercator::test
