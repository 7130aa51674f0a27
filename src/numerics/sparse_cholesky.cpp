// SparseCholesky (sparse_cholesky.hpp): CHOLMOD's supernodal factorization of a fixed pattern,
// analyzed once and refactored numerically, whole or split at the first separator of a nested
// dissection with both sides on two threads. With the split, the ordering and factorization of
// the lion-head-loop3 Laplacian (534k unknowns) take 3.3-3.8 s instead of 4.3-4.7 s.
#include <mercator/error.hpp>
#include <mercator/numerics/ordering.hpp>
#include <mercator/numerics/sparse_cholesky.hpp>

#include "numerics/cholmod_factor.hpp"
#include "numerics/cholmod_view.hpp"

#include <cholmod.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <array>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void dpotrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             double* b, const int* ldb, int* info);
void dsyrk_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha,
            const double* a, const int* lda, const double* beta, double* c, const int* ldc);
}

namespace mercator {
namespace {

using numerics_detail::CholmodFactor;
using numerics_detail::view_upper;

//! Splits are used when each side has at least this share of the unknowns (below it hardly
//! anything runs in parallel) ...
constexpr double kMinSideShare = 0.1;
//! ... and the separator at most this many (its dense Schur complement: 8 ns^2 bytes, 3 copies).
constexpr int kMaxSeparator = 6000;

//! CHOLMOD view of the lower triangle in `p` with values x (null: pattern only).
cholmod_sparse view_lower(const LowerPattern& p, const double* x) {
  cholmod_sparse s = view_upper(p.n, p.col_start.data(), p.row_index.data(), x);
  s.stype = -1;
  if (!x) s.xtype = CHOLMOD_PATTERN;
  return s;
}

//! visit(i, j, k) for every entry k of a's lower triangle whose row and column both belong to a
//! subset of the unknowns (local[v] >= 0: v's index in the subset), with i <= j their indices.
template <class Visit>
void for_each_entry_within(const LowerPattern& a, const std::vector<int>& local, Visit&& visit) {
  for (int c = 0; c < a.n; ++c) {
    const int lc = local[static_cast<size_t>(c)];
    if (lc < 0) continue;
    for (int k = a.col_start[static_cast<size_t>(c)]; k < a.col_start[static_cast<size_t>(c) + 1];
         ++k)
      if (const int lr = local[static_cast<size_t>(a.row_index[static_cast<size_t>(k)])]; lr >= 0)
        visit(std::min(lc, lr), std::max(lc, lr), k);
  }
}

//! One bordered side M_k: its unknowns (original indices: the side's, then the separator's), the
//! upper triangle of A restricted to them in that order (each entry's value taken from `source`
//! in A's lower-triangle values), and CHOLMOD's factor of it, analyzed once.
class BorderedSide {
 public:
  BorderedSide(const LowerPattern& a, std::vector<int> unknowns, int separator_size)
      : unknowns_(std::move(unknowns)),
        m_(static_cast<int>(unknowns_.size())),
        side_(m_ - separator_size) {
    build_upper(a);
    cholmod_sparse view = view_upper(m_, ptr_.data(), idx_.data(), nullptr);
    view.xtype = CHOLMOD_PATTERN;
    chol_.analyze(view, nullptr, true);  // the dissection's order, the separator last
  }

  //! Factors M_k (+ shift I) from A's values; false if it is not positive definite or CHOLMOD
  //! did not make it supernodal (the separator block is read from the supernodes).
  bool factor(const double* values, double shift) {
    for (size_t k = 0; k < source_.size(); ++k) val_[k] = values[source_[k]];
    for (int j = 0; j < m_; ++j)
      val_[static_cast<size_t>(ptr_[static_cast<size_t>(j) + 1] - 1)] += shift;
    cholmod_sparse a = view_upper(m_, ptr_.data(), idx_.data(), val_.data());
    return chol_.factorize(a, 0.0) && chol_.factor->is_super;
  }

  //! After a failed factor: the unknown whose pivot failed, or -1.
  [[nodiscard]] int failed_unknown() const {
    const size_t minor = chol_.factor->minor;
    return minor < unknowns_.size() ? unknowns_[minor] : -1;
  }
  [[nodiscard]] double flops() const { return chol_.common.fl; }

