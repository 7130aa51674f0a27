// Tests of include/mercator/numerics/linear_solver.hpp: the direct and iterative solvers of
// thesis 1.2.6 on grid Laplacians (SPD, eq. 1.5) and their row-normalized convex-combination
// versions (eq. 1.15), checked against independent factorizations, exact small examples and the
// theorems of the section (Stein-Rosenberg, Young's SOR theory, finite termination of CG).
#include <mercator/error.hpp>
#include <mercator/numerics/linear_solver.hpp>

#include "numerics/numerics_test_util.hpp"

#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include <dlfcn.h>

#include <cmath>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

namespace mercator {
namespace {

using Triplet = Eigen::Triplet<double>;

//! Laplacian of the m x m interior nodes of a grid on the unit square (h = 1/(m+1)) with
//! Dirichlet boundary: A_ij = -w_ij, A_ii = sum of w over the 4 edges at i (boundary ones too),
//! B = boundary contributions sum w_ij g(j) of two boundary functions (like u and v).
struct Grid {
  int m = 0;
  SparseMatrix A;
  Eigen::MatrixXd B;
};

template <class Weight>
Grid grid_laplacian(int m, Weight weight) {
  Grid g;
  g.m = m;
  const int n = m * m;
  const double h = 1.0 / (m + 1);
  std::vector<Triplet> t;
  t.reserve(static_cast<size_t>(5 * n));
  g.B = Eigen::MatrixXd::Zero(n, 2);
  auto id = [m](int ix, int iy) { return (iy - 1) * m + (ix - 1); };  // interior 1..m
  for (int iy = 1; iy <= m; ++iy)
    for (int ix = 1; ix <= m; ++ix) {
      const int i = id(ix, iy);
      double diag = 0.0;
      const int nb[4][2] = {{ix - 1, iy}, {ix + 1, iy}, {ix, iy - 1}, {ix, iy + 1}};
      for (const auto& q : nb) {
        const double w = weight(0.5 * (ix + q[0]) * h, 0.5 * (iy + q[1]) * h);
        diag += w;
        if (q[0] < 1 || q[0] > m || q[1] < 1 || q[1] > m) {
          const double x = q[0] * h, y = q[1] * h;  // boundary node: Dirichlet values
          g.B(i, 0) += w * std::cos(2.0 * x + y);
          g.B(i, 1) += w * (x * x - y + 0.5);
        } else {
          t.emplace_back(i, id(q[0], q[1]), -w);
        }
      }
      t.emplace_back(i, i, diag);
    }
  g.A.resize(n, n);
  g.A.setFromTriplets(t.begin(), t.end());
  return g;
}

Grid uniform_grid(int m) {
  return grid_laplacian(m, [](double, double) { return 1.0; });
}

//! Weights varying by a factor of e^8 ~ 3000 across the square: diag(A) varies strongly.
Grid varying_grid(int m) {
  return grid_laplacian(m, [](double x, double y) { return std::exp(8.0 * x * y); });
}

//! Row-normalized version D^{-1} A, D^{-1} B: unit diagonal, off-diagonals summing to -1 on
//! rows away from the boundary (convex-combination matrix, thesis eq. 1.15).
Grid row_normalized(const Grid& g) {
  Grid r = g;
  Eigen::VectorXd d = g.A.diagonal();
  r.A = d.cwiseInverse().asDiagonal() * g.A;
  r.B = d.cwiseInverse().asDiagonal() * g.B;
  return r;
}

double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / b.norm();
}

double true_residual(const SparseMatrix& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& X) {
  return (B - A * X).norm() / B.norm();
}

//! Independent reference: Eigen's simplicial LDL^T (symmetric) or SparseLU.
Eigen::MatrixXd reference_solution(const SparseMatrix& A, const Eigen::MatrixXd& B,
                                   bool symmetric) {
  if (symmetric) {
    Eigen::SimplicialLDLT<SparseMatrix> ldlt(A);
    EXPECT_EQ(ldlt.info(), Eigen::Success);
    return ldlt.solve(B);
  }
  Eigen::SparseLU<SparseMatrix> lu(A);
  EXPECT_EQ(lu.info(), Eigen::Success);
  return lu.solve(B);
}

LinearSolveResult run(const Grid& g, SolverKind kind, bool symmetric, double omega = 1.9,
                      const Eigen::MatrixXd* reference = nullptr,
                      mercator::DirectSolverChoice direct = {}) {
  SolverOptions o;
  o.direct = direct;
  o.kind = kind;
  o.symmetric = symmetric;
  o.omega = omega;
  o.tolerance = 1e-12;
  o.max_iterations = 200000;
  o.reference = reference;
  o.record_trace = reference != nullptr;
  return solve_linear(g.A, g.B, o);
}

// ------------------------------------------------------------------ names

TEST(SolverNames, RoundTripAndCliNames) {
  const std::vector<std::pair<SolverKind, std::string>> expected = {
      {SolverKind::direct, "direct"},
      {SolverKind::jacobi, "jacobi"},
      {SolverKind::gauss_seidel, "gauss-seidel"},
      {SolverKind::sor, "sor"},
      {SolverKind::cg, "cg"},
      {SolverKind::pcg, "pcg"},
      {SolverKind::bicg, "bicg"},
      {SolverKind::bicgstab, "bicgstab"},
      {SolverKind::amg, "amg"}};
  for (const auto& [kind, name] : expected) {
    EXPECT_EQ(to_string(kind), name);
    EXPECT_EQ(solver_kind_from_string(name), kind);
  }
}

TEST(SolverNames, UnknownNameThrowsListingValidOnes) {
  EXPECT_THROW((void)solver_kind_from_string("gauss_seidel"), InputError);
  try {
    (void)solver_kind_from_string("lu");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bicgstab"), std::string::npos);
  }
}

// ------------------------------------------------------------------ exact small examples

SparseMatrix dense_to_sparse(const Eigen::MatrixXd& M) {
  return M.sparseView();
}

TEST(TinyExact, SymmetricThreeByThreeAllSolvers) {
  Eigen::MatrixXd M(3, 3);
  M << 4, -1, 0, -1, 4, -1, 0, -1, 4;
  Eigen::MatrixXd x(3, 2);
  x << 1, -2, 2, 0.5, 3, 7;
  const Eigen::MatrixXd B = M * x;
  const SparseMatrix A = dense_to_sparse(M);
  for (SolverKind kind :
       {SolverKind::direct, SolverKind::jacobi, SolverKind::gauss_seidel, SolverKind::sor,
        SolverKind::cg, SolverKind::pcg, SolverKind::bicg, SolverKind::bicgstab, SolverKind::amg}) {
    SolverOptions o;
    o.kind = kind;
    o.symmetric = true;
    o.omega = 1.1;
    o.tolerance = 1e-14;
    const auto r = solve_linear(A, B, o);
    EXPECT_LT((r.x - x).cwiseAbs().maxCoeff(), 1e-12) << to_string(kind);
    EXPECT_TRUE(r.stats.converged) << to_string(kind);
    // Krylov methods terminate in at most n = 3 steps (exact arithmetic; +1 for rounding)
    if (kind == SolverKind::cg || kind == SolverKind::pcg || kind == SolverKind::bicg ||
        kind == SolverKind::bicgstab) {
      EXPECT_LE(r.stats.iterations, 4) << to_string(kind);
    }
  }
}

TEST(TinyExact, NonSymmetricThreeByThree) {
  Eigen::MatrixXd M(3, 3);
  M << 1, -0.5, -0.5, -0.25, 1, -0.75, -0.9, 0, 1;  // convex-combination rows, one dominant
  M(2, 2) = 2.0;
  Eigen::VectorXd x(3);
  x << 0.25, -1.5, 4.0;
  const Eigen::MatrixXd B = M * x;
  const SparseMatrix A = dense_to_sparse(M);
  for (SolverKind kind : {SolverKind::direct, SolverKind::jacobi, SolverKind::gauss_seidel,
                          SolverKind::sor, SolverKind::bicg, SolverKind::bicgstab}) {
    SolverOptions o;
    o.kind = kind;
    o.omega = 1.2;
    o.tolerance = 1e-14;
    const auto r = solve_linear(A, B, o);
    EXPECT_LT((r.x - x).cwiseAbs().maxCoeff(), 1e-12) << to_string(kind);
    EXPECT_TRUE(r.stats.converged) << to_string(kind);
  }
  SolverOptions o;
  EXPECT_EQ(solve_linear(A, B, o).stats.method, "umfpack");
}

//! A = [[2,-1],[-1,2]], b = (1,1), x* = (1,1), x0 = 0: e(0) = (-1,-1) is an eigenvector of
//! G_J = D^{-1}(D - A) with eigenvalue 1/2, so e(k)/e(0) = 2^-k exactly. Gauss-Seidel: x(1) =
//! (1/2, 3/4), then the error shrinks by rho(G_GS) = rho(G_J)^2 = 1/4 per step.
TEST(TinyExact, JacobiAndGaussSeidelErrorTraces) {
  Eigen::MatrixXd M(2, 2);
  M << 2, -1, -1, 2;
  const SparseMatrix A = dense_to_sparse(M);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Ones(2, 1);
  const Eigen::MatrixXd xs = Eigen::MatrixXd::Ones(2, 1);
  SolverOptions o;
  o.record_trace = true;
  o.reference = &xs;
  o.tolerance = 1e-13;
  o.kind = SolverKind::jacobi;
  const auto j = solve_linear(A, B, o);
  ASSERT_GE(j.stats.trace.size(), 20u);
  for (const auto& s : j.stats.trace) {
    EXPECT_NEAR(s.error, std::ldexp(1.0, -s.iteration), 1e-15) << s.iteration;
    // residual b - A x(k) = (1,1) 2^-k as well
    EXPECT_NEAR(s.residual, std::ldexp(1.0, -s.iteration), 1e-15) << s.iteration;
  }
  o.kind = SolverKind::gauss_seidel;
  const auto g = solve_linear(A, B, o);
  ASSERT_GE(g.stats.trace.size(), 10u);
  EXPECT_DOUBLE_EQ(g.stats.trace[0].error, 1.0);
  for (size_t k = 1; k < g.stats.trace.size(); ++k)
    EXPECT_NEAR(g.stats.trace[k].error, 0.375 * std::pow(0.25, static_cast<double>(k) - 1), 1e-15);
  // Theorem 1.9 (ii): GS needs about half the iterations of Jacobi here
  EXPECT_LT(g.stats.iterations, j.stats.iterations * 0.6);
}

// ------------------------------------------------------------------ direct

TEST(Direct, CholmodMatchesIndependentLdltToRoundoff) {
  const Grid g = varying_grid(60);
  const auto r = run(g, SolverKind::direct, true);
  EXPECT_EQ(r.stats.method, "cholmod-supernodal");
  EXPECT_EQ(r.stats.iterations, 1);
  EXPECT_TRUE(r.stats.converged);
  EXPECT_LT(r.stats.residual, 1e-12);
  EXPECT_NEAR(r.stats.residual, true_residual(g.A, g.B, r.x), 1e-15);
  EXPECT_LT(rel_diff(r.x, reference_solution(g.A, g.B, true)), 1e-12);
  EXPECT_GE(r.stats.seconds_factorize, 0.0);
  EXPECT_GE(r.stats.seconds_solve, 0.0);
}

TEST(Direct, UmfpackMatchesIndependentSparseLu) {
  const Grid g = row_normalized(varying_grid(60));
  const auto lu = run(g, SolverKind::direct, false);  // by default without pivoting
  EXPECT_EQ(lu.stats.method, "supernodal-lu");
  const auto r = run(g, SolverKind::direct, false, 1.9, nullptr, {.pivot_free_lu = false});
  EXPECT_EQ(r.stats.method, "umfpack");
  EXPECT_LT(rel_diff(lu.x, r.x), 1e-12);
  EXPECT_TRUE(r.stats.converged);
  EXPECT_LT(r.stats.residual, 1e-12);
  EXPECT_LT(rel_diff(r.x, reference_solution(g.A, g.B, false)), 1e-12);
  // D^{-1} A X = D^{-1} B has the same solution as the symmetric system
  const Grid s = varying_grid(60);
  EXPECT_LT(rel_diff(r.x, run(s, SolverKind::direct, true).x), 1e-12);
}

TEST(Direct, UncompressedAndUnsortedInputGivesSameAnswer) {
  const Grid g = uniform_grid(20);
  SparseMatrix u = g.A;
  u.uncompress();
  u.coeffRef(0, 0) += 0.0;  // stays uncompressed
  ASSERT_FALSE(u.isCompressed());
  const auto a = run(g, SolverKind::direct, true);
  Grid gu = g;
  gu.A = u;
  const auto b = run(gu, SolverKind::direct, true);
  EXPECT_LT(rel_diff(b.x, a.x), 1e-14);
  const auto c = run(gu, SolverKind::gauss_seidel, true);
  EXPECT_LT(rel_diff(c.x, a.x), 1e-8);
}

//! Graph Laplacian without boundary conditions: constant vectors span its kernel (thesis 1.2.5,
//! "In the extreme case of V'_B = empty both matrices A and B become singular").
SparseMatrix neumann_laplacian(int m) {
  const Grid g = uniform_grid(m);
  SparseMatrix A = g.A;
  for (int i = 0; i < A.rows(); ++i) A.coeffRef(i, i) = -(A.row(i).sum() - A.coeff(i, i));
  A.makeCompressed();
  return A;
}

extern "C" void mercator_serial_omp_parallel(void (*region)(void*), void* data,
                                             unsigned num_threads, unsigned flags);
extern "C" int mercator_serial_omp_get_num_threads();
extern "C" int mercator_serial_omp_get_thread_num();

// CHOLMOD's OpenMP regions (`#pragma omp parallel`) run serially on the calling thread through
// the stand-ins its private copy calls (cmake/SerialCholmod.cmake), while the process's
// GOMP_parallel stays the OpenMP runtime's: the library overrides nothing.
TEST(Direct, CholmodOpenMpRegionsRunOnTheCallingThreadWithoutOverridingOpenMp) {
  if (void* gomp = dlsym(RTLD_DEFAULT, "GOMP_parallel")) {  // libcholmod loads libgomp
    Dl_info info{};
    ASSERT_NE(dladdr(gomp, &info), 0);
    EXPECT_NE(std::string(info.dli_fname).find("libgomp"), std::string::npos) << info.dli_fname;
  }
  struct Region {
    int calls = 0;
    int team = 0;
    int rank = -1;
    std::thread::id thread;
  } region;
  mercator_serial_omp_parallel(
      [](void* data) {
        auto& r = *static_cast<Region*>(data);
        ++r.calls;
        r.team = mercator_serial_omp_get_num_threads();
        r.rank = mercator_serial_omp_get_thread_num();
        r.thread = std::this_thread::get_id();
      },
      &region, 4, 0);
  EXPECT_EQ(region.calls, 1);
  EXPECT_EQ(region.team, 1);
  EXPECT_EQ(region.rank, 0);
  EXPECT_EQ(region.thread, std::this_thread::get_id());
  // CHOLMOD's factorization through the private copy gives the exact answer of a 2 x 2 system.
  SparseMatrix A(2, 2);
  A.insert(0, 0) = 4.0;
  A.insert(0, 1) = 1.0;
  A.insert(1, 0) = 1.0;
  A.insert(1, 1) = 3.0;
  A.makeCompressed();
  SolverOptions o;
  o.symmetric = true;
  Eigen::MatrixXd B(2, 1);
  B << 1.0, 2.0;
  const auto r = mercator::solve_linear(A, B, o);
  EXPECT_EQ(r.stats.method, "cholmod-supernodal");
  EXPECT_NEAR(r.x(0, 0), 1.0 / 11.0, 1e-15);
  EXPECT_NEAR(r.x(1, 0), 7.0 / 11.0, 1e-15);
}

TEST(Direct, SingularMatrixThrowsSolverError) {
  const SparseMatrix L = neumann_laplacian(20);
  ASSERT_LT((L * Eigen::VectorXd::Ones(L.rows())).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(L.rows(), 2);
  SolverOptions o;
  o.symmetric = true;
  EXPECT_THROW((void)solve_linear(L, B, o), SolverError);
  o.symmetric = false;
  EXPECT_THROW((void)solve_linear(L, B, o), SolverError);
  // row-normalized (eq. 1.15 with no fixed vertex) is singular too
  Eigen::VectorXd d = L.diagonal();
  const SparseMatrix C = d.cwiseInverse().asDiagonal() * L;
  EXPECT_THROW((void)solve_linear(C, B, o), SolverError);
  // exactly singular: a zero row and column
  Eigen::MatrixXd M(3, 3);
  M << 2, 0, -1, 0, 0, 0, -1, 0, 2;
  o.symmetric = true;
  EXPECT_THROW((void)solve_linear(dense_to_sparse(M), Eigen::MatrixXd::Ones(3, 1), o), SolverError);
  o.symmetric = false;
  EXPECT_THROW((void)solve_linear(dense_to_sparse(M), Eigen::MatrixXd::Ones(3, 1), o), SolverError);
  // symmetric indefinite: Cholesky cannot factor it
  M << 1, 2, 0, 2, 1, 0, 0, 0, 1;
  o.symmetric = true;
  EXPECT_THROW((void)solve_linear(dense_to_sparse(M), Eigen::MatrixXd::Ones(3, 1), o), SolverError);
}

// ------------------------------------------------------------------ iterative, SPD (eq. 1.5)

class UniformGrid : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    grid_ = new Grid(uniform_grid(kM));
    exact_ = new Eigen::MatrixXd(reference_solution(grid_->A, grid_->B, true));
  }
  static void TearDownTestSuite() {
    delete grid_;
    delete exact_;
  }
  static constexpr int kM = 50;  // 2500 unknowns
  static inline Grid* grid_ = nullptr;
  static inline Eigen::MatrixXd* exact_ = nullptr;
};

