//! \file sparse_lu.hpp
//! Supernodal multifrontal LU without pivoting for structurally symmetric, diagonally dominant
//! matrices (the convex-combination systems of thesis eq. 1.15). Not public: solve_direct uses
//! it and falls back to UMFPACK when a pivot is too small.
#pragma once

#include <mercator/numerics/linear_solver.hpp>

#include <Eigen/Core>

#include <atomic>
#include <memory>
#include <optional>
#include <vector>

namespace mercator::numerics_detail {

//! A = L U in the order `perm` (L unit lower, U upper), the supernodes and their rows from
//! CHOLMOD's symbolic analysis of A's (symmetric) pattern, each supernode's frontal matrix
//! factored by blocked BLAS-3 elimination and its Schur complement added to its parent's
//! (multifrontal). Independent subtrees of the elimination tree run on separate threads.
//!
//! Without pivoting the elimination is stable when every row of A is diagonally dominant
//! (|a_ii| >= sum_j |a_ij|, strictly somewhere in each component): Schur complements keep that
//! property and the growth factor is at most 2 (Wilkinson). The systems of convex-combination
//! maps are such matrices: row i is v_i minus a convex combination of its interior neighbours
//! (the boundary ones are on the right-hand side, eq. 1.4), strictly dominant next to the
//! boundary.
//! mirror[p] = the index in A of the transpose of entry p, found by binary search in its row's
//! column (A compressed, columns sorted); nullopt when some entry's transpose is not stored (the
//! pattern is not symmetric), *missing then the index of the first such entry.
[[nodiscard]] std::optional<std::vector<int>> mirror_positions(const SparseMatrix& A,
                                                               int* missing = nullptr);

class SupernodalLu {
 public:
  //! Symbolic analysis of A's pattern in the order perm (perm[k] = the unknown eliminated k-th;
  //! empty: CHOLMOD's AMD). `mirror` is mirror_positions(A) when the caller has it (empty: found
  //! here).
  //! \throw InputError if A is not square or its pattern is not symmetric.
  //! \throw SolverError if CHOLMOD cannot analyze it (out of memory).
  SupernodalLu(const SparseMatrix& A, const std::vector<int>& perm, std::vector<int> mirror = {});
  ~SupernodalLu();
  SupernodalLu(const SupernodalLu&) = delete;
  SupernodalLu& operator=(const SupernodalLu&) = delete;

  //! Numeric factorization of A (the pattern of the constructor). Returns false, and keeps no
  //! factor, when a pivot is not finite or below 1e-13 of its row's largest entry in A (the
  //! caller then needs a pivoting LU).
  [[nodiscard]] bool factorize(const SparseMatrix& A);

  //! X = A^-1 B with the last successful factorization.
  //! \throw std::logic_error without one, or if B.rows() != n.
  [[nodiscard]] Eigen::MatrixXd solve(const Eigen::MatrixXd& B) const;

  //! Floating-point operations of one numeric factorization (frontal eliminations and updates).
  [[nodiscard]] double flops() const { return flops_; }
  //! Entries of L plus those of U, including the supernodes' explicit zeros.
  [[nodiscard]] double factor_entries() const;

 private:
  struct Supernode {
    int first_column = 0;  //!< in the permuted order
    int columns = 0;
    int row_start = 0;  //!< into rows_: rows[row_start .. row_start + rows) are its rows
    int rows = 0;       //!< the first `columns` of them are its own columns
    //! Offset of its blocks in factor_, each column-major: L11 and U11 in one columns x columns
    //! block (L's unit diagonal implied), L21 (update_rows x columns), U12 (columns x
    //! update_rows).
    long long panel = 0;
    int parent = -1;
    int update_rows = 0;       //!< rows - columns: the size of its Schur complement
    int first_descendant = 0;  //!< its subtree is supernodes first_descendant .. itself
    double subtree_flops = 0.0;
  };

  struct Scratch;
  struct ScratchPool;
  //! perm_, inverse_, rows_ and the supernodes' columns, rows and blocks, from CHOLMOD.
  void analyze(const SparseMatrix& A, const std::vector<int>& perm);
  //! Parents, children, roots, subtrees and their flops.
  void link_supernodes();
  //! Assembles, eliminates and stores supernode s (sets failed_ on a too small pivot).
  void factor_supernode(int s, const SparseMatrix& A, Scratch& scratch);
  //! s's front (zeroed, its rows' positions in scratch.local): A's entries and the children's
  //! Schur complements.
  void assemble(int s, const SparseMatrix& A, Scratch& scratch);
  //! Copies the eliminated front's blocks into factor_ and its Schur complement into updates_.
  void store(int s, const double* front);
  void factor_range(int first, int last, const SparseMatrix& A);
  void factor_forest(const std::vector<int>& tops, const SparseMatrix& A);
  void factor_subtree(int s, const SparseMatrix& A);
  [[nodiscard]] bool eliminate(const Supernode& node, double* front) const;
  //! L y = x and U x = y in place, X in the permuted order.
  void forward_solve(Eigen::MatrixXd& X) const;
  void back_solve(Eigen::MatrixXd& X) const;

  int n_ = 0;
  std::vector<int> perm_;     //!< perm_[k] = original unknown of permuted k
  std::vector<int> inverse_;  //!< inverse_[original] = permuted
  std::vector<int> mirror_;   //!< mirror_[p] = index in A of the transpose of entry p
  std::vector<int> rows_;     //!< permuted row indices of all supernodes
  std::vector<Supernode> supernodes_;
  std::vector<std::vector<int>> children_;
  std::vector<int> roots_;         //!< supernodes without a parent
  std::vector<double> row_scale_;  //!< max |a_ij| of each original row, for the pivot test
  struct Free {
    void operator()(double* p) const;
  };
  using Panels = std::unique_ptr<double[], Free>;
  size_t panel_entries_ = 0;
  Panels factor_;                             //!< every supernode's blocks (Supernode::panel)
  std::vector<std::vector<double>> updates_;  //!< Schur complements awaiting their parent
  std::unique_ptr<ScratchPool> scratch_;
  std::atomic<bool> failed_{false};
  double flops_ = 0.0;
  bool factored_ = false;
};

}  // namespace mercator::numerics_detail