  //! Copies the separator block L_k33 of the factor (dense) and returns L_k33 L_k33^T (lower
  //! triangle, column-major ns x ns) = A33 - A3k Akk^-1 Ak3.
  void separator_block(std::vector<double>& gram) {
    const int ns = m_ - side_;
    const cholmod_factor* f = chol_.factor;
    l33_.assign(static_cast<size_t>(ns) * static_cast<size_t>(ns), 0.0);
    const auto* super = static_cast<const int*>(f->super);
    const auto* pi = static_cast<const int*>(f->pi);
    const auto* px = static_cast<const int*>(f->px);
    const auto* ls = static_cast<const int*>(f->s);
    const auto* lx = static_cast<const double*>(f->x);
    for (size_t s = 0; s < f->nsuper; ++s) {
      const int c0 = super[s], c1 = super[s + 1];
      if (c1 <= side_) continue;
      const int rows = pi[s + 1] - pi[s];
      for (int c = std::max(c0, side_); c < c1; ++c) {
        const double* col = lx + px[s] + static_cast<ptrdiff_t>(c - c0) * rows;
        for (int r = c - c0; r < rows; ++r) {  // rows of column c: from its diagonal on
          const int i = ls[pi[s] + r];
          l33_[static_cast<size_t>(c - side_) * static_cast<size_t>(ns) +
               static_cast<size_t>(i - side_)] = col[r];
        }
      }
    }
    gram.assign(l33_.size(), 0.0);
    const double one = 1.0, zero = 0.0;
    dsyrk_("L", "N", &ns, &ns, &one, l33_.data(), &ns, &zero, gram.data(), &ns);
  }

  //! Forward solve L_k z = [bk; 0]: z = [Lkk^-1 bk; -Lk33^-1 A3k Akk^-1 bk]. Returns z (m x cols)
  //! and adds L_k33 z3 = -A3k Akk^-1 bk to g (the separator's right-hand side).
  Eigen::MatrixXd forward(const Eigen::MatrixXd& B, Eigen::MatrixXd& g) const {
    Eigen::MatrixXd y = Eigen::MatrixXd::Zero(m_, B.cols());
    for (Eigen::Index c = 0; c < B.cols(); ++c)
      for (int r = 0; r < side_; ++r) y(r, c) = B(unknowns_[static_cast<size_t>(r)], c);
    Eigen::MatrixXd z = chol_.solve(CHOLMOD_L, y);
    g += l33() * z.bottomRows(m_ - side_);
    return z;
  }

  //! Back solve L_k^T [xk; x3] = [zk; L_k33^T x3] (zk from forward): xk = Akk^-1 (bk - Ak3 x3),
  //! written to the side's rows of X.
  void back(Eigen::MatrixXd z, const Eigen::MatrixXd& x3, Eigen::MatrixXd& X) const {
    z.bottomRows(m_ - side_) = l33().transpose() * x3;
    const Eigen::MatrixXd x = chol_.solve(CHOLMOD_Lt, z);
    for (int r = 0; r < side_; ++r) X.row(unknowns_[static_cast<size_t>(r)]) = x.row(r);
  }

 private:
  //! Upper triangle of A(unknowns, unknowns), compressed columns with sorted rows, and where
  //! each entry is in A's lower triangle.
  void build_upper(const LowerPattern& a) {
    std::vector<int> local(static_cast<size_t>(a.n), -1);
    for (int j = 0; j < m_; ++j) local[static_cast<size_t>(unknowns_[static_cast<size_t>(j)])] = j;
    // Two passes over A's entries inside M_k (count per column, then place: flat arrays, no
    // per-column allocation), then each column sorted by row.
    ptr_.assign(static_cast<size_t>(m_) + 1, 0);
    for_each_entry_within(a, local, [&](int, int j, int) { ++ptr_[static_cast<size_t>(j) + 1]; });
    for (int j = 0; j < m_; ++j) ptr_[static_cast<size_t>(j) + 1] += ptr_[static_cast<size_t>(j)];
    std::vector<std::pair<int, int>> entries(static_cast<size_t>(ptr_.back()));
    std::vector<int> next(ptr_.begin(), ptr_.end() - 1);
    for_each_entry_within(a, local, [&](int i, int j, int k) {
      entries[static_cast<size_t>(next[static_cast<size_t>(j)]++)] = {i, k};
    });
    idx_.resize(entries.size());
    source_.resize(entries.size());
    for (int j = 0; j < m_; ++j) {
      const auto begin = entries.begin() + ptr_[static_cast<size_t>(j)];
      const auto end = entries.begin() + ptr_[static_cast<size_t>(j) + 1];
      std::sort(begin, end);
      for (auto it = begin; it != end; ++it) {
        const auto e = static_cast<size_t>(it - entries.begin());
        idx_[e] = it->first;
        source_[e] = it->second;
      }
    }
    val_.assign(idx_.size(), 0.0);
  }

  //! The dense separator block of the factor (lower triangular, zeros above the diagonal).
  [[nodiscard]] Eigen::Map<const Eigen::MatrixXd> l33() const {
    const int ns = m_ - side_;
    return {l33_.data(), ns, ns};
  }