//! Asymptotic convergence factor from the error trace between iterations k1 < k2.
double rate(const SolveStats& s, int k1, int k2) {
  return std::pow(s.trace[static_cast<size_t>(k2)].error / s.trace[static_cast<size_t>(k1)].error,
                  1.0 / (k2 - k1));
}

TEST_F(UniformGrid, EverySolverReachesTheDirectSolution) {
  const double h = 1.0 / (kM + 1);
  const double omega_opt = 2.0 / (1.0 + std::sin(std::numbers::pi * h));
  for (SolverKind kind :
       {SolverKind::jacobi, SolverKind::gauss_seidel, SolverKind::sor, SolverKind::cg,
        SolverKind::pcg, SolverKind::bicg, SolverKind::bicgstab, SolverKind::amg}) {
    const auto r = run(*grid_, kind, true, omega_opt);
    EXPECT_TRUE(r.stats.converged) << to_string(kind);
    EXPECT_EQ(r.stats.method, to_string(kind));
    EXPECT_LT(r.stats.residual, 1e-12) << to_string(kind);
    EXPECT_NEAR(r.stats.residual, true_residual(grid_->A, grid_->B, r.x), 1e-16);
    EXPECT_LT(rel_diff(r.x, *exact_), 1e-8) << to_string(kind);
  }
}

