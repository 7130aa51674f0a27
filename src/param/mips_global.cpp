// Global optimizer: projected Newton on E_M (eq. 1.23) over all movable vertices. Per-triangle
// Hessians are taken in the space of the Jacobian J (E_2 = ||J||_F^2 / det J, Cor. 1.4), projected
// to positive semi-definite there and pulled back; one sparse Cholesky factorization (CHOLMOD,
// symbolic analysis once) per iteration; the line search starts at the largest step that flips
// no triangle (Smith & Schaefer 2015) and backtracks until E_M decreases.
#include "param/mips_detail.hpp"

#include <mercator/error.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <Eigen/CholmodSupport>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <cmath>
#include <limits>

namespace mercator::mips_detail {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix4d = Eigen::Matrix4d;
using Vector4d = Eigen::Vector4d;
using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
constexpr int kSupernodalVariables = 100000;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Smallest t > 0 with s0 + s1 t + s2 t^2 = 0 (infinity if none).
double first_root(double s0, double s1, double s2) {
  if (std::abs(s2) < 1e-300 * std::max(1.0, std::abs(s1))) {
    return s1 < 0.0 ? -s0 / s1 : kInf;
  }
  const double disc = s1 * s1 - 4.0 * s2 * s0;
  if (disc < 0.0) return kInf;
  const double sq = std::sqrt(disc);
  // Numerically stable pair of roots.
  const double qq = -0.5 * (s1 + (s1 >= 0.0 ? sq : -sq));
  double r1 = qq / s2, r2 = qq != 0.0 ? s0 / qq : kInf;
  double best = kInf;
  if (r1 > 0.0) best = std::min(best, r1);
  if (r2 > 0.0) best = std::min(best, r2);
  return best;
}

}  // namespace

struct GlobalNewton::Impl {
  const LevelMesh& level;
  int nv = 0;
  std::size_t nf = 0;
  // Per face: the gradient operator G (3 x 2): J_rc = sum_k uv_k[r] G(k, c); weighted flag.
  std::vector<Eigen::Matrix<double, 3, 2>> grad_op;
  std::vector<std::uint8_t> weighted;
  std::vector<int> var;  // per vertex: first of its two variables, or -1 if fixed
  int num_vars = 0;
  SparseMatrix hessian;   // lower triangle
  std::vector<int> slot;  // per face, 21 lower-triangle entries of the 6 x 6 block (or -1)
  std::vector<Vector6d> face_grad;
  std::vector<Matrix6d> face_hess;
  // Small systems: Eigen's simplicial Cholesky (no BLAS threads to wake); large ones: CHOLMOD's
  // supernodal factorization. The symbolic analysis is done once either way.
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> supernodal;
  Eigen::SimplicialLLT<SparseMatrix, Eigen::Lower> simplicial;
  bool use_supernodal = false;
  bool analyzed = false;
  double shift = 1e-8;