  std::vector<int> unknowns_;
  int m_ = 0, side_ = 0;
  std::vector<int> ptr_, idx_, source_;
  std::vector<double> val_;
  std::vector<double> l33_;  //!< L_k33, dense column-major
  CholmodFactor chol_;
};

//! work(1) on another thread, work(0) on this one.
template <class Work>
void on_two_threads(Work&& work) {
  tbb::task_group group;
  group.run([&] { work(1); });
  work(0);
  group.wait();
}

void check_pattern(const LowerPattern& p, const NestedDissection& order) {
  const auto n = static_cast<size_t>(p.n);
  bool ok = p.n >= 0 && p.col_start.size() == n + 1 && p.col_start[0] == 0 &&
            static_cast<size_t>(p.col_start[n]) == p.row_index.size();
  for (size_t j = 0; ok && j < n; ++j) {
    const int begin = p.col_start[j], end = p.col_start[j + 1];
    ok = begin < end && p.row_index[static_cast<size_t>(begin)] == static_cast<int>(j);
    for (int k = begin + 1; ok && k < end; ++k)
      ok = p.row_index[static_cast<size_t>(k)] > p.row_index[static_cast<size_t>(k) - 1] &&
           p.row_index[static_cast<size_t>(k)] < p.n;
  }
  if (!ok)
    throw InputError(
        "SparseCholesky: the pattern must be a lower triangle in compressed columns with sorted "
        "rows and every diagonal entry present");
  if (order.perm.empty()) return;
  std::vector<char> seen(n, 0);
  ok = order.perm.size() == n && order.part_a >= 0 && order.part_b >= 0 &&
       static_cast<size_t>(order.part_a) + static_cast<size_t>(order.part_b) <= n;
  for (size_t k = 0; ok && k < n; ++k) {
    const int v = order.perm[k];
    ok = v >= 0 && v < p.n && !seen[static_cast<size_t>(v)];
    if (ok) seen[static_cast<size_t>(v)] = 1;
  }
  if (!ok)
    throw InputError("SparseCholesky: the order must be a permutation of the " +
                     std::to_string(p.n) + " unknowns with part sizes that fit");
}

}  // namespace

struct SparseCholesky::Impl {
  LowerPattern pattern;
  std::optional<CholmodFactor> whole;                  // when not split
  std::array<std::unique_ptr<BorderedSide>, 2> sides;  // when split
  std::vector<int> separator;               // the separator's unknowns, in the dissection's order
  std::vector<std::pair<int, size_t>> a33;  // separator entries: (value index, dense position)
  std::vector<double> schur;                // Cholesky factor of S (lower, column-major)
  int failed = -1;
  bool factored = false;  // the last factorize succeeded
  double schur_flops = 0.0;