//! The 5-point Laplacian in natural order is consistently ordered: rho(G_J) = cos(pi h),
//! rho(G_GS) = rho(G_J)^2 (Young), and SOR with omega* = 2/(1+sin(pi h)) (Theorem 1.10) beats
//! both by far. The thesis's ordering Jacobi > GS > SOR follows.
TEST_F(UniformGrid, SplittingsFollowYoungsTheory) {
  const double h = 1.0 / (kM + 1);
  const double rho_j = std::cos(std::numbers::pi * h);
  const double omega_opt = 2.0 / (1.0 + std::sin(std::numbers::pi * h));
  const auto j = run(*grid_, SolverKind::jacobi, true, 1.0, exact_);
  const auto g = run(*grid_, SolverKind::gauss_seidel, true, 1.0, exact_);
  const auto s = run(*grid_, SolverKind::sor, true, omega_opt, exact_);
  EXPECT_GT(j.stats.iterations, g.stats.iterations);
  EXPECT_GT(g.stats.iterations, 10 * s.stats.iterations);
  const double ratio = static_cast<double>(j.stats.iterations) / g.stats.iterations;
  EXPECT_GT(ratio, 1.8);
  EXPECT_LT(ratio, 2.2);
  EXPECT_NEAR(rate(j.stats, 2000, 4000), rho_j, 2e-4);
  EXPECT_NEAR(rate(g.stats, 1000, 2000), rho_j * rho_j, 2e-4);
  // SOR's error decays roughly like (omega* - 1)^k (a Jordan block adds a factor k)
  EXPECT_LT(rate(s.stats, 100, 200), omega_opt - 1.0 + 0.02);
}

