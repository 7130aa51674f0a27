// Smoothed-aggregation AMG (Vanek, Mandel & Brezina 1996) and the Krylov solvers it
// preconditions (amg.hpp). Every kernel works on the CSR arrays of the levels.
#include "numerics/amg.hpp"

#include <mercator/error.hpp>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>

namespace mercator::numerics_detail {
namespace {

//! j is a strong neighbour of i when |a_ij| >= kStrength sqrt(|a_ii a_jj|) (Vanek et al.'s
//! epsilon for 2D problems).
constexpr double kStrength = 0.08;
//! Levels of at most this many unknowns are not coarsened further; the coarsest is factored.
constexpr int kCoarsest = 400;
//! A coarsening that keeps more than this share of the unknowns has stalled: it is redone with
//! every connection strong, and the hierarchy ends if it stalls again.
constexpr double kStall = 0.8;
//! The coarsest level is factored densely only up to this size.
constexpr int kMaxDense = 3000;
constexpr int kMaxLevels = 30;

CsrView view(const RowMajorMatrix& m) {
  return {static_cast<int>(m.rows()), m.outerIndexPtr(), m.innerIndexPtr(), m.valuePtr()};
}

//! y = M x (add: y += M x).
void multiply(const RowMajorMatrix& m, const double* x, double* y, bool add) {
  const CsrView v = view(m);
  for (int i = 0; i < v.n; ++i) {
    double s = add ? y[i] : 0.0;
    for (int p = v.ptr[i]; p < v.ptr[i + 1]; ++p) s += v.val[p] * x[v.idx[p]];
    y[i] = s;
  }
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

//! 1 / a_ii per row. \throw SolverError for a zero diagonal on a coarse level.
std::vector<double> inverse_diagonal(const RowMajorMatrix& a) {
  const CsrView v = view(a);
  std::vector<double> inv(static_cast<std::size_t>(v.n), 0.0);
  for (int i = 0; i < v.n; ++i) {
    for (int p = v.ptr[i]; p < v.ptr[i + 1]; ++p)
      if (v.idx[p] == i) inv[i] += v.val[p];
    if (!(inv[i] != 0.0) || !std::isfinite(inv[i]))
      throw SolverError("amg: a coarse level has a zero diagonal entry; use --solver direct");
    inv[i] = 1.0 / inv[i];
  }
  return inv;
}

//! Aggregates of the strong-connection graph (Vanek et al.'s three passes): a vertex whose
//! strong neighbours are all free forms an aggregate with them; a vertex left over joins the
//! first-pass aggregate it is most strongly connected to; what is still left forms aggregates
//! with its free strong neighbours. Returns the aggregate of each unknown; `count` their number.
std::vector<int> aggregate(const RowMajorMatrix& a, const std::vector<double>& inv_diag,
                           double strength, int& count) {
  const CsrView v = view(a);
  auto strong = [&](int i, int p) {
    const int j = v.idx[p];
    return j != i &&
           std::abs(v.val[p]) * std::abs(v.val[p]) * std::abs(inv_diag[i] * inv_diag[j]) >=
               strength * strength;
  };
  std::vector<int> agg(static_cast<std::size_t>(v.n), -1);
  count = 0;
  for (int i = 0; i < v.n; ++i) {
    if (agg[i] >= 0) continue;
    bool free = true, any = false;
    for (int p = v.ptr[i]; p < v.ptr[i + 1] && free; ++p)
      if (strong(i, p)) {
        any = true;
        free = agg[v.idx[p]] < 0;
      }
    if (!free || !any) continue;
    agg[i] = count;
    for (int p = v.ptr[i]; p < v.ptr[i + 1]; ++p)
      if (strong(i, p)) agg[v.idx[p]] = count;
    ++count;
  }
  const std::vector<int> first = agg;
  for (int i = 0; i < v.n; ++i) {
    if (agg[i] >= 0) continue;
    double best = 0.0;
    for (int p = v.ptr[i]; p < v.ptr[i + 1]; ++p)
      if (strong(i, p) && first[v.idx[p]] >= 0 && std::abs(v.val[p]) > best) {
        best = std::abs(v.val[p]);
        agg[i] = first[v.idx[p]];
      }
  }
  for (int i = 0; i < v.n; ++i) {
    if (agg[i] >= 0) continue;
    agg[i] = count;
    for (int p = v.ptr[i]; p < v.ptr[i + 1]; ++p)
      if (strong(i, p) && agg[v.idx[p]] < 0) agg[v.idx[p]] = count;
    ++count;
  }
  return agg;
}

//! P = (I - omega D^-1 A) P0, P0 the aggregates' indicator columns (Vanek et al.: damped
//! Jacobi smoothing of P0). rho >= rho(D^-1 A) is Gershgorin's bound, which exceeds the exact rho
//! that Vanek's 4 / (3 rho) assumes (it is 2 for the convex-combination systems, thesis eq.
//! 1.15); omega = 1.6 / rho took fewer iterations on every system measured (commit 325e30e).
//! The rows in parallel (each on its own: the same on any number of threads).
RowMajorMatrix smoothed_prolongator(const RowMajorMatrix& a, const std::vector<double>& inv_diag,
                                    const std::vector<int>& agg, int count) {
  const CsrView v = view(a);
  double rho = 0.0;
  for (int i = 0; i < v.n; ++i) {
    double s = 0.0;
    for (int p = v.ptr[i]; p < v.ptr[i + 1]; ++p) s += std::abs(v.val[p]);
    rho = std::max(rho, s * std::abs(inv_diag[i]));
  }
  const double omega = 1.6 / rho;
  using Row = std::vector<std::pair<int, double>>;
  tbb::enumerable_thread_specific<Row> scratch;
  // Row i of P: (agg[i], 1) and (agg[j], -omega a_ij / a_ii) for its entries, merged by column.
  auto merged_row = [&](int i, Row& row) {
    row.clear();
    row.emplace_back(agg[i], 1.0);
    for (int p = v.ptr[i]; p < v.ptr[i + 1]; ++p)
      row.emplace_back(agg[v.idx[p]], -omega * inv_diag[i] * v.val[p]);
    std::sort(row.begin(), row.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    std::size_t end = 0;
    for (std::size_t k = 0; k < row.size(); ++k) {
      if (k > 0 && row[k].first == row[end - 1].first) {
        row[end - 1].second += row[k].second;
      } else {
        row[end++] = row[k];
      }
    }
    row.resize(end);
  };
  RowMajorMatrix prolongator(v.n, count);  // filled in place: no copy
  int* ptr = prolongator.outerIndexPtr();
  tbb::parallel_for(tbb::blocked_range<int>(0, v.n, 4096), [&](const tbb::blocked_range<int>& r) {
    Row& row = scratch.local();
    for (int i = r.begin(); i < r.end(); ++i) {
      merged_row(i, row);
      ptr[i + 1] = static_cast<int>(row.size());
    }
  });
  for (int i = 0; i < v.n; ++i) ptr[i + 1] += ptr[i];
  prolongator.resizeNonZeros(ptr[v.n]);
  int* idx = prolongator.innerIndexPtr();
  double* val = prolongator.valuePtr();
  tbb::parallel_for(tbb::blocked_range<int>(0, v.n, 4096), [&](const tbb::blocked_range<int>& r) {
    Row& row = scratch.local();
    for (int i = r.begin(); i < r.end(); ++i) {
      merged_row(i, row);
      for (std::size_t k = 0; k < row.size(); ++k) {
        idx[ptr[i] + k] = row[k].first;
        val[ptr[i] + k] = row[k].second;
      }
    }
  });
  return prolongator;
}

//! C = A B row by row (Gustavson), the rows in parallel: each row's entries are summed in the
//! order of A's row, so C is the same on any number of threads; columns ascending in each row.
RowMajorMatrix product(const RowMajorMatrix& a, const RowMajorMatrix& b) {
  const CsrView va = view(a), vb = view(b);
  const auto m = static_cast<std::size_t>(b.cols());
  struct Scratch {
    std::vector<int> mark;
    std::vector<double> sum;
  };
  tbb::enumerable_thread_specific<Scratch> scratch([m] {
    return Scratch{std::vector<int>(m, -1), {}};
  });
  RowMajorMatrix c(va.n, static_cast<Eigen::Index>(m));  // filled in place: no copy of C
  int* ptr = c.outerIndexPtr();
  tbb::parallel_for(tbb::blocked_range<int>(0, va.n, 4096), [&](const tbb::blocked_range<int>& r) {
    std::vector<int>& mark = scratch.local().mark;
    for (int i = r.begin(); i < r.end(); ++i) {
      int count = 0;
      for (int p = va.ptr[i]; p < va.ptr[i + 1]; ++p)
        for (int q = vb.ptr[va.idx[p]]; q < vb.ptr[va.idx[p] + 1]; ++q)
          if (mark[vb.idx[q]] != i) {
            mark[vb.idx[q]] = i;
            ++count;
          }
      ptr[i + 1] = count;
    }
  });
  for (int i = 0; i < va.n; ++i) ptr[i + 1] += ptr[i];
  c.resizeNonZeros(ptr[va.n]);
  int* idx = c.innerIndexPtr();
  double* val = c.valuePtr();
  for (Scratch& s : scratch) {
    std::fill(s.mark.begin(), s.mark.end(), -1);
    s.sum.assign(m, 0.0);
  }
  tbb::parallel_for(tbb::blocked_range<int>(0, va.n, 4096), [&](const tbb::blocked_range<int>& r) {
    Scratch& s = scratch.local();
    if (s.sum.size() != m) s.sum.assign(m, 0.0);  // a thread that joined after pass one
    for (int i = r.begin(); i < r.end(); ++i) {
      int end = ptr[i];
      for (int p = va.ptr[i]; p < va.ptr[i + 1]; ++p)
        for (int q = vb.ptr[va.idx[p]]; q < vb.ptr[va.idx[p] + 1]; ++q) {
          const int j = vb.idx[q];
          if (s.mark[j] != i) {
            s.mark[j] = i;
            s.sum[j] = 0.0;
            idx[end++] = j;
          }
          s.sum[j] += va.val[p] * vb.val[q];
        }
      std::sort(idx + ptr[i], idx + end);
      for (int k = ptr[i]; k < end; ++k) val[k] = s.sum[idx[k]];
    }
  });
  return c;
}

//! One column of A x = b, preconditioned by the hierarchy: CG or right-preconditioned BiCGSTAB
//! (van der Vorst 1992), one iteration per step().
class AmgColumn {
 public:
  AmgColumn(const AmgHierarchy& amg, const RowMajorMatrix& a, const double* b, const double* x0,
            double threshold2, bool symmetric)
      : amg_(amg), a_(a), symmetric_(symmetric), threshold2_(threshold2), w_(amg.workspace()) {
    const auto n = static_cast<std::size_t>(a.rows());
    b_.assign(b, b + n);
    x_ = x0 ? std::vector<double>(x0, x0 + n) : std::vector<double>(n, 0.0);
    for (auto* v : {&r_, &z_, &p_, &q_, &rhat_, &s_, &t_, &y_}) v->assign(n, 0.0);
    restart();
  }

  void step() {
    if (done_) return;
    ++iterations_;
    if (symmetric_) {
      cg_step();
    } else {
      bicgstab_step();
    }
    if (!std::isfinite(rr_)) {
      done_ = true;
    } else if (rr_ <= threshold2_) {
      done_ = true;
    }
  }

  [[nodiscard]] bool done() const { return done_; }
  [[nodiscard]] int iterations() const { return iterations_; }
  [[nodiscard]] double residual2() const { return rr_; }
  [[nodiscard]] const std::vector<double>& x() const { return x_; }

 private:
  // r = b - A x, and the method's start from it.
  void restart() {
    multiply(a_, x_.data(), r_.data(), false);
    for (std::size_t i = 0; i < r_.size(); ++i) r_[i] = b_[i] - r_[i];
    rr_ = dot(r_, r_);
    done_ = !(rr_ > threshold2_);
    if (symmetric_) {
      amg_.apply(r_.data(), z_.data(), w_);
      p_ = z_;
      rz_ = dot(r_, z_);
    } else {
      rhat_ = r_;
      rho_ = alpha_ = omega_ = 1.0;
      std::fill(p_.begin(), p_.end(), 0.0);
      std::fill(q_.begin(), q_.end(), 0.0);  // v of BiCGSTAB
    }
  }

  void cg_step() {
    multiply(a_, p_.data(), q_.data(), false);
    const double pq = dot(p_, q_);
    if (!(pq > 0.0)) {  // p^T A p <= 0: A is not positive definite
      rr_ = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    const double alpha = rz_ / pq;
    for (std::size_t i = 0; i < x_.size(); ++i) {
      x_[i] += alpha * p_[i];
      r_[i] -= alpha * q_[i];
    }
    rr_ = dot(r_, r_);
    if (rr_ <= threshold2_) return;
    amg_.apply(r_.data(), z_.data(), w_);
    const double rz = dot(r_, z_);
    const double beta = rz / rz_;
    rz_ = rz;
    for (std::size_t i = 0; i < p_.size(); ++i) p_[i] = z_[i] + beta * p_[i];
  }

  void bicgstab_step() {
    double rho = dot(rhat_, r_);
    if (rho == 0.0 || omega_ == 0.0) {  // breakdown: start again from the current residual
      restart();
      if (done_) return;
      rho = dot(rhat_, r_);
    }
    const double beta = (rho / rho_) * (alpha_ / omega_);
    rho_ = rho;
    for (std::size_t i = 0; i < p_.size(); ++i) p_[i] = r_[i] + beta * (p_[i] - omega_ * q_[i]);
    amg_.apply(p_.data(), y_.data(), w_);
    multiply(a_, y_.data(), q_.data(), false);
    alpha_ = rho_ / dot(rhat_, q_);
    for (std::size_t i = 0; i < s_.size(); ++i) s_[i] = r_[i] - alpha_ * q_[i];
    const double ss = dot(s_, s_);
    if (ss <= threshold2_) {
      for (std::size_t i = 0; i < x_.size(); ++i) x_[i] += alpha_ * y_[i];
      r_ = s_;
      rr_ = ss;
      return;
    }
    amg_.apply(s_.data(), z_.data(), w_);
    multiply(a_, z_.data(), t_.data(), false);
    const double tt = dot(t_, t_);
    omega_ = tt > 0.0 ? dot(t_, s_) / tt : 0.0;
    for (std::size_t i = 0; i < x_.size(); ++i) {
      x_[i] += alpha_ * y_[i] + omega_ * z_[i];
      r_[i] = s_[i] - omega_ * t_[i];
    }
    rr_ = dot(r_, r_);
  }

  const AmgHierarchy& amg_;
  const RowMajorMatrix& a_;
  bool symmetric_;
  double threshold2_;
  AmgHierarchy::Workspace w_;
  std::vector<double> b_, x_, r_, z_, p_, q_, rhat_, s_, t_, y_;
  double rr_ = 0.0, rz_ = 0.0, rho_ = 1.0, alpha_ = 1.0, omega_ = 1.0;
  int iterations_ = 0;
  bool done_ = false;
};

//! \throw InputError naming the first row whose diagonal the smoother cannot divide by.
void check_diagonal(const RowMajorMatrix& rows, bool symmetric) {
  const CsrView v = view(rows);
  for (int i = 0; i < v.n; ++i) {
    double d = 0.0;
    for (int p = v.ptr[i]; p < v.ptr[i + 1]; ++p)
      if (v.idx[p] == i) d += v.val[p];
    if (d == 0.0 || (symmetric && d < 0.0)) {
      std::ostringstream msg;
      msg << "solve_linear: A(" << i << ", " << i << ") = " << d << "; amg "
          << (symmetric ? "needs a positive diagonal (A must be symmetric positive definite)"
                        : "divides by the diagonal, which must be non-zero")
          << "; use direct";
      throw InputError(msg.str());
    }
  }
}

}  // namespace

// Eigen 3.4's SparseMatrix has no move constructor or move assignment (std::move copies it), so
// the levels are built in place and matrices handed on by swap; the finest is A itself.
AmgHierarchy::AmgHierarchy(const RowMajorMatrix& A) : finest_(&A) {
  levels_.reserve(kMaxLevels);
  RowMajorMatrix coarser;  // the matrix of the level being coarsened, from level 1 on
  double total = 0.0;
  for (;;) {
    const RowMajorMatrix& a = levels_.empty() ? A : coarser;
    total += static_cast<double>(a.nonZeros());
    const auto n = static_cast<int>(a.rows());
    if (n <= kCoarsest || static_cast<int>(levels_.size()) + 1 >= kMaxLevels) break;
    std::vector<double> inv_diag = inverse_diagonal(a);
    int count = 0;
    std::vector<int> agg = aggregate(a, inv_diag, kStrength, count);
    if (count > kStall * n) agg = aggregate(a, inv_diag, 0.0, count);
    if (count > kStall * n) break;
    Level& level = levels_.emplace_back();
    RowMajorMatrix p = smoothed_prolongator(a, inv_diag, agg, count);
    level.p.swap(p);
    level.r = level.p.transpose();
    RowMajorMatrix coarse = product(level.r, product(a, level.p));
    if (levels_.size() > 1) level.a.swap(coarser);
    level.inv_diag = std::move(inv_diag);
    coarser.swap(coarse);
  }
  const RowMajorMatrix& a = levels_.empty() ? A : coarser;
  coarse_n_ = static_cast<int>(a.rows());
  if (coarse_n_ > kMaxDense)
    throw SolverError("amg: the coarsening stalled at " + std::to_string(coarse_n_) +
                      " unknowns; use --solver direct");
  coarse_.compute(Eigen::MatrixXd(a));
  complexity_ = total / static_cast<double>(std::max<Eigen::Index>(A.nonZeros(), 1));
}

const RowMajorMatrix& AmgHierarchy::matrix(int l) const {
  return l == 0 ? *finest_ : levels_[static_cast<std::size_t>(l)].a;
}

AmgHierarchy::Workspace AmgHierarchy::workspace() const {
  Workspace w;
  const std::size_t levels = levels_.size() + 1;
  w.x.resize(levels);
  w.b.resize(levels);
  w.r.resize(levels);
  for (std::size_t l = 0; l < levels; ++l) {
    const auto n = static_cast<std::size_t>(l < levels_.size() ? matrix(static_cast<int>(l)).rows()
                                                               : coarse_n_);
    if (l > 0) {
      w.x[l].assign(n, 0.0);
      w.b[l].assign(n, 0.0);
    }
    w.r[l].assign(n, 0.0);
  }
  return w;
}

void AmgHierarchy::apply(const double* r, double* z, Workspace& w) const {
  cycle(0, r, z, w);
}

// One V(1,1) cycle from x = 0.
void AmgHierarchy::cycle(int l, const double* b, double* x, Workspace& w) const {
  if (l == static_cast<int>(levels_.size())) {
    Eigen::Map<Eigen::VectorXd>(x, coarse_n_) =
        coarse_.solve(Eigen::Map<const Eigen::VectorXd>(b, coarse_n_));
    return;
  }
  const Level& level = levels_[l];
  const CsrView a = view(matrix(l));
  const double* inv = level.inv_diag.data();
  // Forward Gauss-Seidel from zero: x_j = 0 for the rows not yet visited, the diagonal included,
  // so only the entries left of the diagonal count (each row's columns are ascending).
  for (int i = 0; i < a.n; ++i) {
    double s = b[i];
    for (int p = a.ptr[i]; p < a.ptr[i + 1] && a.idx[p] < i; ++p) s -= a.val[p] * x[a.idx[p]];
    x[i] = s * inv[i];
  }
  double* res = w.r[l].data();
  multiply(matrix(l), x, res, false);
  for (int i = 0; i < a.n; ++i) res[i] = b[i] - res[i];
  double* bc = w.b[l + 1].data();
  double* xc = w.x[l + 1].data();
  multiply(level.r, res, bc, false);
  cycle(l + 1, bc, xc, w);
  multiply(level.p, xc, x, true);
  // Backward Gauss-Seidel.
  for (int i = a.n - 1; i >= 0; --i) {
    double s = b[i];
    for (int p = a.ptr[i]; p < a.ptr[i + 1]; ++p) s -= a.val[p] * x[a.idx[p]];
    x[i] += s * inv[i];
  }
}

LinearSolveResult solve_amg(const SparseMatrix& A, const RowMajorMatrix& rows,
                            const Eigen::MatrixXd& B, const SolverOptions& options,
                            const Eigen::MatrixXd* x0) {
  check_diagonal(rows, options.symmetric);
  LinearSolveResult result;
  result.stats.method = "amg";
  const auto t0 = std::chrono::steady_clock::now();
  const AmgHierarchy amg(rows);
  result.stats.seconds_factorize = seconds_since(t0);

  const auto t1 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(A.rows()), k = static_cast<int>(B.cols());
  const double bnorm = B.norm() > 0.0 ? B.norm() : 1.0;
  const std::vector<double> thresholds2 = residual_thresholds2(B, options.tolerance);
  // Each column's vectors are allocated (and first touched) by the thread that solves it.
  std::vector<std::optional<AmgColumn>> slots(static_cast<std::size_t>(k));
  auto start = [&](int c) {
    slots[c].emplace(amg, rows, B.col(c).data(), x0 ? x0->col(c).data() : nullptr,
                     thresholds2[static_cast<std::size_t>(c)], options.symmetric);
  };
  auto run = [&](AmgColumn& column) {
    while (!column.done() && column.iterations() < options.max_iterations) column.step();
  };
  const bool lockstep = options.record_trace || options.progress;
  tbb::parallel_for(0, k, [&](int c) {
    start(c);
    if (!lockstep) run(*slots[c]);
  });
  std::vector<std::reference_wrapper<AmgColumn>> columns;
  for (auto& slot : slots) columns.emplace_back(*slot);
  if (lockstep) {
    // Lockstep, one sample per iteration over all columns (thesis Fig. 1.19-1.23).
    double reference_error0 = 0.0;
    auto sample = [&](int it) {
      double sum = 0.0;
      for (const AmgColumn& column : columns) sum += column.residual2();
      const double residual = std::sqrt(sum) / bnorm;
      if (options.record_trace) {
        double error = std::numeric_limits<double>::quiet_NaN();
        if (options.reference) {
          double e = 0.0;
          for (int i = 0; i < n; ++i) {
            double d2 = 0.0;
            for (int c = 0; c < k; ++c) {
              const double d = columns[c].get().x()[i] - (*options.reference)(i, c);
              d2 += d * d;
            }
            e += std::sqrt(d2);
          }
          e /= n;
          if (result.stats.trace.empty()) reference_error0 = e;
          error = reference_error0 > 0.0 ? e / reference_error0 : 0.0;
        }
        result.stats.trace.push_back({it, residual, error});
      }
      if (options.progress) options.progress(it, residual);
    };
    sample(0);
    for (int it = 1; it <= options.max_iterations; ++it) {
      bool any = false;
      for (AmgColumn& column : columns)
        if (!column.done()) {
          column.step();
          any = true;
        }
      if (!any) break;
      sample(it);
    }
  }
  result.stats.seconds_solve = seconds_since(t1);

  result.x.resize(n, k);
  for (int c = 0; c < k; ++c) {
    result.x.col(c) = Eigen::Map<const Eigen::VectorXd>(columns[c].get().x().data(), n);
    result.stats.iterations = std::max(result.stats.iterations, columns[c].get().iterations());
  }
  check_iterative_solution(A, B, result.x, thresholds2, result.stats);
  return result;
}

}  // namespace mercator::numerics_detail
