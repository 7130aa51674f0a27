// Iterative solvers of thesis 1.2.6: Jacobi, Gauss-Seidel, SOR (splittings, eq. 1.19), CG, PCG
// with the diagonal preconditioner (Prop. 1.4), BiCG and BiCGSTAB.
//
// All columns of B are iterated together on interleaved arrays (x[i * k + c]), so every sweep
// reads the matrix once for all of them; each column keeps its own scalars and stops on its own
// relative residual. Every buffer is allocated before the first iteration.
#include <mercator/error.hpp>

#include "numerics/solver_detail.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <sstream>

namespace mercator::numerics_detail {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMaxColumns = kMaxIterativeColumns;

//! Per-column accumulators on the stack: K of them, or kMaxColumns when K = 0 (the column
//! count is only known at run time).
template <int K>
struct Lanes {
  std::array<double, (K > 0 ? K : kMaxColumns)> v{};
  explicit Lanes(int /*k*/) {}
  double& operator[](int c) { return v[static_cast<size_t>(c)]; }
  double operator[](int c) const { return v[static_cast<size_t>(c)]; }
};

//! The system in the form the kernels read.
struct System {
  int n = 0;
  int k = 0;
  CsrView a;                       //!< A by rows
  CsrView at;                      //!< A^T by rows (A's columns)
  std::vector<double> b;           //!< interleaved n x k
  std::vector<double> inv_diag;    //!< 1 / a_ii (methods that need it)
  std::vector<int> diag_pos;       //!< index of a_ii in a.val (SOR)
  std::vector<double> threshold2;  //!< per column: (tolerance * scale_c)^2
  double bnorm = 1.0;              //!< ||B||_F, or 1 when B = 0
};

std::vector<double> interleave(const Eigen::MatrixXd& M) {
  const auto n = static_cast<size_t>(M.rows());
  const auto k = static_cast<size_t>(M.cols());
  std::vector<double> out(n * k);
  for (size_t c = 0; c < k; ++c)
    for (size_t i = 0; i < n; ++i)
      out[i * k + c] = M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(c));
  return out;
}

Eigen::MatrixXd deinterleave(const double* x, int n, int k) {
  Eigen::MatrixXd out(n, k);
  for (int c = 0; c < k; ++c)
    for (int i = 0; i < n; ++i) out(i, c) = x[static_cast<size_t>(i) * k + c];
  return out;
}

//! Trace samples and progress calls (thesis Fig. 1.19-1.23).
class Monitor {
 public:
  Monitor(const SolverOptions& options, const System& sys, std::vector<ConvergenceSample>& trace)
      : options_(options), sys_(sys), trace_(trace) {
    if (options_.record_trace) {
      trace_.reserve(static_cast<size_t>(std::min(options_.max_iterations, 1 << 16)) + 1);
      if (options_.reference) reference_ = interleave(*options_.reference);
    }
  }

  //! Records iteration `it` with squared residual norms `res2` (per column) of iterate `x`.
  void sample(int it, const double* res2, const double* x) {
    if (!options_.record_trace && !options_.progress) return;
    double sum = 0.0;
    for (int c = 0; c < sys_.k; ++c) sum += res2[c];
    const double residual = std::sqrt(sum) / sys_.bnorm;
    if (options_.record_trace) {
      double error = kNaN;
      if (!reference_.empty()) {
        const double e = mean_row_distance(x);
        if (trace_.empty()) e0_ = e;
        error = e0_ > 0.0 ? e / e0_ : 0.0;
      }
      trace_.push_back({it, residual, error});
    }
    if (options_.progress) options_.progress(it, residual);
  }

 private:
  //! e(k): mean over rows of the Euclidean distance to the reference (text after Fig. 1.19).
  double mean_row_distance(const double* x) const {
    const int k = sys_.k;
    double sum = 0.0;
    for (int i = 0; i < sys_.n; ++i) {
      double d2 = 0.0;
      for (int c = 0; c < k; ++c) {
        const double d =
            x[static_cast<size_t>(i) * k + c] - reference_[static_cast<size_t>(i) * k + c];
        d2 += d * d;
      }
      sum += std::sqrt(d2);
    }
    return sum / sys_.n;
  }