TEST_F(UniformGrid, TraceErrorStartsAtOneAndDecreasesToZero) {
  for (SolverKind kind : {SolverKind::jacobi, SolverKind::gauss_seidel, SolverKind::sor,
                          SolverKind::cg, SolverKind::pcg, SolverKind::bicgstab}) {
    const auto r = run(*grid_, kind, true, 1.8, exact_);
    const auto& t = r.stats.trace;
    ASSERT_EQ(t.size(), static_cast<size_t>(r.stats.iterations) + 1) << to_string(kind);
    EXPECT_EQ(t.front().iteration, 0);
    EXPECT_DOUBLE_EQ(t.front().error, 1.0) << to_string(kind);
    EXPECT_LT(t.back().error, 1e-8) << to_string(kind);
    for (size_t k = 0; k < t.size(); ++k) EXPECT_EQ(t[k].iteration, static_cast<int>(k));
    // decreasing: every tenth of the run ends below where it started
    const size_t step = std::max<size_t>(1, t.size() / 10);
    for (size_t k = step; k < t.size(); k += step)
      EXPECT_LT(t[k].error, t[k - step].error) << to_string(kind) << " at " << k;
    // the trace's final residual is the reported one (up to the Krylov recursion's drift)
    EXPECT_NEAR(t.back().residual, r.stats.residual, 1e-13) << to_string(kind);
  }
}

