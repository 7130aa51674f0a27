// SupernodalLu (sparse_lu.hpp): multifrontal LU without pivoting on CHOLMOD's supernodal
// symbolic analysis.
#include "numerics/sparse_lu.hpp"

#include <mercator/error.hpp>

#include "numerics/cholmod_factor.hpp"
#include "numerics/cholmod_view.hpp"
#include "numerics/solver_detail.hpp"

#include <cholmod.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

extern "C" {
void dtrsm_(const char* side, const char* uplo, const char* transa, const char* diag, const int* m,
            const int* n, const double* alpha, const double* a, const int* lda, double* b,
            const int* ldb);
void dgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
            const double* alpha, const double* a, const int* lda, const double* b, const int* ldb,
            const double* beta, double* c, const int* ldc);
}

namespace mercator::numerics_detail {

namespace {

//! Subtrees of the elimination tree with at least this many flops are factored as tasks of
//! their own (below it, TBB's task overhead outweighs the work).
constexpr double kTaskFlops = 2e6;

//! Columns eliminated one at a time inside a front before its trailing block is updated by one
//! BLAS-3 call.
constexpr int kBlock = 32;

//! A pivot counts as too small below this share of its row's largest entry in A.
constexpr double kPivotShare = 1e-13;

//! Flops of eliminating `columns` pivots from a rows x rows front.
double front_flops(int rows, int columns) {
  double f = 0.0;
  for (int k = 0; k < columns; ++k) {
    const double below = rows - k - 1;
    f += below + 2.0 * below * below;
  }
  return f;
}

}  // namespace

//! Per-thread work space: each permuted row's position in the current front, the front, and
//! the positions of a child's update rows in it.
struct SupernodalLu::Scratch {
  std::vector<int> local;
  std::vector<int> position;
  std::vector<double> front;
};

struct SupernodalLu::ScratchPool {
  tbb::enumerable_thread_specific<Scratch> threads;
};

std::optional<std::vector<int>> mirror_positions(const SparseMatrix& A, int* missing) {
  const int* ptr = A.outerIndexPtr();
  const int* idx = A.innerIndexPtr();
  std::vector<int> mirror(static_cast<size_t>(A.nonZeros()));
  for (int j = 0; j < static_cast<int>(A.cols()); ++j)
    for (int p = ptr[j]; p < ptr[j + 1]; ++p) {
      const int i = idx[p];
      const int* at = std::lower_bound(idx + ptr[i], idx + ptr[i + 1], j);
      if (at == idx + ptr[i + 1] || *at != j) {
        if (missing) *missing = p;
        return std::nullopt;
      }
      mirror[static_cast<size_t>(p)] = static_cast<int>(at - idx);
    }
  return mirror;
}

SupernodalLu::SupernodalLu(const SparseMatrix& A, const std::vector<int>& perm,
                           std::vector<int> mirror)
    : mirror_(std::move(mirror)), scratch_(std::make_unique<ScratchPool>()) {
  if (A.rows() != A.cols())
    throw InputError("SupernodalLu: the matrix is " + std::to_string(A.rows()) + "x" +
                     std::to_string(A.cols()) + ", not square");
  n_ = static_cast<int>(A.cols());
  if (mirror_.empty() && A.nonZeros() > 0) {
    int p = 0;
    std::optional<std::vector<int>> found = mirror_positions(A, &p);
    if (!found) {
      const int* ptr = A.outerIndexPtr();
      const auto j = static_cast<int>(std::upper_bound(ptr, ptr + n_ + 1, p) - ptr - 1);
      const int i = A.innerIndexPtr()[p];
      throw InputError("SupernodalLu: A(" + std::to_string(i) + ", " + std::to_string(j) +
                       ") is stored but A(" + std::to_string(j) + ", " + std::to_string(i) +
                       ") is not; the pattern must be symmetric");
    }
    mirror_ = std::move(*found);
  }
  if (mirror_.size() != static_cast<size_t>(A.nonZeros()))
    throw std::logic_error("SupernodalLu: mirror has " + std::to_string(mirror_.size()) +
                           " entries, A " + std::to_string(A.nonZeros()));
  analyze(A, perm);
  link_supernodes();
  // Not zeroed: every entry is written by the numeric factorization.
  auto* p =
      static_cast<double*>(huge_page_malloc(std::max<size_t>(panel_entries_, 1) * sizeof(double)));
  if (!p)
    throw SolverError("SupernodalLu: out of memory for the factor (" +
                      std::to_string(panel_entries_) + " entries)");
  factor_.reset(p);
}

void SupernodalLu::analyze(const SparseMatrix& A, const std::vector<int>& perm) {
  CholmodFactor cm;
  cholmod_sparse pattern = view_upper(n_, A.outerIndexPtr(), A.innerIndexPtr(), nullptr);
  pattern.xtype = CHOLMOD_PATTERN;
  cm.analyze(pattern, perm.empty() ? nullptr : perm.data(), false);
  if (!cm.factor->is_super)
    throw SolverError("CHOLMOD's analysis of the " + std::to_string(n_) +
                      "-row matrix is not supernodal");
  const cholmod_factor& L = *cm.factor;
  const auto* final_perm = static_cast<const int*>(L.Perm);
  perm_.assign(final_perm, final_perm + n_);
  inverse_.resize(static_cast<size_t>(n_));
  for (int k = 0; k < n_; ++k) inverse_[static_cast<size_t>(perm_[static_cast<size_t>(k)])] = k;
  const auto nsuper = static_cast<int>(L.nsuper);
  const auto* super = static_cast<const int*>(L.super);
  const auto* pi = static_cast<const int*>(L.pi);
  const auto* s = static_cast<const int*>(L.s);
  rows_.assign(s, s + pi[nsuper]);
  supernodes_.resize(static_cast<size_t>(nsuper));
  long long panel = 0;
  for (int k = 0; k < nsuper; ++k) {
    Supernode& node = supernodes_[static_cast<size_t>(k)];
    node.first_column = super[k];
    node.columns = super[k + 1] - super[k];
    node.row_start = pi[k];
    node.rows = pi[k + 1] - pi[k];
    node.update_rows = node.rows - node.columns;
    node.panel = panel;
    panel += static_cast<long long>(node.columns) * (node.columns + 2LL * node.update_rows);
  }
  panel_entries_ = static_cast<size_t>(panel);
}

void SupernodalLu::link_supernodes() {
  const auto nsuper = static_cast<int>(supernodes_.size());
  std::vector<int> supernode_of(static_cast<size_t>(n_));
  for (int k = 0; k < nsuper; ++k) {
    Supernode& node = supernodes_[static_cast<size_t>(k)];
    for (int c = node.first_column; c < node.first_column + node.columns; ++c)
      supernode_of[static_cast<size_t>(c)] = k;
    node.first_descendant = k;
    node.subtree_flops = front_flops(node.rows, node.columns);
    flops_ += node.subtree_flops;
  }
  children_.assign(static_cast<size_t>(nsuper), {});
  for (int k = 0; k < nsuper; ++k) {  // children come before their parent (postorder)
    Supernode& node = supernodes_[static_cast<size_t>(k)];
    if (node.update_rows == 0) {
      roots_.push_back(k);
      continue;
    }
    node.parent = supernode_of[static_cast<size_t>(
        rows_[static_cast<size_t>(node.row_start + node.columns)])];
    if (node.parent <= k) throw std::logic_error("SupernodalLu: supernodes not postordered");
    Supernode& parent = supernodes_[static_cast<size_t>(node.parent)];
    children_[static_cast<size_t>(node.parent)].push_back(k);
    parent.first_descendant = std::min(parent.first_descendant, node.first_descendant);
    parent.subtree_flops += node.subtree_flops;
  }
}

SupernodalLu::~SupernodalLu() = default;

void SupernodalLu::Free::operator()(double* p) const {
  std::free(p);
}

double SupernodalLu::factor_entries() const {
  return static_cast<double>(panel_entries_);
}

bool SupernodalLu::eliminate(const Supernode& node, double* front) const {
  const int m = node.rows;
  const int nc = node.columns;
  const int mu = node.update_rows;
  const auto at = [&](int i, int j) -> double& {
    return front[static_cast<size_t>(j) * static_cast<size_t>(m) + static_cast<size_t>(i)];
  };
  const double one = 1.0, minus_one = -1.0;
  // F11 = L11 U11, in blocks of kBlock columns: each block eliminated column by column, then
  // the rest of F11 updated by BLAS-3.
  for (int kb = 0; kb < nc; kb += kBlock) {
    const int b = std::min(kBlock, nc - kb);
    for (int k = kb; k < kb + b; ++k) {
      const double pivot = at(k, k);
      const double scale =
          row_scale_[static_cast<size_t>(perm_[static_cast<size_t>(node.first_column + k)])];
      if (!(std::abs(pivot) > kPivotShare * scale) || !std::isfinite(pivot)) return false;
      const double inverse = 1.0 / pivot;
      double* lk = &at(0, k);
      for (int i = k + 1; i < nc; ++i) lk[i] *= inverse;
      for (int j = k + 1; j < kb + b; ++j) {
        const double ukj = at(k, j);
        if (ukj == 0.0) continue;
        double* cj = &at(0, j);
        for (int i = k + 1; i < nc; ++i) cj[i] -= lk[i] * ukj;
      }
    }
    const int rest = nc - kb - b;
    if (rest == 0) continue;
    dtrsm_("L", "L", "N", "U", &b, &rest, &one, &at(kb, kb), &m, &at(kb, kb + b), &m);
    dgemm_("N", "N", &rest, &rest, &b, &minus_one, &at(kb + b, kb), &m, &at(kb, kb + b), &m, &one,
           &at(kb + b, kb + b), &m);
  }
  if (mu == 0) return true;
  // L21 = F21 U11^-1, U12 = L11^-1 F12, and the parent's Schur complement F22 - L21 U12.
  dtrsm_("R", "U", "N", "N", &mu, &nc, &one, front, &m, &at(nc, 0), &m);
  dtrsm_("L", "L", "N", "U", &nc, &mu, &one, front, &m, &at(0, nc), &m);
  dgemm_("N", "N", &mu, &mu, &nc, &minus_one, &at(nc, 0), &m, &at(0, nc), &m, &one, &at(nc, nc),
         &m);
  return true;
}

void SupernodalLu::factor_supernode(int s, const SparseMatrix& A, Scratch& scratch) {
  const Supernode& node = supernodes_[static_cast<size_t>(s)];
  const auto m = static_cast<size_t>(node.rows);
  if (scratch.local.size() != static_cast<size_t>(n_))
    scratch.local.resize(static_cast<size_t>(n_));
  const int* rows = rows_.data() + node.row_start;
  for (int r = 0; r < node.rows; ++r) scratch.local[static_cast<size_t>(rows[r])] = r;
  scratch.front.assign(m * m, 0.0);
  assemble(s, A, scratch);
  if (!eliminate(node, scratch.front.data())) {
    failed_ = true;
    return;
  }
  store(s, scratch.front.data());
}

void SupernodalLu::assemble(int s, const SparseMatrix& A, Scratch& scratch) {
  const Supernode& node = supernodes_[static_cast<size_t>(s)];
  const auto m = static_cast<size_t>(node.rows);
  const int k1 = node.first_column;
  const int k2 = k1 + node.columns;
  double* front = scratch.front.data();
  // A's entries of the supernode's columns (rows from k1 on) and of its rows (columns after k2).
  const int* ptr = A.outerIndexPtr();
  const int* idx = A.innerIndexPtr();
  const double* val = A.valuePtr();
  for (int c = 0; c < node.columns; ++c) {
    const int original = perm_[static_cast<size_t>(k1 + c)];
    for (int p = ptr[original]; p < ptr[original + 1]; ++p) {
      const int i = inverse_[static_cast<size_t>(idx[p])];
      if (i < k1) continue;
      const auto r = static_cast<size_t>(scratch.local[static_cast<size_t>(i)]);
      front[static_cast<size_t>(c) * m + r] += val[p];
      if (i >= k2) front[r * m + static_cast<size_t>(c)] += val[mirror_[static_cast<size_t>(p)]];
    }
  }
  // The children's Schur complements (extend-add), released once added.
  std::vector<int>& position = scratch.position;
  for (const int child : children_[static_cast<size_t>(s)]) {
    const Supernode& c = supernodes_[static_cast<size_t>(child)];
    const auto mc = static_cast<size_t>(c.update_rows);
    const int* below = rows_.data() + c.row_start + c.columns;
    position.resize(mc);
    for (size_t a = 0; a < mc; ++a) position[a] = scratch.local[static_cast<size_t>(below[a])];
    std::vector<double>& update = updates_[static_cast<size_t>(child)];
    for (size_t b = 0; b < mc; ++b) {
      double* column = front + static_cast<size_t>(position[b]) * m;
      const double* from = update.data() + b * mc;
      for (size_t a = 0; a < mc; ++a) column[position[a]] += from[a];
    }
    std::vector<double>().swap(update);
  }
}

void SupernodalLu::store(int s, const double* front) {
  const Supernode& node = supernodes_[static_cast<size_t>(s)];
  const auto m = static_cast<size_t>(node.rows);
  const auto nc = static_cast<size_t>(node.columns);
  const auto mu = static_cast<size_t>(node.update_rows);
  double* diagonal = factor_.get() + node.panel;  // the blocks of Supernode::panel
  double* l21 = diagonal + nc * nc;
  double* u12 = l21 + mu * nc;
  for (size_t c = 0; c < nc; ++c) {
    std::copy_n(front + c * m, nc, diagonal + c * nc);
    std::copy_n(front + c * m + nc, mu, l21 + c * mu);
  }
  for (size_t a = 0; a < mu; ++a) std::copy_n(front + (nc + a) * m, nc, u12 + a * nc);
  if (mu == 0) return;
  std::vector<double>& update = updates_[static_cast<size_t>(s)];
  update.resize(mu * mu);
  for (size_t b = 0; b < mu; ++b)
    std::copy_n(front + (nc + b) * m + nc, mu, update.data() + b * mu);
}

void SupernodalLu::factor_range(int first, int last, const SparseMatrix& A) {
  Scratch& scratch = scratch_->threads.local();
  for (int k = first; k <= last && !failed_; ++k) factor_supernode(k, A, scratch);
}

void SupernodalLu::factor_forest(const std::vector<int>& tops, const SparseMatrix& A) {
  std::vector<int> heavy;
  for (const int t : tops)
    if (supernodes_[static_cast<size_t>(t)].subtree_flops >= kTaskFlops) heavy.push_back(t);
  const auto light = [&] {
    for (const int t : tops)
      if (supernodes_[static_cast<size_t>(t)].subtree_flops < kTaskFlops)
        factor_range(supernodes_[static_cast<size_t>(t)].first_descendant, t, A);
  };
  if (heavy.size() < 2) {
    light();
    if (!heavy.empty()) factor_subtree(heavy[0], A);  // a chain: descend to where it branches
    return;
  }
  tbb::task_group group;
  for (const int t : heavy) group.run([this, t, &A] { factor_subtree(t, A); });
  light();
  group.wait();
}

void SupernodalLu::factor_subtree(int s, const SparseMatrix& A) {
  factor_forest(children_[static_cast<size_t>(s)], A);
  if (!failed_) factor_range(s, s, A);
}

bool SupernodalLu::factorize(const SparseMatrix& A) {
  factored_ = false;
  failed_ = false;
  if (A.cols() != n_ || A.nonZeros() != static_cast<Eigen::Index>(mirror_.size()))
    throw std::logic_error("SupernodalLu::factorize: A's pattern differs from the analyzed one");
  row_scale_.assign(static_cast<size_t>(n_), 0.0);
  const int* idx = A.innerIndexPtr();
  const double* val = A.valuePtr();
  for (Eigen::Index p = 0; p < A.nonZeros(); ++p) {
    double& scale = row_scale_[static_cast<size_t>(idx[p])];
    scale = std::max(scale, std::abs(val[p]));
  }
  updates_.assign(supernodes_.size(), {});
  factor_forest(roots_, A);
  updates_.clear();
  factored_ = !failed_;
  return factored_;
}

Eigen::MatrixXd SupernodalLu::solve(const Eigen::MatrixXd& B) const {
  if (!factored_) throw std::logic_error("SupernodalLu::solve: no successful factorize before it");
  if (B.rows() != n_)
    throw std::logic_error("SupernodalLu::solve: B has " + std::to_string(B.rows()) +
                           " rows, the matrix " + std::to_string(n_));
  Eigen::MatrixXd X(n_, B.cols());
  for (Eigen::Index c = 0; c < B.cols(); ++c)
    for (int j = 0; j < n_; ++j) X(j, c) = B(perm_[static_cast<size_t>(j)], c);
  forward_solve(X);
  back_solve(X);
  Eigen::MatrixXd out(n_, B.cols());
  for (Eigen::Index c = 0; c < B.cols(); ++c)
    for (int j = 0; j < n_; ++j) out(perm_[static_cast<size_t>(j)], c) = X(j, c);
  return out;
}

void SupernodalLu::forward_solve(Eigen::MatrixXd& X) const {
  // Supernodes in order: x1 = L11^-1 x1, then x2 -= L21 x1.
  const int k = static_cast<int>(X.cols());
  const int n = n_;
  const double one = 1.0, zero = 0.0;
  std::vector<double> product;
  for (const Supernode& node : supernodes_) {
    const int nc = node.columns, mu = node.update_rows;
    const double* diagonal = factor_.get() + node.panel;
    double* x1 = X.data() + node.first_column;
    dtrsm_("L", "L", "N", "U", &nc, &k, &one, diagonal, &nc, x1, &n);
    if (mu == 0) continue;
    product.resize(static_cast<size_t>(mu) * static_cast<size_t>(k));
    const double* l21 = diagonal + static_cast<size_t>(nc) * static_cast<size_t>(nc);
    dgemm_("N", "N", &mu, &k, &nc, &one, l21, &mu, x1, &n, &zero, product.data(), &mu);
    const int* below = rows_.data() + node.row_start + nc;
    for (int c = 0; c < k; ++c)
      for (int a = 0; a < mu; ++a) X(below[a], c) -= product[static_cast<size_t>(c * mu + a)];
  }
}

void SupernodalLu::back_solve(Eigen::MatrixXd& X) const {
  // Supernodes in reverse: x1 = U11^-1 (x1 - U12 x2).
  const int k = static_cast<int>(X.cols());
  const int n = n_;
  const double one = 1.0, minus_one = -1.0;
  std::vector<double> x2;
  for (auto it = supernodes_.rbegin(); it != supernodes_.rend(); ++it) {
    const Supernode& node = *it;
    const int nc = node.columns, mu = node.update_rows;
    const double* diagonal = factor_.get() + node.panel;
    double* x1 = X.data() + node.first_column;
    if (mu > 0) {
      x2.resize(static_cast<size_t>(mu) * static_cast<size_t>(k));
      const int* below = rows_.data() + node.row_start + nc;
      for (int c = 0; c < k; ++c)
        for (int a = 0; a < mu; ++a) x2[static_cast<size_t>(c * mu + a)] = X(below[a], c);
      const double* u12 =
          diagonal + static_cast<size_t>(nc) * (static_cast<size_t>(nc) + static_cast<size_t>(mu));
      dgemm_("N", "N", &nc, &k, &mu, &minus_one, u12, &nc, x2.data(), &mu, &one, x1, &n);
    }
    dtrsm_("L", "U", "N", "N", &nc, &k, &one, diagonal, &nc, x1, &n);
  }
}

}  // namespace mercator::numerics_detail
