//! \file cholmod_view.hpp
//! CHOLMOD views of our compressed arrays, shared by the direct solvers (not public).
#pragma once

#include <cholmod.h>

#include <cstddef>

namespace mercator::numerics_detail {

//! CHOLMOD view (no copy) of the upper triangle of a symmetric n x n matrix in compressed
//! columns (column starts p[0..n], sorted row indices i, values x; rows below the diagonal, if
//! any, are ignored: the lower triangle mirrors the upper one).
inline cholmod_sparse view_upper(int n, const int* p, const int* i, const double* x) {
  cholmod_sparse s{};
  s.nrow = s.ncol = static_cast<size_t>(n);
  s.nzmax = static_cast<size_t>(p[n]);
  s.p = const_cast<int*>(p);
  s.i = const_cast<int*>(i);
  s.x = const_cast<double*>(x);
  s.stype = 1;
  s.itype = CHOLMOD_INT;
  s.xtype = CHOLMOD_REAL;
  s.dtype = CHOLMOD_DOUBLE;
  s.sorted = 1;
  s.packed = 1;
  return s;
}

}  // namespace mercator::numerics_detail