//! Each trace residual of a splitting method is the true residual of the iterate x(k): stopping
//! after k iterations gives exactly that iterate.
TEST_F(UniformGrid, SplittingTraceResidualsAreTrueResiduals) {
  SolverOptions o;
  o.kind = SolverKind::sor;
  o.symmetric = true;
  o.omega = 1.7;
  o.record_trace = true;
  o.max_iterations = 60;
  const auto full = solve_linear(grid_->A, grid_->B, o);
  ASSERT_EQ(full.stats.trace.size(), 61u);
  for (int k : {0, 1, 7, 30}) {
    o.max_iterations = k;
    o.record_trace = false;
    const auto r = solve_linear(grid_->A, grid_->B, o);
    EXPECT_EQ(r.stats.iterations, k);
    EXPECT_FALSE(r.stats.converged);
    const double res = true_residual(grid_->A, grid_->B, r.x);
    EXPECT_NEAR(r.stats.residual, res, 1e-14 * res);
    EXPECT_NEAR(full.stats.trace[static_cast<size_t>(k)].residual, res, 1e-14 * res);
  }
}

//! With a constant diagonal, PCG is CG (C = c I in the thesis's transformation).
TEST_F(UniformGrid, PcgEqualsCgForConstantDiagonal) {
  const auto c = run(*grid_, SolverKind::cg, true);
  const auto p = run(*grid_, SolverKind::pcg, true);
  EXPECT_NEAR(c.stats.iterations, p.stats.iterations, 1);
  EXPECT_LT(rel_diff(p.x, c.x), 1e-10);
}

TEST(Iterative, PcgBeatsCgOnStronglyVaryingDiagonal) {
  const Grid g = varying_grid(50);
  const Eigen::MatrixXd exact = reference_solution(g.A, g.B, true);
  const auto c = run(g, SolverKind::cg, true);
  const auto p = run(g, SolverKind::pcg, true);
  EXPECT_TRUE(c.stats.converged);
  EXPECT_TRUE(p.stats.converged);
  EXPECT_LT(rel_diff(c.x, exact), 1e-8);
  EXPECT_LT(rel_diff(p.x, exact), 1e-8);
  EXPECT_LT(p.stats.iterations, 0.75 * c.stats.iterations)
      << "cg " << c.stats.iterations << " pcg " << p.stats.iterations;
}

// ------------------------------------------------------------------ multigrid (beyond the thesis)