  const SolverOptions& options_;
  const System& sys_;
  std::vector<ConvergenceSample>& trace_;
  std::vector<double> reference_;
  double e0_ = 0.0;
};

//! What a method hands back.
struct Outcome {
  int iterations = 0;
};

bool all_below(const double* res2, const std::vector<double>& thr2) {
  for (size_t c = 0; c < thr2.size(); ++c)
    if (!(res2[c] <= thr2[c])) return false;
  return true;
}

bool all_finite(const double* v, int k) {
  for (int c = 0; c < k; ++c)
    if (!std::isfinite(v[c])) return false;
  return true;
}

// ------------------------------------------------------------------ shared kernels

//! y = A x; optionally dot[c] = sum_i w_i y_i (w may be null).
template <int K>
void matvec(const CsrView& a, int k_rt, const double* x, double* y, const double* w, double* dot) {
  const int k = K > 0 ? K : k_rt;
  Lanes<K> acc(k);
  Lanes<K> d(k);
  for (int c = 0; c < k; ++c) d[c] = 0.0;
  for (int i = 0; i < a.n; ++i) {
    for (int c = 0; c < k; ++c) acc[c] = 0.0;
    for (int p = a.ptr[i]; p < a.ptr[i + 1]; ++p) {
      const double v = a.val[p];
      const double* xj = x + static_cast<size_t>(a.idx[p]) * k;
      for (int c = 0; c < k; ++c) acc[c] += v * xj[c];
    }
    double* yi = y + static_cast<size_t>(i) * k;
    for (int c = 0; c < k; ++c) yi[c] = acc[c];
    if (w) {
      const double* wi = w + static_cast<size_t>(i) * k;
      for (int c = 0; c < k; ++c) d[c] += wi[c] * acc[c];
    }
  }
  if (dot)
    for (int c = 0; c < k; ++c) dot[c] = d[c];
}

//! r = b - A x and rr[c] = ||r_c||^2.
template <int K>
void residual(const System& s, const double* x, double* r, double* rr) {
  const int k = K > 0 ? K : s.k;
  Lanes<K> acc(k);
  Lanes<K> sum(k);
  for (int c = 0; c < k; ++c) sum[c] = 0.0;
  const CsrView& a = s.a;
  for (int i = 0; i < a.n; ++i) {
    const double* bi = s.b.data() + static_cast<size_t>(i) * k;
    for (int c = 0; c < k; ++c) acc[c] = bi[c];
    for (int p = a.ptr[i]; p < a.ptr[i + 1]; ++p) {
      const double v = a.val[p];
      const double* xj = x + static_cast<size_t>(a.idx[p]) * k;
      for (int c = 0; c < k; ++c) acc[c] -= v * xj[c];
    }
    double* ri = r + static_cast<size_t>(i) * k;
    for (int c = 0; c < k; ++c) {
      ri[c] = acc[c];
      sum[c] += acc[c] * acc[c];
    }
  }
  for (int c = 0; c < k; ++c) rr[c] = sum[c];
}

// ------------------------------------------------------------------ splittings (eq. 1.19)

//! One Jacobi sweep x_new = x_old + D^{-1} (b - A x_old); res2 = ||b - A x_old||^2 per column.
template <int K>
void jacobi_sweep(const System& s, const double* xo, double* xn, double* res2) {
  const int k = K > 0 ? K : s.k;
  const CsrView& a = s.a;
  Lanes<K> acc(k);
  Lanes<K> sum(k);
  for (int c = 0; c < k; ++c) sum[c] = 0.0;
  for (int i = 0; i < a.n; ++i) {
    const size_t ik = static_cast<size_t>(i) * k;
    for (int c = 0; c < k; ++c) acc[c] = s.b[ik + c];
    for (int p = a.ptr[i]; p < a.ptr[i + 1]; ++p) {
      const double v = a.val[p];
      const double* xj = xo + static_cast<size_t>(a.idx[p]) * k;
      for (int c = 0; c < k; ++c) acc[c] -= v * xj[c];
    }
    const double dinv = s.inv_diag[static_cast<size_t>(i)];
    for (int c = 0; c < k; ++c) {
      sum[c] += acc[c] * acc[c];
      xn[ik + c] = xo[ik + c] + dinv * acc[c];
    }
  }
  for (int c = 0; c < k; ++c) res2[c] = sum[c];
}