  Impl(LowerPattern p, const NestedDissection& order) : pattern(std::move(p)) {
    check_pattern(pattern, order);
    const int n = pattern.n, na = order.part_a, nb = order.part_b, ns = n - na - nb;
    const bool split = !order.perm.empty() && na > 0 && nb > 0 && ns >= 1 &&
                       std::min(na, nb) >= kMinSideShare * n && ns <= kMaxSeparator;
    if (!split) {
      whole.emplace();
      cholmod_sparse a = view_lower(pattern, nullptr);
      whole->analyze(a, order.perm.empty() ? nullptr : order.perm.data(), false);
      return;
    }
    const int* perm = order.perm.data();
    separator.assign(perm + na + nb, perm + n);
    std::vector<int> sep_local(static_cast<size_t>(n), -1);
    for (int k = 0; k < ns; ++k)
      sep_local[static_cast<size_t>(separator[static_cast<size_t>(k)])] = k;
    for_each_entry_within(pattern, sep_local, [&](int i, int j, int k) {
      a33.emplace_back(k,
                       static_cast<size_t>(i) * static_cast<size_t>(ns) + static_cast<size_t>(j));
    });
    const std::array<int, 2> first = {0, na}, count = {na, nb};
    on_two_threads([&](int k) {
      std::vector<int> u(perm + first[static_cast<size_t>(k)],
                         perm + first[static_cast<size_t>(k)] + count[static_cast<size_t>(k)]);
      u.insert(u.end(), separator.begin(), separator.end());
      sides[static_cast<size_t>(k)] = std::make_unique<BorderedSide>(pattern, std::move(u), ns);
    });
    schur_flops = static_cast<double>(ns) * ns * ns / 3.0;
  }
};

SparseCholesky::SparseCholesky(LowerPattern pattern, const NestedDissection& order)
    : impl_(std::make_unique<Impl>(std::move(pattern), order)) {}
SparseCholesky::~SparseCholesky() = default;

bool SparseCholesky::is_split() const {
  return !impl_->whole;
}

int SparseCholesky::failed_unknown() const {
  return impl_->failed;
}

double SparseCholesky::flops() const {
  if (impl_->whole) return impl_->whole->common.fl;
  return impl_->sides[0]->flops() + impl_->sides[1]->flops() + impl_->schur_flops;
}

bool SparseCholesky::factorize(const double* values, double shift) {
  Impl& m = *impl_;
  m.failed = -1;
  m.factored = false;
  if (m.whole) {
    cholmod_sparse a = view_lower(m.pattern, values);
    if (m.whole->factorize(a, shift)) return m.factored = true;
    const cholmod_factor* L = m.whole->factor;
    const auto* perm = static_cast<const int*>(L->Perm);
    m.failed = static_cast<int>(perm ? perm[L->minor] : static_cast<int>(L->minor));
    return false;
  }
  std::array<std::vector<double>, 2> gram;
  std::array<bool, 2> ok{};
  on_two_threads([&](int k) {
    BorderedSide& side = *m.sides[static_cast<size_t>(k)];
    ok[static_cast<size_t>(k)] = side.factor(values, shift);
    if (ok[static_cast<size_t>(k)]) side.separator_block(gram[static_cast<size_t>(k)]);
  });
  for (size_t k = 0; k < 2; ++k)
    if (!ok[k]) {
      m.failed = m.sides[k]->failed_unknown();
      return false;
    }
  // S = G_1 + G_2 - A33 - shift I (lower triangle), factored dense.
  const int ns = static_cast<int>(m.separator.size());
  m.schur.swap(gram[0]);
  for (size_t k = 0; k < m.schur.size(); ++k) m.schur[k] += gram[1][k];
  for (const auto& [k, at] : m.a33) m.schur[at] -= values[k];
  for (int j = 0; j < ns; ++j)
    m.schur[static_cast<size_t>(j) * (static_cast<size_t>(ns) + 1)] -= shift;
  int info = 0;
  dpotrf_("L", &ns, m.schur.data(), &ns, &info);
  if (info == 0) return m.factored = true;
  m.failed = m.separator[static_cast<size_t>(std::max(info, 1) - 1)];
  return false;
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& B) const {
  const Impl& m = *impl_;
  if (!m.factored)
    throw std::logic_error("SparseCholesky::solve: no successful factorize before it");
  if (B.rows() != m.pattern.n)
    throw std::logic_error("SparseCholesky::solve: B has " + std::to_string(B.rows()) +
                           " rows, the matrix " + std::to_string(m.pattern.n));
  if (m.whole) return m.whole->solve(CHOLMOD_A, B);
  // x3 = S^-1 (b3 - sum A3k Akk^-1 bk), then xk = Akk^-1 (bk - Ak3 x3): one forward and one back
  // solve per side.
  const int ns = static_cast<int>(m.separator.size());
  const int cols = static_cast<int>(B.cols());
  std::array<Eigen::MatrixXd, 2> g = {Eigen::MatrixXd(ns, cols), Eigen::MatrixXd::Zero(ns, cols)};
  for (int c = 0; c < cols; ++c)
    for (int j = 0; j < ns; ++j) g[0](j, c) = B(m.separator[static_cast<size_t>(j)], c);
  std::array<Eigen::MatrixXd, 2> z;
  on_two_threads([&](int k) {
    const auto s = static_cast<size_t>(k);
    z[s] = m.sides[s]->forward(B, g[s]);
  });
  Eigen::MatrixXd x3 = g[0] + g[1];
  int info = 0;
  dpotrs_("L", &ns, &cols, m.schur.data(), &ns, x3.data(), &ns, &info);
  Eigen::MatrixXd X(B.rows(), cols);
  on_two_threads([&](int k) {
    const auto s = static_cast<size_t>(k);
    m.sides[s]->back(std::move(z[s]), x3, X);
  });
  for (int j = 0; j < ns; ++j) X.row(m.separator[static_cast<size_t>(j)]) = x3.row(j);
  return X;
}

LowerPattern lower_pattern(const SparseMatrix& A, std::vector<double>* values) {
  LowerPattern p;
  p.n = static_cast<int>(A.cols());
  p.col_start.assign(static_cast<size_t>(p.n) + 1, 0);
  if (values) values->clear();
  for (int j = 0; j < p.n; ++j) {
    bool diagonal = false;
    for (SparseMatrix::InnerIterator it(A, j); it; ++it) {
      if (it.row() < j) continue;
      if (!diagonal && it.row() > j) {  // a structural zero on the diagonal: stored explicitly
        p.row_index.push_back(j);
        if (values) values->push_back(0.0);
      }
      diagonal = true;
      p.row_index.push_back(static_cast<int>(it.row()));
      if (values) values->push_back(it.value());
    }
    if (!diagonal) {
      p.row_index.push_back(j);
      if (values) values->push_back(0.0);
    }
    p.col_start[static_cast<size_t>(j) + 1] = static_cast<int>(p.row_index.size());
  }
  return p;
}

}  // namespace mercator