//! Multigrid's promise: the iteration count does not grow with the grid (PCG's grows like the
//! grid's side, sqrt of the condition number), for the symmetric system (CG) and for the
//! row-normalized convex-combination system (BiCGSTAB), with strongly varying weights too.
TEST(Amg, IterationsDoNotGrowWithTheGrid) {
  for (const bool symmetric : {true, false}) {
    std::vector<int> amg, pcg;
    for (const int m : {40, 160}) {
      const Grid g = symmetric ? varying_grid(m) : row_normalized(varying_grid(m));
      const Eigen::MatrixXd exact = reference_solution(g.A, g.B, symmetric);
      const auto a = run(g, SolverKind::amg, symmetric);
      EXPECT_TRUE(a.stats.converged) << m;
      EXPECT_LT(a.stats.residual, 1e-12) << m;
      EXPECT_LT(rel_diff(a.x, exact), 1e-8) << m;
      amg.push_back(a.stats.iterations);
      pcg.push_back(
          run(g, symmetric ? SolverKind::pcg : SolverKind::bicgstab, symmetric).stats.iterations);
    }
    EXPECT_LE(amg[1], amg[0] + amg[0] / 2 + 2) << "symmetric " << symmetric;
    EXPECT_LT(amg[1], 40) << "symmetric " << symmetric;
    EXPECT_GT(pcg[1], 2 * pcg[0]) << "symmetric " << symmetric;
    EXPECT_LT(5 * amg[1], pcg[1]) << "symmetric " << symmetric;
  }
}

//! A matrix without off-diagonal entries cannot be coarsened: small ones go to the dense
//! coarsest level, large ones get a clear error instead of a huge dense factorization.
TEST(Amg, UncoarsenableMatrixIsSolvedWhenSmallAndRefusedWhenLarge) {
  SolverOptions o;
  o.kind = SolverKind::amg;
  o.symmetric = true;
  for (const int n : {1000, 5000}) {
    SparseMatrix d(n, n);
    d.setIdentity();
    d *= 2.0;
    const Eigen::MatrixXd b = Eigen::MatrixXd::Ones(n, 2);
    if (n < 3000) {
      const auto r = solve_linear(d, b, o);
      EXPECT_LT((r.x - 0.5 * b).cwiseAbs().maxCoeff(), 1e-14);
      continue;
    }
    try {
      (void)solve_linear(d, b, o);
      FAIL();
    } catch (const SolverError& e) {
      EXPECT_NE(std::string(e.what()).find("stalled at 5000 unknowns; use --solver direct"),
                std::string::npos)
          << e.what();
    }
  }
}

//! With a trace (lockstep columns) the result is the parallel one's, and the trace's error
//! starts at 1 and ends near 0.
TEST(Amg, TraceRunsTheSameIterations) {
  const Grid g = varying_grid(60);
  const Eigen::MatrixXd exact = reference_solution(g.A, g.B, true);
  const auto plain = run(g, SolverKind::amg, true);
  const auto traced = run(g, SolverKind::amg, true, 1.9, &exact);
  EXPECT_EQ(plain.stats.iterations, traced.stats.iterations);
  EXPECT_EQ((plain.x - traced.x).cwiseAbs().maxCoeff(), 0.0);
  ASSERT_EQ(traced.stats.trace.size(), static_cast<std::size_t>(traced.stats.iterations) + 1);
  EXPECT_DOUBLE_EQ(traced.stats.trace.front().error, 1.0);
  EXPECT_LT(traced.stats.trace.back().error, 1e-9);
}

// ------------------------------------------------------------------ iterative, eq. 1.15

TEST(Iterative, ConvexCombinationSystemAllApplicableSolvers) {
  const Grid g = row_normalized(varying_grid(50));
  const Eigen::MatrixXd exact = reference_solution(g.A, g.B, false);
  const double h = 1.0 / 51;
  const double omega = 2.0 / (1.0 + std::sin(std::numbers::pi * h));
  int jacobi = 0, gs = 0, sor = 0;
  for (SolverKind kind :
       {SolverKind::direct, SolverKind::jacobi, SolverKind::gauss_seidel, SolverKind::sor,
        SolverKind::bicg, SolverKind::bicgstab, SolverKind::amg}) {
    const auto r = run(g, kind, false, omega);
    EXPECT_TRUE(r.stats.converged) << to_string(kind);
    EXPECT_LT(r.stats.residual, 1e-12) << to_string(kind);
    EXPECT_LT(rel_diff(r.x, exact), 1e-8) << to_string(kind);
    if (kind == SolverKind::jacobi) jacobi = r.stats.iterations;
    if (kind == SolverKind::gauss_seidel) gs = r.stats.iterations;
    if (kind == SolverKind::sor) sor = r.stats.iterations;
  }
  // Theorem 1.9 (ii): L + U <= 0 and the splittings converge, so GS beats Jacobi; SOR beats GS
  EXPECT_GT(jacobi, gs);
  EXPECT_GT(gs, sor);
}