//! One forward SOR sweep, M = D + omega L (GS for omega = 1), writing x_new from x_old. The
//! residual of x_old comes out of the same pass: row i reads x_new and x_old left of the
//! diagonal (the residual uses the old values, the update the new ones).
template <int K>
void sor_sweep(const System& s, double omega, const double* xo, double* xn, double* res2) {
  const int k = K > 0 ? K : s.k;
  const CsrView& a = s.a;
  Lanes<K> lo_old(k), lo_new(k), up(k), sum(k);
  for (int c = 0; c < k; ++c) sum[c] = 0.0;
  for (int i = 0; i < a.n; ++i) {
    const size_t ik = static_cast<size_t>(i) * k;
    for (int c = 0; c < k; ++c) lo_old[c] = lo_new[c] = up[c] = 0.0;
    const int d = s.diag_pos[static_cast<size_t>(i)];
    for (int p = a.ptr[i]; p < d; ++p) {
      const double v = a.val[p];
      const size_t jk = static_cast<size_t>(a.idx[p]) * k;
      for (int c = 0; c < k; ++c) {
        lo_old[c] += v * xo[jk + c];
        lo_new[c] += v * xn[jk + c];
      }
    }
    for (int p = d + 1; p < a.ptr[i + 1]; ++p) {
      const double v = a.val[p];
      const double* xj = xo + static_cast<size_t>(a.idx[p]) * k;
      for (int c = 0; c < k; ++c) up[c] += v * xj[c];
    }
    const double aii = a.val[d];
    const double step = omega * s.inv_diag[static_cast<size_t>(i)];
    for (int c = 0; c < k; ++c) {
      const double xi = xo[ik + c];
      const double base = s.b[ik + c] - aii * xi - up[c];
      const double r = base - lo_old[c];
      sum[c] += r * r;
      xn[ik + c] = xi + step * (base - lo_new[c]);
    }
  }
  for (int c = 0; c < k; ++c) res2[c] = sum[c];
}

//! Runs sweeps until every column's residual is small. Sweep s yields x(s) and the exact
//! residual of x(s-1), so the answer is x(s-1) and one sweep is spent past the last iterate.
template <int K>
Outcome run_stationary(const System& s, const SolverOptions& options, Monitor& monitor,
                       std::vector<double>& x) {
  const int k = s.k;
  std::vector<double> other(x.size());
  std::vector<double> res2(static_cast<size_t>(k));
  double* xo = x.data();
  double* xn = other.data();
  const double omega = options.kind == SolverKind::sor ? options.omega : 1.0;
  Outcome out;
  for (int sweep = 1;; ++sweep) {
    if (options.kind == SolverKind::jacobi)
      jacobi_sweep<K>(s, xo, xn, res2.data());
    else
      sor_sweep<K>(s, omega, xo, xn, res2.data());
    const int it = sweep - 1;
    monitor.sample(it, res2.data(), xo);
    if (all_below(res2.data(), s.threshold2) || !all_finite(res2.data(), k) ||
        it >= options.max_iterations) {
      out.iterations = it;
      break;
    }
    std::swap(xo, xn);
  }
  if (xo != x.data()) x.swap(other);
  return out;
}

// ------------------------------------------------------------------ Krylov methods

//! Copies column c of interleaved `from` into `to`.
void copy_column(const double* from, double* to, int n, int k, int c) {
  for (int i = 0; i < n; ++i)
    to[static_cast<size_t>(i) * k + c] = from[static_cast<size_t>(i) * k + c];
}

//! At most this many restarts from the true residual when the recursive one drifted (and as
//! many breakdown restarts per column).
constexpr int kMaxResumes = 8;

//! Buffers a Krylov method lends its driver: the residual r (interleaved n x k) with the squared
//! column norms rr, and scratch of the same shapes for the true residual.
struct KrylovBuffers {
  double* r = nullptr;
  double* rr = nullptr;
  double* r_true = nullptr;
  double* rt2 = nullptr;
};