  Impl(const LevelMesh& l, const std::vector<double>& positions) : level(l) {
    nv = l.num_vertices;
    nf = l.num_faces();
    grad_op.resize(nf);
    weighted.assign(nf, 0);
    for (std::size_t f = 0; f < nf; ++f) {
      const int* t = &l.tris[3 * f];
      auto p = [&](int k) {
        return Vec3(positions[3 * t[k]], positions[3 * t[k] + 1], positions[3 * t[k] + 2]);
      };
      const Vec3 e1 = p(1) - p(0), e2 = p(2) - p(0);
      const double l1 = e1.norm();
      const double area2 = e1.cross(e2).norm();
      const bool w = l.cot[3 * f] != 0.0 || l.cot[3 * f + 1] != 0.0 || l.cot[3 * f + 2] != 0.0;
      weighted[f] = w ? 1 : 0;
      if (!w) {
        grad_op[f].setZero();
        continue;
      }
      // 2D frame of the face: P0 = 0, P1 = (l1, 0), P2 = (x2, y2).
      Eigen::Matrix2d m;
      m << l1, e1.dot(e2) / l1, 0.0, area2 / l1;
      const Eigen::Matrix2d minv = m.inverse();
      grad_op[f].row(1) = minv.row(0);
      grad_op[f].row(2) = minv.row(1);
      grad_op[f].row(0) = -minv.row(0) - minv.row(1);
    }
    var.assign(nv, -1);
    for (int v : l.vertices)
      if (l.movable[v]) {
        var[v] = num_vars;
        num_vars += 2;
      }
    // Sparsity pattern: lower triangle of every face block among movable variables.
    std::vector<Eigen::Triplet<double, int>> trip;
    trip.reserve(nf * 21 + num_vars);
    for (int i = 0; i < num_vars; ++i) trip.emplace_back(i, i, 0.0);
    auto index = [&](std::size_t f, int a) {
      const int v = var[l.tris[3 * f + a / 2]];
      return v < 0 ? -1 : v + a % 2;
    };
    for (std::size_t f = 0; f < nf; ++f)
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b <= a; ++b) {
          int r = index(f, a), c = index(f, b);
          if (r < 0 || c < 0) continue;
          if (r < c) std::swap(r, c);
          trip.emplace_back(r, c, 0.0);
        }
    hessian.resize(num_vars, num_vars);
    hessian.setFromTriplets(trip.begin(), trip.end());
    hessian.makeCompressed();
    slot.assign(nf * 21, -1);
    const int* outer = hessian.outerIndexPtr();
    const int* inner = hessian.innerIndexPtr();
    auto find = [&](int r, int c) {
      const int* b = inner + outer[c];
      const int* e = inner + outer[c + 1];
      return static_cast<int>(std::lower_bound(b, e, r) - inner);
    };
    for (std::size_t f = 0; f < nf; ++f) {
      int s = 0;
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b <= a; ++b, ++s) {
          int r = index(f, a), c = index(f, b);
          if (r < 0 || c < 0) continue;
          if (r < c) std::swap(r, c);
          slot[21 * f + s] = find(r, c);
        }
    }
    face_grad.resize(nf);
    face_hess.resize(nf);
  }

  // E_2 of face f and, optionally, its gradient and projected Hessian in the 6 uv variables.
  double face_terms(std::size_t f, const std::vector<Vec2>& uv, bool derivatives) {
    const int* t = &level.tris[3 * f];
    const Eigen::Matrix<double, 3, 2>& g = grad_op[f];
    Eigen::Matrix2d jac = Eigen::Matrix2d::Zero();
    for (int k = 0; k < 3; ++k) jac += uv[t[k]] * g.row(k);
    const double a = jac(0, 0), b = jac(0, 1), c = jac(1, 0), d = jac(1, 1);
    const double det = a * d - b * c;
    if (!(det > 0.0)) return kInf;
    const double fro = a * a + b * b + c * c + d * d;
    const double e = fro / det;
    if (!derivatives) return e;
    // J-space: x = (a, b, c, d), E = N / D with N = |x|^2, D = a d - b c.
    const Vector4d x(a, b, c, d);
    const Vector4d dd(d, -c, -b, a);
    const Vector4d ge = (2.0 * x - e * dd) / det;
    Matrix4d hd = Matrix4d::Zero();
    hd(0, 3) = hd(3, 0) = 1.0;
    hd(1, 2) = hd(2, 1) = -1.0;
    Matrix4d h =
        (2.0 * Matrix4d::Identity() - dd * ge.transpose() - ge * dd.transpose() - e * hd) / det;
    Eigen::SelfAdjointEigenSolver<Matrix4d> eig(h);
    Vector4d lambda = eig.eigenvalues();
    for (int i = 0; i < 4; ++i) lambda[i] = std::max(lambda[i], 0.0);
    h = eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
    // Pull back: d J_rc / d uv_k[r'] = delta_rr' G(k, c); variable index 2 k + r.
    Eigen::Matrix<double, 4, 6> bmat = Eigen::Matrix<double, 4, 6>::Zero();
    for (int k = 0; k < 3; ++k)
      for (int r = 0; r < 2; ++r)
        for (int cc = 0; cc < 2; ++cc) bmat(2 * r + cc, 2 * k + r) = g(k, cc);
    face_grad[f] = bmat.transpose() * ge;
    face_hess[f] = bmat.transpose() * h * bmat;
    return e;
  }

  double energy(const std::vector<Vec2>& uv) {
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, nf), 0.0,
        [&](const tbb::blocked_range<std::size_t>& r, double acc) {
          for (std::size_t f = r.begin(); f < r.end(); ++f) {
            if (!weighted[f]) {
              const int* t = &level.tris[3 * f];
              if (!(cross2(uv[t[1]] - uv[t[0]], uv[t[2]] - uv[t[0]]) > 0.0)) return kInf;
              continue;
            }
            acc += face_terms(f, uv, false);
          }
          return acc;
        },
        [](double x, double y) { return x + y; });
  }

  double iterate(std::vector<Vec2>& uv) {
    if (num_vars == 0) return energy(uv);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t f = r.begin(); f < r.end(); ++f) {
                          if (weighted[f]) {
                            face_terms(f, uv, true);
                          } else {
                            face_grad[f].setZero();
                            face_hess[f].setZero();
                          }
                        }
                      });
    Eigen::VectorXd grad = Eigen::VectorXd::Zero(num_vars);
    double* values = hessian.valuePtr();
    std::fill(values, values + hessian.nonZeros(), 0.0);
    double e0 = 0.0;
    for (std::size_t f = 0; f < nf; ++f) {
      const int* t = &level.tris[3 * f];
      for (int a = 0; a < 6; ++a) {
        const int v = var[t[a / 2]];
        if (v >= 0) grad[v + a % 2] += face_grad[f][a];
      }
      int s = 0;
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b <= a; ++b, ++s)
          if (slot[21 * f + s] >= 0) values[slot[21 * f + s]] += face_hess[f](a, b);
    }
    e0 = energy(uv);
    // E_M is invariant under similarities, so H is singular: shift the diagonal a little.
    double mean_diag = 0.0;
    for (int i = 0; i < num_vars; ++i) mean_diag += hessian.coeff(i, i);
    mean_diag = std::max(mean_diag / num_vars, 1e-300);
    Eigen::VectorXd dir;
    for (int attempt = 0; attempt < 12; ++attempt) {
      SparseMatrix shifted = hessian;
      for (int i = 0; i < num_vars; ++i) shifted.coeffRef(i, i) += shift * mean_diag;
      if (!analyzed) {
        use_supernodal = num_vars > kSupernodalVariables;
        if (use_supernodal) {
          supernodal.analyzePattern(shifted);
        } else {
          simplicial.analyzePattern(shifted);
        }
        analyzed = true;
      }
      bool ok = false;
      if (use_supernodal) {
        supernodal.factorize(shifted);
        ok = supernodal.info() == Eigen::Success;
        if (ok) dir = -supernodal.solve(grad);
      } else {
        simplicial.factorize(shifted);
        ok = simplicial.info() == Eigen::Success;
        if (ok) dir = -simplicial.solve(grad);
      }
      if (ok && dir.allFinite()) break;
      dir.resize(0);
      shift *= 10.0;
    }
    if (dir.size() == 0)
      throw SolverError(
          "global MIPS: the Cholesky factorization of the projected Hessian failed "
          "even with a diagonal shift; use the hierarchical optimizer");
    const double slope = grad.dot(dir);
    if (!(slope < 0.0)) return e0;
    // Largest step that flips no triangle (Smith & Schaefer 2015): signed areas are quadratic
    // along the line.
    std::vector<Vec2> d(nv, Vec2::Zero());
    for (int v = 0; v < nv; ++v)
      if (var[v] >= 0) d[v] = Vec2(dir[var[v]], dir[var[v] + 1]);
    const double t_max = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, nf), kInf,
        [&](const tbb::blocked_range<std::size_t>& r, double acc) {
          for (std::size_t f = r.begin(); f < r.end(); ++f) {
            const int* t = &level.tris[3 * f];
            const Vec2 p1 = uv[t[1]] - uv[t[0]], p2 = uv[t[2]] - uv[t[0]];
            const Vec2 q1 = d[t[1]] - d[t[0]], q2 = d[t[2]] - d[t[0]];
            const double s0 = cross2(p1, p2);
            const double s1 = cross2(p1, q2) + cross2(q1, p2);
            const double s2 = cross2(q1, q2);
            acc = std::min(acc, first_root(s0, s1, s2));
          }
          return acc;
        },
        [](double x, double y) { return std::min(x, y); });
    double step = std::min(1.0, 0.9 * t_max);
    std::vector<Vec2> trial(uv);
    for (int halvings = 0; halvings < 50; ++halvings, step *= 0.5) {
      for (int v = 0; v < nv; ++v) trial[v] = uv[v] + step * d[v];
      const double e = energy(trial);
      if (e <= e0 + 1e-4 * step * slope && e < e0) {
        uv.swap(trial);
        shift = std::max(1e-8, shift * 0.1);
        return e;
      }
    }
    return e0;
  }
};

GlobalNewton::GlobalNewton(const LevelMesh& level, const std::vector<double>& positions)
    : impl_(std::make_unique<Impl>(level, positions)) {}
GlobalNewton::~GlobalNewton() = default;
double GlobalNewton::iterate(std::vector<Vec2>& uv) {
  return impl_->iterate(uv);
}

}  // namespace mercator::mips_detail
