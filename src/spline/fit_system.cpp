// The collocation, normal and smoothness matrices of the B-spline fits and their solution
// (thesis 4.3.2, 4.3.3).
#include <mercator/error.hpp>

#include "spline/detail/basis.hpp"
#include "spline/detail/fit_system.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include <array>
#include <cmath>
#include <string>

namespace mercator::spline_detail {

namespace {

constexpr int kStencil = 49;

int stencil_slot(int di, int dj) {
  return (di + 3) * 7 + (dj + 3);
}

//! The four span polynomials' derivative of the given order (0..3) at t, in span coordinates.
std::array<double, 4> span_derivative(int order, double t) {
  switch (order) {
    case 0:
      return span_values(t);
    case 1:
      return span_first(t);
    case 2:
      return span_second(t);
    default:
      return {-1.0, 3.0, -3.0, 1.0};
  }
}

//! G_ik = integral over the domain of N_i^(p) N_k^(q), |i - k| <= 3, as g[i * 7 + k - i + 3]:
//! 4-point Gauss-Legendre per knot span is exact for the degree-6 products.
std::vector<double> gram_1d(int size, double h, int p, int q) {
  static constexpr std::array<double, 4> x = {0.0694318442029737, 0.3300094782075719,
                                              0.6699905217924281, 0.9305681557970263};
  static constexpr std::array<double, 4> w = {0.1739274225687269, 0.3260725774312731,
                                              0.3260725774312731, 0.1739274225687269};
  std::vector<double> g(static_cast<std::size_t>(size) * 7, 0.0);
  const double scale = h / (std::pow(h, p) * std::pow(h, q));
  for (int span = 3; span < size; ++span)
    for (int node = 0; node < 4; ++node) {
      const auto dp = span_derivative(p, x[node]);
      const auto dq = span_derivative(q, x[node]);
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b)
          g[(span - 3 + a) * 7 + (b - a + 3)] += scale * w[node] * dp[a] * dq[b];
    }
  return g;
}

//! Adds coef * (G_u^{pu,qu} (x) G_v^{pv,qv}) to a: the bilinear form of
//! integral (D_u^pu D_v^pv F) . (D_u^qu D_v^qv G).
void add_term(StencilMatrix& a, const BSplineSurface& s, double coef, int pu, int pv, int qu,
              int qv) {
  if (coef == 0) return;
  const auto gu = gram_1d(s.size_u, s.knots_u[1] - s.knots_u[0], pu, qu);
  const auto gv = gram_1d(s.size_v, s.knots_v[1] - s.knots_v[0], pv, qv);
  for (int i = 0; i < s.size_u; ++i)
    for (int j = 0; j < s.size_v; ++j) {
      double* row = a.value.data() + (static_cast<std::size_t>(i) * s.size_v + j) * kStencil;
      for (int di = -3; di <= 3; ++di)
        for (int dj = -3; dj <= 3; ++dj)
          row[stencil_slot(di, dj)] += coef * gu[i * 7 + di + 3] * gv[j * 7 + dj + 3];
    }
}

bool in_grid(int i, int j, int m, int n) {
  return i >= 0 && i < m && j >= 0 && j < n;
}

}  // namespace

Collocation collocation(const BSplineSurface& s, std::span<const Vec2> params) {
  Collocation b;
  b.unknowns = s.size_u * s.size_v;
  b.size_v = s.size_v;
  b.first.resize(params.size());
  b.value.resize(params.size() * 16);
  for (std::size_t p = 0; p < params.size(); ++p) {
    double tu = 0, tv = 0;
    const int ku = span_of(s.knots_u, s.size_u, params[p].x(), tu) - 3;
    const int kv = span_of(s.knots_v, s.size_v, params[p].y(), tv) - 3;
    const auto nu = span_values(tu);
    const auto nv = span_values(tv);
    b.first[p] = ku * s.size_v + kv;
    for (int r = 0; r < 16; ++r) b.value[p * 16 + r] = nu[r / 4] * nv[r % 4];
  }
  return b;
}

StencilMatrix normal_matrix(const BSplineSurface& s, const Collocation& b,
                            std::span<const double> weights) {
  StencilMatrix m{s.size_u, s.size_v,
                  std::vector<double>(static_cast<std::size_t>(b.unknowns) * kStencil, 0.0)};
  for (int p = 0; p < b.points(); ++p) {
    const double w = weights.empty() ? 1.0 : weights[p];
    if (w == 0) continue;
    const double* val = b.value.data() + p * 16;
    for (int r = 0; r < 16; ++r) {
      double* row = m.value.data() + static_cast<std::size_t>(b.column(p, r)) * kStencil;
      const double wr = w * val[r];
      for (int c = 0; c < 16; ++c) row[stencil_slot(c / 4 - r / 4, c % 4 - r % 4)] += wr * val[c];
    }
  }
  return m;
}