//! Column bookkeeping shared by CG, PCG, BiCG and BiCGSTAB. `restart(c)` rebuilds column c's
//! search directions from r and rr; `step(active, failed)` runs one iteration, updating x, r and
//! rr of the active columns (it may deactivate a column and mark it failed); `broke_down(c)`
//! says whether column c must restart from its current residual after that step. Each column
//! stops on its own recursive residual; once all have, the columns whose true residual is still
//! too large go on from it.
template <int K, class Restart, class Step, class BrokeDown>
Outcome run_krylov(const System& s, const SolverOptions& options, Monitor& monitor,
                   std::vector<double>& x, const KrylovBuffers& buf, Restart&& restart, Step&& step,
                   BrokeDown&& broke_down) {
  const int k = K > 0 ? K : s.k;
  const auto kk = static_cast<size_t>(k);
  std::vector<char> active(kk), failed(kk, 0);
  std::vector<int> breakdowns(kk, 0);

  residual<K>(s, x.data(), buf.r, buf.rr);
  for (int c = 0; c < k; ++c) restart(c);
  monitor.sample(0, buf.rr, x.data());
  for (size_t c = 0; c < kk; ++c) active[c] = buf.rr[c] > s.threshold2[c];

  Outcome out;
  int resumes = 0;
  for (;;) {
    bool any = false;
    for (size_t c = 0; c < kk; ++c) any = any || active[c];
    if (!any) {
      if (resumes++ >= kMaxResumes) break;
      residual<K>(s, x.data(), buf.r_true, buf.rt2);
      for (int c = 0; c < k; ++c) {
        const auto cc = static_cast<size_t>(c);
        if (failed[cc] || !std::isfinite(buf.rt2[cc]) || !(buf.rt2[cc] > s.threshold2[cc]))
          continue;
        copy_column(buf.r_true, buf.r, s.n, k, c);
        buf.rr[cc] = buf.rt2[cc];
        restart(c);
        active[cc] = 1;
        any = true;
      }
      if (!any) break;
    }
    if (out.iterations >= options.max_iterations) break;
    ++out.iterations;

    step(active.data(), failed.data());
    monitor.sample(out.iterations, buf.rr, x.data());
    for (int c = 0; c < k; ++c) {
      const auto cc = static_cast<size_t>(c);
      if (!active[cc]) continue;
      if (!std::isfinite(buf.rr[cc])) {
        active[cc] = 0;
        failed[cc] = 1;
      } else if (buf.rr[cc] <= s.threshold2[cc]) {
        active[cc] = 0;
      } else if (broke_down(c)) {
        if (++breakdowns[cc] > kMaxResumes) {
          active[cc] = 0;
          failed[cc] = 1;
        } else {
          restart(c);
        }
      }
    }
  }
  return out;
}

