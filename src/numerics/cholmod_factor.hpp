//! \file cholmod_factor.hpp
//! CHOLMOD's workspace and one factor (not public): SparseCholesky's factorizations and
//! SupernodalLu's symbolic analysis.
#pragma once

#include <mercator/error.hpp>
#include <mercator/numerics/linear_solver.hpp>

#include "numerics/solver_detail.hpp"

#include <cholmod.h>
#include <Eigen/Core>

#include <string>

//! CHOLMOD's cholmod_factorize_p from a private copy whose supernodal numeric factorization runs
//! its OpenMP regions serially on the calling thread (cmake/SerialCholmod.cmake): CHOLMOD forks
//! 4 threads per supernode for copies and scatters, which on two cores waited more than they
//! worked (534k-unknown lion-head Laplacian: 3.0-3.4 s with them, 1.95-2.2 s serial), and even
//! a serial region through libgomp costs a team set-up and a futex wake (33k unknowns, 3,791
//! supernodes: 0.14-0.16 s against 0.06-0.08 s). The process's OpenMP runtime is untouched.
extern "C" int mercator_serial_cholmod_factorize_p(cholmod_sparse* a, double beta[2], int* fset,
                                                   size_t fsize, cholmod_factor* l,
                                                   cholmod_common* common);

namespace mercator::numerics_detail {

//! CHOLMOD's workspace and one factor, released on every path.
struct CholmodFactor {
  cholmod_common common{};
  cholmod_factor* factor = nullptr;
  CholmodFactor() {
    cholmod_start(&common);
    common.print = 0;  // the library never prints
    common.supernodal = CHOLMOD_SUPERNODAL;
  }
  ~CholmodFactor() {
    if (factor) cholmod_free_factor(&factor, &common);
    cholmod_finish(&common);
  }
  CholmodFactor(const CholmodFactor&) = delete;
  CholmodFactor& operator=(const CholmodFactor&) = delete;

  //! Symbolic analysis of `a` in the order `perm` (AMD when null; CHOLMOD's postordering of the
  //! elimination tree unless keep_order).
  void analyze(cholmod_sparse& a, const int* perm, bool keep_order) {
    common.nmethods = 1;
    common.method[0].ordering = perm ? CHOLMOD_GIVEN : CHOLMOD_AMD;
    if (keep_order) common.method[0].ordering = CHOLMOD_NATURAL;
    common.postorder = keep_order ? 0 : 1;
    factor = cholmod_analyze_p(&a, const_cast<int*>(perm), nullptr, 0, &common);
    if (!factor || common.status < CHOLMOD_OK)
      throw SolverError("CHOLMOD could not analyze the " + std::to_string(a.nrow) +
                        "-row matrix (status " + std::to_string(common.status) +
                        ", out of memory?)");
  }

  //! Numeric factorization of a + beta I; false if that is not positive definite.
  bool factorize(cholmod_sparse& a, double beta) {
    if (factor->xtype == CHOLMOD_PATTERN && factor->is_super) allocate_values();
    double shift[2] = {beta, 0.0};
    const int ok = mercator_serial_cholmod_factorize_p(&a, shift, nullptr, 0, factor, &common);
    if (!ok || common.status < CHOLMOD_OK)
      throw SolverError("CHOLMOD factorization failed (status " + std::to_string(common.status) +
                        ", out of memory?)");
    return factor->minor == factor->n;
  }

  //! A supernodal L's values allocated by CHOLMOD (as its factorization would) and advised onto
  //! huge pages before the factorization first touches them: on the benchmark machines the page
  //! faults of filling L took ~40% of the numeric factorization; 2M pages take 512 times fewer.
  void allocate_values() {
    if (!cholmod_change_factor(CHOLMOD_REAL, true, true, true, true, factor, &common))
      throw SolverError("CHOLMOD could not allocate the factor of the " +
                        std::to_string(factor->n) + "-row matrix (status " +
                        std::to_string(common.status) + ", out of memory?)");
    advise_huge_pages(factor->x, factor->xsize * sizeof(double));
  }

  //! CHOLMOD's solve of `system` for the columns of rhs.
  [[nodiscard]] Eigen::MatrixXd solve(int system, const Eigen::MatrixXd& rhs) const {
    cholmod_dense b{};
    b.nrow = static_cast<size_t>(rhs.rows());
    b.ncol = static_cast<size_t>(rhs.cols());
    b.nzmax = b.nrow * b.ncol;
    b.d = b.nrow;
    b.x = const_cast<double*>(rhs.data());
    b.xtype = CHOLMOD_REAL;
    b.dtype = CHOLMOD_DOUBLE;
    auto* c = const_cast<cholmod_common*>(&common);
    cholmod_dense* x = cholmod_solve(system, factor, &b, c);
    if (!x) throw SolverError("CHOLMOD solve failed (status " + std::to_string(c->status) + ")");
    Eigen::MatrixXd out =
        Eigen::Map<const Eigen::MatrixXd>(static_cast<const double*>(x->x), rhs.rows(), rhs.cols());
    cholmod_free_dense(&x, c);
    return out;
  }
};

}  // namespace mercator::numerics_detail
