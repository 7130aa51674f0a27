// Two-way split Cholesky: the first split of a nested dissection, A(P, P) =
//   [A11  0   A13]
//   [ 0  A22  A23]
//   [A31 A32  A33],
// factored on two threads. CHOLMOD factors each side bordered by the separator,
// M_k = [Akk Ak3; A3k A33] = L_k L_k^T, whose last block gives L_k33 L_k33^T = A33 - A3k Akk^-1 Ak3
// (positive definite: it exceeds the full Schur complement). The separator's Schur complement is
// then S = L_133 L_133^T + L_233 L_233^T - A33, dense (a separator of a 2D mesh has O(sqrt n)
// vertices), factored by LAPACK. CHOLMOD's supernodal factorization leaves the second core idle
// (its BLAS calls are too small to share); with the two sides on both cores the ordering and
// factorization of lion-head-loop3 (534k unknowns) take 3.3-3.8 s instead of 4.3-4.7 s.
#include <mercator/error.hpp>
#include <mercator/numerics/ordering.hpp>

#include "numerics/cholmod_view.hpp"
#include "numerics/solver_detail.hpp"

#include <cholmod.h>
#include <dlfcn.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

extern "C" {
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void dpotrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             double* b, const int* ldb, int* info);
void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* beta, double* c, const int* ldc);
}

namespace mercator::numerics_detail {

namespace {

//! Splits are used when each side has at least this share of the unknowns (below it hardly
//! anything runs in parallel) ...
constexpr double kMinSideShare = 0.1;
//! ... and the separator at most this many (its dense Schur complement: 8 ns^2 bytes, 3 copies).
constexpr int kMaxSeparator = 6000;

//! OpenBLAS's thread count set to one while the two sides run (each side's BLAS calls are small;
//! two threads of each would oversubscribe two cores), restored when the last of any concurrent
//! split solves ends. No-op for other BLAS libraries.
class SingleThreadedBlas {
 public:
  SingleThreadedBlas() {
    static const auto set =
        reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
    static const auto get =
        reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
    set_ = get ? set : nullptr;
    if (!set_) return;
    const std::lock_guard lock(mutex_);
    if (users_++ == 0) {
      saved_ = get();
      set_(1);
    }
  }
  ~SingleThreadedBlas() {
    if (!set_) return;
    const std::lock_guard lock(mutex_);
    if (--users_ == 0) set_(saved_);
  }
  SingleThreadedBlas(const SingleThreadedBlas&) = delete;
  SingleThreadedBlas& operator=(const SingleThreadedBlas&) = delete;

 private:
  void (*set_)(int) = nullptr;
  static inline std::mutex mutex_;
  static inline int users_ = 0;  //!< split solves running
  static inline int saved_ = 1;  //!< the thread count before the first of them
};

//! One bordered side M_k: its unknowns (original indices: the side's, then the separator's), the
//! upper triangle of A restricted to them in that order, and CHOLMOD's factor of it.
class BorderedSide {
 public:
  BorderedSide() { cholmod_start(&common_); }
  ~BorderedSide() {
    if (factor_) cholmod_free_factor(&factor_, &common_);
    cholmod_finish(&common_);
  }
  BorderedSide(const BorderedSide&) = delete;
  BorderedSide& operator=(const BorderedSide&) = delete;

  //! Builds M_k from A (symmetric, both triangles stored) and factors it in the given order.
  //! False if CHOLMOD fails or M_k is not positive definite.
  bool factor(const SparseMatrix& A, std::vector<int> unknowns, int separator_size) {
    prepare_sparse_direct_runtime();
    unknowns_ = std::move(unknowns);
    m_ = static_cast<int>(unknowns_.size());
    side_ = m_ - separator_size;
    build_upper(A);
    common_.print = 0;
    common_.supernodal = CHOLMOD_SUPERNODAL;
    common_.nmethods = 1;
    common_.method[0].ordering = CHOLMOD_NATURAL;  // the dissection's order, as given
    common_.postorder = 0;                         // keeps the separator last
    cholmod_sparse a = view_upper(m_, ptr_.data(), idx_.data(), val_.data());
    factor_ = cholmod_analyze(&a, &common_);
    if (!factor_ || common_.status < CHOLMOD_OK) return false;
    if (!cholmod_factorize(&a, factor_, &common_) || common_.status != CHOLMOD_OK) return false;
    return factor_->minor == factor_->n && factor_->is_super;
  }