//! Conjugate gradients; with kPrecond, M = diag(A) (thesis Prop. 1.4).
template <int K, bool kPrecond>
Outcome run_cg(const System& s, const SolverOptions& options, Monitor& monitor,
               std::vector<double>& x) {
  const int n = s.n;
  const int k = K > 0 ? K : s.k;
  const size_t nk = static_cast<size_t>(n) * k;
  std::vector<double> r(nk), z(kPrecond ? nk : 0), p(nk), q(nk);
  std::vector<double> rr(static_cast<size_t>(k)), rz(static_cast<size_t>(k)),
      pq(static_cast<size_t>(k)), alpha(static_cast<size_t>(k)), beta(static_cast<size_t>(k));
  const double* dinv = s.inv_diag.data();
  double* zp = kPrecond ? z.data() : r.data();

  // z = M^{-1} r, p = z, rz = r.z for column c.
  auto restart = [&](int c) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const size_t ic = static_cast<size_t>(i) * k + c;
      if constexpr (kPrecond) z[ic] = dinv[i] * r[ic];
      p[ic] = zp[ic];
      sum += r[ic] * zp[ic];
    }
    rz[static_cast<size_t>(c)] = sum;
  };

  auto step = [&](char* active, char* failed) {
    matvec<K>(s.a, k, p.data(), q.data(), p.data(), pq.data());
    for (int c = 0; c < k; ++c) {
      const auto cc = static_cast<size_t>(c);
      alpha[cc] = 0.0;
      if (!active[cc]) continue;
      if (!(pq[cc] > 0.0) || !std::isfinite(pq[cc])) {  // p^T A p <= 0: A is not SPD
        active[cc] = 0;
        failed[cc] = 1;
        continue;
      }
      alpha[cc] = rz[cc] / pq[cc];
    }
    Lanes<K> a(k), sum_rr(k), sum_rz(k);
    for (int c = 0; c < k; ++c) {
      a[c] = alpha[static_cast<size_t>(c)];
      sum_rr[c] = sum_rz[c] = 0.0;
    }
    for (int i = 0; i < n; ++i) {
      const size_t ik = static_cast<size_t>(i) * k;
      for (int c = 0; c < k; ++c) {
        x[ik + c] += a[c] * p[ik + c];
        const double ri = r[ik + c] - a[c] * q[ik + c];
        r[ik + c] = ri;
        sum_rr[c] += ri * ri;
        if constexpr (kPrecond) {
          const double zi = dinv[i] * ri;
          z[ik + c] = zi;
          sum_rz[c] += ri * zi;
        }
      }
    }
    Lanes<K> b(k);
    for (int c = 0; c < k; ++c) {
      const auto cc = static_cast<size_t>(c);
      const double rz_new = kPrecond ? sum_rz[c] : sum_rr[c];
      rr[cc] = sum_rr[c];
      b[c] = active[cc] && rz[cc] != 0.0 ? rz_new / rz[cc] : 0.0;
      rz[cc] = rz_new;
    }
    for (size_t i = 0; i < static_cast<size_t>(n); ++i) {
      const size_t ik = i * k;
      for (int c = 0; c < k; ++c) p[ik + c] = zp[ik + c] + b[c] * p[ik + c];
    }
  };

  return run_krylov<K>(s, options, monitor, x, {r.data(), rr.data(), q.data(), pq.data()}, restart,
                       step, [](int) { return false; });
}

//! Biconjugate gradients (thesis 1.2.6, [132]) with the diagonal preconditioner M = diag(A)
//! (the identity on the unit-diagonal convex-combination matrices of eq. 1.15).
template <int K>
Outcome run_bicg(const System& s, const SolverOptions& options, Monitor& monitor,
                 std::vector<double>& x) {
  const int n = s.n;
  const int k = K > 0 ? K : s.k;
  const size_t nk = static_cast<size_t>(n) * k;
  std::vector<double> r(nk), rt(nk), z(nk), zt(nk), p(nk), pt(nk), q(nk), qt(nk);
  const auto kk = static_cast<size_t>(k);
  std::vector<double> rr(kk), rho(kk), pq(kk), alpha(kk);
  Lanes<K> b(k);
  const double* dinv = s.inv_diag.data();

  // Shadow residual reset to r: rt = r, z = zt = M^{-1} r, p = z, pt = zt, rho = z.rt.
  auto restart = [&](int c) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const size_t ic = static_cast<size_t>(i) * k + c;
      rt[ic] = r[ic];
      z[ic] = zt[ic] = p[ic] = pt[ic] = dinv[i] * r[ic];
      sum += z[ic] * rt[ic];
    }
    rho[static_cast<size_t>(c)] = sum;
  };

  auto step = [&](const char* active, char* /*failed*/) {
    matvec<K>(s.a, k, p.data(), q.data(), pt.data(), pq.data());
    matvec<K>(s.at, k, pt.data(), qt.data(), nullptr, nullptr);
    for (int c = 0; c < k; ++c) {
      const auto cc = static_cast<size_t>(c);
      alpha[cc] = 0.0;
      if (!active[cc]) continue;
      const double a = rho[cc] / pq[cc];
      if (pq[cc] == 0.0 || !std::isfinite(a)) {  // breakdown: restart after this step
        alpha[cc] = kNaN;
        continue;
      }
      alpha[cc] = a;
    }
    Lanes<K> a(k), sum_rr(k), sum_rho(k);
    for (int c = 0; c < k; ++c) {
      a[c] = std::isnan(alpha[static_cast<size_t>(c)]) ? 0.0 : alpha[static_cast<size_t>(c)];
      sum_rr[c] = sum_rho[c] = 0.0;
    }
    for (int i = 0; i < n; ++i) {
      const size_t ik = static_cast<size_t>(i) * k;
      for (int c = 0; c < k; ++c) {
        x[ik + c] += a[c] * p[ik + c];
        const double ri = r[ik + c] - a[c] * q[ik + c];
        const double rti = rt[ik + c] - a[c] * qt[ik + c];
        r[ik + c] = ri;
        rt[ik + c] = rti;
        const double zi = dinv[i] * ri;
        const double zti = dinv[i] * rti;
        z[ik + c] = zi;
        zt[ik + c] = zti;
        sum_rr[c] += ri * ri;
        sum_rho[c] += zi * rti;
      }
    }
    for (int c = 0; c < k; ++c) {
      const auto cc = static_cast<size_t>(c);
      rr[cc] = sum_rr[c];
      b[c] = active[cc] && rho[cc] != 0.0 ? sum_rho[c] / rho[cc] : 0.0;
      rho[cc] = sum_rho[c];
    }
    for (size_t i = 0; i < static_cast<size_t>(n); ++i) {
      const size_t ik = i * k;
      for (int c = 0; c < k; ++c) {
        p[ik + c] = z[ik + c] + b[c] * p[ik + c];
        pt[ik + c] = zt[ik + c] + b[c] * pt[ik + c];
      }
    }
  };

  // (near) breakdown of the two-sided Lanczos process: restart from the current residual
  auto broke_down = [&](int c) {
    const auto cc = static_cast<size_t>(c);
    return std::isnan(alpha[cc]) || rho[cc] == 0.0 || !std::isfinite(b[c]);
  };

  return run_krylov<K>(s, options, monitor, x, {r.data(), rr.data(), q.data(), pq.data()}, restart,
                       step, broke_down);
}