Eigen::MatrixXd normal_rhs(const Collocation& b, std::span<const Vec3> points,
                           std::span<const double> weights) {
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(b.unknowns, 3);
  for (int p = 0; p < b.points(); ++p) {
    const double w = weights.empty() ? 1.0 : weights[p];
    if (w == 0) continue;
    for (int r = 0; r < 16; ++r)
      rhs.row(b.column(p, r)) += (w * b.value[p * 16 + r]) * points[p].transpose();
  }
  return rhs;
}

StencilMatrix smoothness_matrix(const BSplineSurface& s, const SmoothingFunctional& f) {
  StencilMatrix a{
      s.size_u, s.size_v,
      std::vector<double>(static_cast<std::size_t>(s.size_u) * s.size_v * kStencil, 0.0)};
  add_term(a, s, f.a11, 1, 0, 1, 0);
  add_term(a, s, 0.5 * f.a12, 1, 0, 0, 1);  // F_u.F_v, symmetrized
  add_term(a, s, 0.5 * f.a12, 0, 1, 1, 0);
  add_term(a, s, f.a22, 0, 1, 0, 1);
  add_term(a, s, f.b11, 2, 0, 2, 0);
  add_term(a, s, f.b12, 1, 1, 1, 1);
  add_term(a, s, f.b22, 0, 2, 0, 2);
  add_term(a, s, f.c30, 3, 0, 3, 0);
  add_term(a, s, f.c21, 2, 1, 2, 1);
  add_term(a, s, f.c12, 1, 2, 1, 2);
  add_term(a, s, f.c03, 0, 3, 0, 3);
  return a;
}

double frobenius_norm(const StencilMatrix& a) {
  double sum = 0;
  for (double v : a.value) sum += v * v;
  return std::sqrt(sum);
}

Sparse to_sparse(const StencilMatrix& a, double alpha, const StencilMatrix* b, double beta) {
  const int k = a.size_u * a.size_v;
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(k) * kStencil);
  for (int i = 0; i < a.size_u; ++i)
    for (int j = 0; j < a.size_v; ++j) {
      const int row = i * a.size_v + j;
      for (int di = -3; di <= 3; ++di)
        for (int dj = -3; dj <= 3; ++dj) {
          if (!in_grid(i + di, j + dj, a.size_u, a.size_v)) continue;
          const std::size_t slot = static_cast<std::size_t>(row) * kStencil + stencil_slot(di, dj);
          const double v = alpha * a.value[slot] + (b ? beta * b->value[slot] : 0.0);
          if (v != 0) entries.emplace_back(row, (i + di) * a.size_v + j + dj, v);
        }
    }
  Sparse m(k, k);
  m.setFromTriplets(entries.begin(), entries.end());
  return m;
}

Eigen::MatrixXd solve_spd(const Sparse& m, const Eigen::MatrixXd& rhs) {
  Eigen::SimplicialLDLT<Sparse> ldlt(m);
  const auto singular = [] {
    return SolverError(
        "B-spline fit: the normal equations are singular (control points without data under "
        "their support); use --smoothing auto or a positive MU, or a coarser --grid");
  };
  if (ldlt.info() != Eigen::Success) throw singular();
  const Eigen::VectorXd d = ldlt.vectorD();
  if (d.minCoeff() <= 1e-13 * d.cwiseAbs().maxCoeff()) throw singular();
  Eigen::MatrixXd x = ldlt.solve(rhs);
  if (ldlt.info() != Eigen::Success || !x.allFinite()) throw singular();
  return x;
}

Eigen::MatrixXd solve_interpolation(const Sparse& a, const Collocation& b,
                                    std::span<const Vec3> points) {
  const int k = b.unknowns, n = b.points();
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(a.nonZeros() + 32 * static_cast<std::size_t>(n));
  for (int c = 0; c < a.outerSize(); ++c)
    for (Sparse::InnerIterator it(a, c); it; ++it)
      entries.emplace_back(it.row(), it.col(), it.value());
  for (int p = 0; p < n; ++p)
    for (int r = 0; r < 16; ++r) {
      entries.emplace_back(k + p, b.column(p, r), b.value[p * 16 + r]);
      entries.emplace_back(b.column(p, r), k + p, b.value[p * 16 + r]);
    }
  Sparse kkt(k + n, k + n);
  kkt.setFromTriplets(entries.begin(), entries.end());
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(k + n, 3);
  for (int p = 0; p < n; ++p) rhs.row(k + p) = points[p].transpose();
  Eigen::SparseLU<Sparse> lu;
  lu.analyzePattern(kkt);
  lu.factorize(kkt);
  const auto impossible = [&] {
    return SolverError("B-spline interpolation of " + std::to_string(n) + " points with " +
                       std::to_string(k) +
                       " control points is singular (duplicate parameters or too few control "
                       "points); use a larger --grid or a --tolerance above 0");
  };
  if (lu.info() != Eigen::Success) throw impossible();
  Eigen::MatrixXd x = lu.solve(rhs);
  if (lu.info() != Eigen::Success || !x.allFinite()) throw impossible();
  return x.topRows(k);
}

}  // namespace mercator::spline_detail