  //! Copies the separator block L_k33 of the factor (dense) and returns L_k33 L_k33^T (lower
  //! triangle, column-major ns x ns) = A33 - A3k Akk^-1 Ak3.
  void separator_block(std::vector<double>& gram) {
    const int ns = m_ - side_;
    std::vector<double>& l33 = l33_;
    l33.assign(static_cast<size_t>(ns) * static_cast<size_t>(ns), 0.0);
    const auto* super = static_cast<const int*>(factor_->super);
    const auto* pi = static_cast<const int*>(factor_->pi);
    const auto* px = static_cast<const int*>(factor_->px);
    const auto* ls = static_cast<const int*>(factor_->s);
    const auto* lx = static_cast<const double*>(factor_->x);
    for (size_t s = 0; s < factor_->nsuper; ++s) {
      const int c0 = super[s], c1 = super[s + 1];
      if (c1 <= side_) continue;
      const int rows = pi[s + 1] - pi[s];
      for (int c = std::max(c0, side_); c < c1; ++c) {
        const double* col = lx + px[s] + static_cast<ptrdiff_t>(c - c0) * rows;
        for (int r = c - c0; r < rows; ++r) {  // rows of column c: from its diagonal on
          const int i = ls[pi[s] + r];
          l33[static_cast<size_t>(c - side_) * static_cast<size_t>(ns) +
              static_cast<size_t>(i - side_)] = col[r];
        }
      }
    }
    gram.assign(l33.size(), 0.0);
    const double one = 1.0, zero = 0.0;
    dsyrk_("L", "N", &ns, &ns, &one, l33.data(), &ns, &zero, gram.data(), &ns);
  }

  //! Forward solve L_k z = [bk; 0]: z = [Lkk^-1 bk; -Lk33^-1 A3k Akk^-1 bk]. Returns z (m x cols)
  //! and adds L_k33 z3 = -A3k Akk^-1 bk to g (the separator's right-hand side).
  Eigen::MatrixXd forward(const Eigen::MatrixXd& bk, Eigen::MatrixXd& g) const {
    Eigen::MatrixXd y = Eigen::MatrixXd::Zero(m_, bk.cols());
    y.topRows(side_) = bk;
    Eigen::MatrixXd z = solve(CHOLMOD_L, y);
    g += l33() * z.bottomRows(m_ - side_);
    return z;
  }

  //! Back solve L_k^T [xk; x3] = [zk; L_k33^T x3] (zk from forward): xk = Akk^-1 (bk - Ak3 x3).
  Eigen::MatrixXd back(Eigen::MatrixXd z, const Eigen::MatrixXd& x3) const {
    z.bottomRows(m_ - side_) = l33().transpose() * x3;
    return solve(CHOLMOD_Lt, z).topRows(side_);
  }

 private:
  //! Upper triangle of A(unknowns, unknowns), compressed columns with sorted rows.
  void build_upper(const SparseMatrix& A) {
    std::vector<int> local(static_cast<size_t>(A.rows()), -1);
    for (int j = 0; j < m_; ++j) local[static_cast<size_t>(unknowns_[static_cast<size_t>(j)])] = j;
    ptr_.assign(static_cast<size_t>(m_) + 1, 0);
    idx_.clear();
    val_.clear();
    std::vector<std::pair<int, double>> column;
    for (int j = 0; j < m_; ++j) {
      column.clear();
      for (SparseMatrix::InnerIterator it(A, unknowns_[static_cast<size_t>(j)]); it; ++it)
        if (const int i = local[static_cast<size_t>(it.row())]; i >= 0 && i <= j)
          column.emplace_back(i, it.value());
      std::sort(column.begin(), column.end());
      for (const auto& [i, v] : column) {
        idx_.push_back(i);
        val_.push_back(v);
      }
      ptr_[static_cast<size_t>(j) + 1] = static_cast<int>(idx_.size());
    }
  }

  //! The dense separator block of the factor (lower triangular, zeros above the diagonal).
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> l33() const {
    const int ns = m_ - side_;
    return {l33_.data(), ns, ns};
  }

  //! CHOLMOD's solve of `system` (CHOLMOD_L or CHOLMOD_Lt: the factor's order is the given one).
  Eigen::MatrixXd solve(int system, const Eigen::MatrixXd& rhs) const {
    cholmod_dense b{};
    b.nrow = static_cast<size_t>(rhs.rows());
    b.ncol = static_cast<size_t>(rhs.cols());
    b.nzmax = b.d = b.nrow;
    b.nzmax *= b.ncol;
    b.x = const_cast<double*>(rhs.data());
    b.xtype = CHOLMOD_REAL;
    b.dtype = CHOLMOD_DOUBLE;
    auto* common = const_cast<cholmod_common*>(&common_);
    cholmod_dense* x = cholmod_solve(system, factor_, &b, common);
    if (!x)
      throw SolverError("CHOLMOD solve failed (status " + std::to_string(common_.status) + ")");
    Eigen::MatrixXd out =
        Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(x->x), rhs.rows(), rhs.cols());
    cholmod_free_dense(&x, common);
    return out;
  }