//! BiCGSTAB (van der Vorst), right-preconditioned with M = diag(A).
template <int K>
Outcome run_bicgstab(const System& s, const SolverOptions& options, Monitor& monitor,
                     std::vector<double>& x) {
  const int n = s.n;
  const int k = K > 0 ? K : s.k;
  const size_t nk = static_cast<size_t>(n) * k;
  std::vector<double> r(nk), rh(nk), p(nk, 0.0), v(nk, 0.0), ph(nk), sh(nk), t(nk);
  const auto kk = static_cast<size_t>(k);
  std::vector<double> rr(kk), rho(kk), rho_prev(kk, 1.0), alpha(kk, 1.0), omega(kk, 1.0), tmp(kk),
      tmp2(kk), ss(kk);
  std::vector<char> fresh(kk, 1);
  const double* dinv = s.inv_diag.data();

  // rh = r, rho = r.r, and the next iteration starts with p = r.
  auto restart = [&](int c) {
    for (int i = 0; i < n; ++i) {
      const size_t ic = static_cast<size_t>(i) * k + c;
      rh[ic] = r[ic];
    }
    rho[static_cast<size_t>(c)] = rr[static_cast<size_t>(c)];
    fresh[static_cast<size_t>(c)] = 1;
  };

  auto step = [&](const char* active, char* /*failed*/) {
    // p = r + beta (p - omega v), ph = M^{-1} p
    Lanes<K> beta(k), om(k);
    for (int c = 0; c < k; ++c) {
      const auto cc = static_cast<size_t>(c);
      if (!active[cc] || fresh[cc]) {
        beta[c] = 0.0;
        om[c] = 0.0;
      } else {
        beta[c] = (rho[cc] / rho_prev[cc]) * (alpha[cc] / omega[cc]);
        om[c] = omega[cc];
      }
      fresh[cc] = 0;
    }
    for (int i = 0; i < n; ++i) {
      const size_t ik = static_cast<size_t>(i) * k;
      for (int c = 0; c < k; ++c) {
        const double pi = r[ik + c] + beta[c] * (p[ik + c] - om[c] * v[ik + c]);
        p[ik + c] = pi;
        ph[ik + c] = dinv[i] * pi;
      }
    }
    matvec<K>(s.a, k, ph.data(), v.data(), rh.data(), tmp.data());  // v = A ph, tmp = rh.v
    // s = r - alpha v (in r), sh = M^{-1} s
    Lanes<K> a(k), sum_ss(k);
    for (int c = 0; c < k; ++c) {
      const auto cc = static_cast<size_t>(c);
      alpha[cc] = active[cc] ? rho[cc] / tmp[cc] : 0.0;
      if (active[cc] && !std::isfinite(alpha[cc])) alpha[cc] = 0.0;  // breakdown, handled below
      a[c] = alpha[cc];
      sum_ss[c] = 0.0;
    }
    for (int i = 0; i < n; ++i) {
      const size_t ik = static_cast<size_t>(i) * k;
      for (int c = 0; c < k; ++c) {
        const double si = r[ik + c] - a[c] * v[ik + c];
        r[ik + c] = si;
        sh[ik + c] = dinv[i] * si;
        sum_ss[c] += si * si;
      }
    }
    for (int c = 0; c < k; ++c) ss[static_cast<size_t>(c)] = sum_ss[c];
    matvec<K>(s.a, k, sh.data(), t.data(), r.data(), tmp.data());  // t = A sh, tmp = t.s
    // omega = t.s / t.t
    Lanes<K> tt(k);
    for (int c = 0; c < k; ++c) tt[c] = 0.0;
    for (size_t i = 0; i < nk; i += static_cast<size_t>(k))
      for (int c = 0; c < k; ++c) tt[c] += t[i + c] * t[i + c];
    for (int c = 0; c < k; ++c) {
      const auto cc = static_cast<size_t>(c);
      double w = 0.0;
      // s small already: x += alpha ph is the answer of this column
      if (active[cc] && ss[cc] > s.threshold2[cc] && tt[c] > 0.0) w = tmp[cc] / tt[c];
      if (!std::isfinite(w)) w = 0.0;
      omega[cc] = w;
      om[c] = w;
    }
    // x += alpha ph + omega sh, r = s - omega t, rho_next = rh.r
    Lanes<K> sum_rr(k), sum_rho(k);
    for (int c = 0; c < k; ++c) sum_rr[c] = sum_rho[c] = 0.0;
    for (int i = 0; i < n; ++i) {
      const size_t ik = static_cast<size_t>(i) * k;
      for (int c = 0; c < k; ++c) {
        x[ik + c] += a[c] * ph[ik + c] + om[c] * sh[ik + c];
        const double ri = r[ik + c] - om[c] * t[ik + c];
        r[ik + c] = ri;
        sum_rr[c] += ri * ri;
        sum_rho[c] += rh[ik + c] * ri;
      }
    }
    for (int c = 0; c < k; ++c) {
      const auto cc = static_cast<size_t>(c);
      rr[cc] = sum_rr[c];
      if (active[cc]) {
        rho_prev[cc] = rho[cc];
        rho[cc] = sum_rho[c];
      }
    }
  };

  // breakdown (rh.v = 0, rh.r = 0) or stagnation (t.s = 0): restart with rh = r
  auto broke_down = [&](int c) {
    const auto cc = static_cast<size_t>(c);
    return alpha[cc] == 0.0 || omega[cc] == 0.0 || rho[cc] == 0.0;
  };

  return run_krylov<K>(s, options, monitor, x, {r.data(), rr.data(), t.data(), tmp.data()}, restart,
                       step, broke_down);
}