//! Jacobi, GS and SOR are invariant under row scaling: the iterates for D^{-1}A x = D^{-1}b
//! equal those for A x = b, so their error traces coincide.
TEST(Iterative, SplittingsInvariantUnderRowScaling) {
  const Grid s = varying_grid(30);
  const Grid c = row_normalized(s);
  const Eigen::MatrixXd exact = reference_solution(s.A, s.B, true);
  for (SolverKind kind : {SolverKind::jacobi, SolverKind::gauss_seidel, SolverKind::sor}) {
    SolverOptions o;
    o.kind = kind;
    o.omega = 1.5;
    o.record_trace = true;
    o.reference = &exact;
    o.max_iterations = 200;
    o.symmetric = true;
    const auto a = solve_linear(s.A, s.B, o);
    o.symmetric = false;
    const auto b = solve_linear(c.A, c.B, o);
    ASSERT_EQ(a.stats.trace.size(), b.stats.trace.size());
    for (size_t k = 0; k < a.stats.trace.size(); ++k)
      EXPECT_NEAR(a.stats.trace[k].error, b.stats.trace[k].error, 1e-10) << to_string(kind) << k;
  }
}

TEST(Iterative, StartingGuessAndProgressAndManyColumns) {
  const Grid g = uniform_grid(25);
  const Eigen::MatrixXd exact = reference_solution(g.A, g.B, true);
  SolverOptions o;
  o.kind = SolverKind::pcg;
  o.symmetric = true;
  // starting at the solution: nothing to do
  auto r = solve_linear(g.A, g.B, o, &exact);
  EXPECT_EQ(r.stats.iterations, 0);
  EXPECT_TRUE(r.stats.converged);
  // progress sees every trace sample
  std::vector<std::pair<int, double>> calls;
  o.record_trace = true;
  o.progress = [&](int it, double res) { calls.emplace_back(it, res); };
  r = solve_linear(g.A, g.B, o);
  ASSERT_EQ(calls.size(), r.stats.trace.size());
  for (size_t k = 0; k < calls.size(); ++k) {
    EXPECT_EQ(calls[k].first, r.stats.trace[k].iteration);
    EXPECT_EQ(calls[k].second, r.stats.trace[k].residual);
    EXPECT_TRUE(std::isnan(r.stats.trace[k].error));  // no reference given
  }
  // seven columns (no compile-time lane count), one of them zero
  Eigen::MatrixXd B(g.B.rows(), 7);
  for (int c = 0; c < 7; ++c) B.col(c) = g.B.col(c % 2) * (c + 1.0);
  B.col(3).setZero();
  const Eigen::MatrixXd X = reference_solution(g.A, B, true);
  o.progress = nullptr;
  for (SolverKind kind :
       {SolverKind::gauss_seidel, SolverKind::cg, SolverKind::bicg, SolverKind::bicgstab}) {
    o.kind = kind;
    r = solve_linear(g.A, B, o);
    EXPECT_TRUE(r.stats.converged) << to_string(kind);
    EXPECT_LT(rel_diff(r.x, X), 1e-7) << to_string(kind);
    EXPECT_EQ(r.x.col(3).cwiseAbs().maxCoeff(), 0.0) << to_string(kind);
  }
}

TEST(Iterative, NonConvergenceIsReportedNotThrown) {
  const Grid g = uniform_grid(30);
  for (SolverKind kind : {SolverKind::jacobi, SolverKind::cg, SolverKind::bicgstab}) {
    SolverOptions o;
    o.kind = kind;
    o.symmetric = true;
    o.max_iterations = 5;
    const auto r = solve_linear(g.A, g.B, o);
    EXPECT_FALSE(r.stats.converged) << to_string(kind);
    EXPECT_EQ(r.stats.iterations, 5) << to_string(kind);
    EXPECT_GT(r.stats.residual, o.tolerance) << to_string(kind);
  }
}

TEST(Iterative, ZeroRightHandSideGivesZero) {
  const Grid g = uniform_grid(10);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Zero(g.A.rows(), 2);
  for (SolverKind kind :
       {SolverKind::direct, SolverKind::jacobi, SolverKind::pcg, SolverKind::bicgstab}) {
    SolverOptions o;
    o.kind = kind;
    o.symmetric = true;
    const auto r = solve_linear(g.A, B, o);
    EXPECT_TRUE(r.stats.converged);
    EXPECT_EQ(r.x.cwiseAbs().maxCoeff(), 0.0);
  }
}

// ------------------------------------------------------------------ preconditions