  cholmod_common common_{};
  cholmod_factor* factor_ = nullptr;
  std::vector<int> unknowns_;
  int m_ = 0, side_ = 0;
  std::vector<int> ptr_, idx_;
  std::vector<double> val_;
  std::vector<double> l33_;  //!< L_k33, dense column-major
};

//! Rows `rows` of X.
Eigen::MatrixXd gather_rows(const Eigen::MatrixXd& X, const int* rows, int count) {
  Eigen::MatrixXd out(count, X.cols());
  for (Eigen::Index c = 0; c < X.cols(); ++c)
    for (int k = 0; k < count; ++k) out(k, c) = X(rows[k], c);
  return out;
}

}  // namespace

std::optional<LinearSolveResult> solve_cholmod_split(const SparseMatrix& A,
                                                     const Eigen::MatrixXd& B,
                                                     const NestedDissection& nd) {
  const int n = static_cast<int>(A.rows());
  const int na = nd.part_a, nb = nd.part_b, ns = n - na - nb;
  if (std::min(na, nb) < kMinSideShare * n || ns > kMaxSeparator || ns < 1) return std::nullopt;
  const auto t0 = std::chrono::steady_clock::now();
  const int* perm = nd.perm.data();
  const int* sep = perm + na + nb;
  auto unknowns = [&](int first, int count) {
    std::vector<int> u(perm + first, perm + first + count);
    u.insert(u.end(), perm + na + nb, perm + n);
    return u;
  };
  auto in_parallel = [](auto&& work) {  // work(1) on another thread, work(0) on this one
    tbb::task_group group;
    group.run([&] { work(1); });
    work(0);
    group.wait();
  };
  const SingleThreadedBlas blas;
  std::array<BorderedSide, 2> sides;
  std::array<std::vector<double>, 2> gram;
  std::array<bool, 2> ok{};
  const std::array<int, 2> first = {0, na}, count = {na, nb};
  in_parallel([&](int k) {
    const auto s = static_cast<size_t>(k);
    ok[s] = sides[s].factor(A, unknowns(first[s], count[s]), ns);
    if (ok[s]) sides[s].separator_block(gram[s]);
  });
  if (!ok[0] || !ok[1]) return std::nullopt;  // the caller factors A whole (and reports why)
  // S = G_1 + G_2 - A33 (lower triangle), factored dense.
  std::vector<double>& schur = gram[0];
  std::vector<int> sep_local(static_cast<size_t>(n), -1);
  for (int k = 0; k < ns; ++k) sep_local[static_cast<size_t>(sep[k])] = k;
  for (size_t k = 0; k < schur.size(); ++k) schur[k] += gram[1][k];
  for (int j = 0; j < ns; ++j)
    for (SparseMatrix::InnerIterator it(A, sep[j]); it; ++it)
      if (const int i = sep_local[static_cast<size_t>(it.row())]; i >= j)
        schur[static_cast<size_t>(j) * static_cast<size_t>(ns) + static_cast<size_t>(i)] -=
            it.value();
  int info = 0;
  dpotrf_("L", &ns, schur.data(), &ns, &info);
  if (info != 0) return std::nullopt;
  LinearSolveResult result;
  result.stats.method = "cholmod-supernodal-split";
  result.stats.seconds_factorize = seconds_since(t0);

  const auto t1 = std::chrono::steady_clock::now();
  // x3 = S^-1 (b3 - sum A3k Akk^-1 bk), then xk = Akk^-1 (bk - Ak3 x3): one forward and one back
  // solve per side.
  const int cols = static_cast<int>(B.cols());
  std::array<Eigen::MatrixXd, 2> g = {gather_rows(B, sep, ns), Eigen::MatrixXd::Zero(ns, cols)};
  std::array<Eigen::MatrixXd, 2> z;
  in_parallel([&](int k) {
    const auto s = static_cast<size_t>(k);
    z[s] = sides[s].forward(gather_rows(B, perm + first[s], count[s]), g[s]);
  });
  Eigen::MatrixXd x3 = g[0] + g[1];
  dpotrs_("L", &ns, &cols, schur.data(), &ns, x3.data(), &ns, &info);
  result.x.resize(n, cols);
  in_parallel([&](int k) {
    const auto s = static_cast<size_t>(k);
    const Eigen::MatrixXd xk = sides[s].back(std::move(z[s]), x3);
    for (int r = 0; r < count[s]; ++r) result.x.row(perm[first[s] + r]) = xk.row(r);
  });
  for (int j = 0; j < ns; ++j) result.x.row(sep[j]) = x3.row(j);
  result.stats.seconds_solve = seconds_since(t1);
  return result;
}

}  // namespace mercator::numerics_detail