template <int K>
Outcome run_method(const System& s, const SolverOptions& options, Monitor& monitor,
                   std::vector<double>& x) {
  switch (options.kind) {
    case SolverKind::jacobi:
    case SolverKind::gauss_seidel:
    case SolverKind::sor:
      return run_stationary<K>(s, options, monitor, x);
    case SolverKind::cg:
      return run_cg<K, false>(s, options, monitor, x);
    case SolverKind::pcg:
      return run_cg<K, true>(s, options, monitor, x);
    case SolverKind::bicg:
      return run_bicg<K>(s, options, monitor, x);
    case SolverKind::bicgstab:
      return run_bicgstab<K>(s, options, monitor, x);
    case SolverKind::direct:
    case SolverKind::amg:
      break;
  }
  throw InputError("solve_iterative: not an iterative solver");
}

const char* method_title(SolverKind kind) {
  switch (kind) {
    case SolverKind::jacobi:
      return "Jacobi";
    case SolverKind::gauss_seidel:
      return "Gauss-Seidel";
    case SolverKind::sor:
      return "SOR";
    case SolverKind::pcg:
      return "PCG";
    default:
      return "this solver";
  }
}

}  // namespace

LinearSolveResult solve_iterative(const SparseMatrix& A, const RowMajorMatrix& rows,
                                  const Eigen::MatrixXd& B, const SolverOptions& options,
                                  const Eigen::MatrixXd* x0) {
  if (B.cols() > kMaxColumns)
    throw InputError("solve_linear: " + std::to_string(B.cols()) + " right-hand sides; the " +
                     "iterative solvers take at most " + std::to_string(kMaxColumns) +
                     " at once (use direct, or split B)");
  System s;
  s.n = static_cast<int>(A.rows());
  s.k = static_cast<int>(B.cols());
  s.a = {s.n, rows.outerIndexPtr(), rows.innerIndexPtr(), rows.valuePtr()};
  s.at = {s.n, A.outerIndexPtr(), A.innerIndexPtr(), A.valuePtr()};
  s.b = interleave(B);

  // Diagonal: position (rows are sorted) and inverse.
  const SolverKind kind = options.kind;
  const bool needs_diag = kind == SolverKind::jacobi || kind == SolverKind::gauss_seidel ||
                          kind == SolverKind::sor || kind == SolverKind::pcg;
  const bool uses_diag = needs_diag || kind == SolverKind::bicg || kind == SolverKind::bicgstab;
  if (uses_diag) {
    s.inv_diag.assign(static_cast<size_t>(s.n), 1.0);
    s.diag_pos.assign(static_cast<size_t>(s.n), -1);
    for (int i = 0; i < s.n; ++i) {
      for (int p = s.a.ptr[i]; p < s.a.ptr[i + 1]; ++p)
        if (s.a.idx[p] == i) s.diag_pos[static_cast<size_t>(i)] = p;
      const int d = s.diag_pos[static_cast<size_t>(i)];
      const double aii = d >= 0 ? s.a.val[d] : 0.0;
      if (needs_diag && (aii == 0.0 || (kind == SolverKind::pcg && aii < 0.0))) {
        std::ostringstream msg;
        msg << "solve_linear: A(" << i << ", " << i << ") = " << aii << "; " << method_title(kind)
            << (kind == SolverKind::pcg ? " needs a positive diagonal (A must be symmetric "
                                          "positive definite)"
                                        : " divides by the diagonal, which must be non-zero")
            << "; use direct or bicgstab";
        throw InputError(msg.str());
      }
      if (aii != 0.0) s.inv_diag[static_cast<size_t>(i)] = 1.0 / aii;
    }
  }

  // Stopping thresholds per column: relative to ||b_c|| (to ||B||_F for a zero column).
  const double bnorm = B.norm();
  s.bnorm = bnorm > 0.0 ? bnorm : 1.0;
  s.threshold2 = residual_thresholds2(B, options.tolerance);

  LinearSolveResult result;
  result.stats.method = to_string(kind);
  std::vector<double> x = x0 ? interleave(*x0) : std::vector<double>(s.b.size(), 0.0);
  Monitor monitor(options, s, result.stats.trace);

  const auto t0 = std::chrono::steady_clock::now();
  Outcome out;
  switch (s.k) {
    case 1:
      out = run_method<1>(s, options, monitor, x);
      break;
    case 2:
      out = run_method<2>(s, options, monitor, x);
      break;
    case 3:
      out = run_method<3>(s, options, monitor, x);
      break;
    case 4:
      out = run_method<4>(s, options, monitor, x);
      break;
    default:
      out = run_method<0>(s, options, monitor, x);
      break;
  }
  result.stats.seconds_solve = seconds_since(t0);
  result.stats.iterations = out.iterations;
  result.x = deinterleave(x.data(), s.n, s.k);

  // Final check on the true residual (Krylov recursions drift from it).
  check_iterative_solution(A, B, result.x, s.threshold2, result.stats);
  return result;
}

}  // namespace mercator::numerics_detail