// symmetric = true is checked entry by entry against the mirrored entry (an absent one counts
// as zero); the message names the first pair by column. A direct solve of a symmetric matrix
// reports the residual computed from A's columns, which must match an independent one.
TEST(Preconditions, SymmetryCheckNamesTheFirstMismatchedPair) {
  SolverOptions o;
  o.symmetric = true;
  auto message = [&](const Eigen::MatrixXd& M) {
    try {
      (void)solve_linear(dense_to_sparse(M), Eigen::MatrixXd::Ones(M.rows(), 1), o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Eigen::MatrixXd M(3, 3);
  M << 4, 0, 1, 0, 4, 0, 1.5, 0, 4;
  EXPECT_NE(message(M).find("A(2, 0) = 1.5 differs from A(0, 2) = 1"), std::string::npos)
      << message(M);
  M << 4, 0, 0, 0, 4, 0.5, 0, 0, 4;  // present above the diagonal only
  EXPECT_NE(message(M).find("A(1, 2) = 0.5 differs from A(2, 1) = 0"), std::string::npos)
      << message(M);
  M << 4, 0, 1 + 1e-14, 0, 4, 0, 1, 0, 4;  // within 1e-12 of max |a_ij|: accepted
  EXPECT_EQ(message(M), "no error");
  const Grid g = uniform_grid(30);
  const LinearSolveResult r = solve_linear(g.A, g.B, o);
  const double independent = (g.B - g.A * r.x).norm() / g.B.norm();
  EXPECT_NEAR(r.stats.residual, independent, 1e-15);
  EXPECT_LT(r.stats.residual, 1e-13);
}

TEST(Preconditions, EveryDocumentedThrow) {
  const Grid g = uniform_grid(5);
  const Grid c = row_normalized(varying_grid(5));
  SolverOptions o;
  // cg / pcg need symmetric = true
  o.kind = SolverKind::cg;
  o.symmetric = false;
  try {
    (void)solve_linear(c.A, c.B, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cg needs a symmetric system; use bicg or bicgstab"),
              std::string::npos);
  }
  o.kind = SolverKind::pcg;
  EXPECT_THROW((void)solve_linear(c.A, c.B, o), InputError);
  // symmetric = true on a non-symmetric matrix
  o.symmetric = true;
  EXPECT_THROW((void)solve_linear(c.A, c.B, o), InputError);
  o.kind = SolverKind::direct;
  EXPECT_THROW((void)solve_linear(c.A, c.B, o), InputError);
  // amg's smoother divides by the diagonal
  o = {};
  o.kind = SolverKind::amg;
  Eigen::MatrixXd swap(2, 2);
  swap << 0, 1, 1, 0;
  try {
    (void)solve_linear(dense_to_sparse(swap), Eigen::MatrixXd::Ones(2, 1), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("A(0, 0) = 0; amg"), std::string::npos) << e.what();
  }
  // omega outside (0, 2)
  o = {};
  o.kind = SolverKind::sor;
  for (double w : {0.0, 2.0, -0.5, 2.5, std::nan("")}) {
    o.omega = w;
    EXPECT_THROW((void)solve_linear(g.A, g.B, o), InputError) << w;
  }
  // sizes
  o = {};
  EXPECT_THROW((void)solve_linear(g.A, Eigen::MatrixXd::Ones(3, 2), o), InputError);
  SparseMatrix rect(4, 5);
  EXPECT_THROW((void)solve_linear(rect, Eigen::MatrixXd::Ones(4, 1), o), InputError);
  const Eigen::MatrixXd wrong = Eigen::MatrixXd::Zero(g.A.rows(), 3);
  o.kind = SolverKind::jacobi;
  EXPECT_THROW((void)solve_linear(g.A, g.B, o, &wrong), InputError);
  o.reference = &wrong;
  EXPECT_THROW((void)solve_linear(g.A, g.B, o), InputError);
  o.reference = nullptr;
  // tolerance, max_iterations
  o.tolerance = 0.0;
  EXPECT_THROW((void)solve_linear(g.A, g.B, o), InputError);
  o.tolerance = 1e-10;
  o.max_iterations = -1;
  EXPECT_THROW((void)solve_linear(g.A, g.B, o), InputError);
  o.max_iterations = 100;
  // non-finite entries
  Eigen::MatrixXd bad = g.B;
  bad(3, 1) = std::nan("");
  EXPECT_THROW((void)solve_linear(g.A, bad, o), InputError);
  SparseMatrix badA = g.A;
  badA.coeffRef(2, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)solve_linear(badA, g.B, o), InputError);
  // zero diagonal for the splittings and PCG
  Eigen::MatrixXd M(2, 2);
  M << 0, 1, 1, 0;
  for (SolverKind kind : {SolverKind::jacobi, SolverKind::gauss_seidel, SolverKind::sor}) {
    o.kind = kind;
    o.symmetric = false;
    EXPECT_THROW((void)solve_linear(dense_to_sparse(M), Eigen::MatrixXd::Ones(2, 1), o),
                 InputError);
  }
  M << -2, 1, 1, -2;
  o.kind = SolverKind::pcg;
  o.symmetric = true;
  EXPECT_THROW((void)solve_linear(dense_to_sparse(M), Eigen::MatrixXd::Ones(2, 1), o), InputError);
  // the swapped matrix is solvable by the direct solver and bicgstab (no zero division)
  M << 0, 1, 1, 0;
  o.symmetric = false;
  o.kind = SolverKind::direct;
  EXPECT_TRUE(solve_linear(dense_to_sparse(M), Eigen::MatrixXd::Ones(2, 1), o).stats.converged);
}

}  // namespace
}  // namespace mercator
