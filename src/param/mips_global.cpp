// Global optimizer: projected Newton on E_M (eq. 1.23) over all movable vertices. Per-triangle
// Hessians are taken in the space of the Jacobian J (E_2 = ||J||_F^2 / det J, Cor. 1.4), made
// positive definite there by the absolute values of their closed-form eigenvalues
// (jacobian_hessian) and pulled back; one sparse Cholesky factorization per iteration,
// except near convergence, where a step with the previous factor is kept when it gains enough
// (SparseCholesky: the pattern never changes, so the nested-dissection ordering of the vertex
// graph and the symbolic analysis are done once; large levels are factored in two halves on two
// threads); the line search starts at the largest step that flips no triangle (Smith & Schaefer
// 2015: signed areas are quadratic in the step, so the bound is a root of a quadratic per
// triangle) and backtracks until E_M decreases.
#include "core/parallel.hpp"
#include "param/mips_detail.hpp"

#include <mercator/error.hpp>
#include <mercator/numerics/ordering.hpp>
#include <mercator/numerics/sparse_cholesky.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SparseCore>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

namespace mercator::mips_detail {
namespace {

using Vector4d = Eigen::Vector4d;
using core_detail::for_range;
using core_detail::sum_range;
constexpr double kInf = std::numeric_limits<double>::infinity();
//! From this many movable vertices on, the Hessian is factored in two halves on two threads
//! (SparseCholesky's split).
constexpr int kSplitVertices = 20000;
//! Below this many movable vertices the Hessian is ordered by CHOLMOD's AMD instead of the nested
//! dissection of the vertex graph: unwrap's merge trials and split halves, thousands of faces
//! each and solved in one or two Newton iterations, spent more on the dissection than on the
//! factorizations it makes cheaper (measured on unwrap's lion-head loop2 and loop3). Every
//! dissected Hessian is therefore also split in two (kSplitVertices).
constexpr int kNestedDissectionVertices = kSplitVertices;
static_assert(kNestedDissectionVertices >= kSplitVertices);
//! A step with the previous Hessian's factor is kept if it decreases E_M by at least this share
//! of the last fresh Newton step's decrease: it costs about a tenth of a fresh step (0.09-0.12 s
//! against 1.0-1.4 s on lion-head-loop2), and a fresh step near the minimum gains less than
//! the last one did. With 0.25 the loop2 run took one more fresh step (5 against 4) and ended
//! 8e-10 instead of 9e-7 above the minimum.
constexpr double kReuseShare = 0.1;
//! Steps with the previous factor are tried only once the last fresh step decreased E_M by less
//! than this relative amount: before that the Hessian changes too much between steps (on
//! lion-head-loop2 a stale factor gained 2-12% of the fresh step's decrease there, 19-200% after).
constexpr double kReuseBelow = 1e-5;

enum class Derivatives { none, gradient, hessian };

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

JacobianHessian jacobian_hessian(double a, double b, double c, double d, bool absolute) {
  // J = conformal part Q R + anticonformal part, Q = (s1 + s2) / 2, R = (s1 - s2) / 2.
  const double ce = 0.5 * (a + d), ch = 0.5 * (c - b);  // conformal [ce -ch; ch ce]
  const double af = 0.5 * (a - d), ag = 0.5 * (b + c);  // anticonformal [af ag; ag -af]
  const double q = std::hypot(ce, ch), r = std::hypot(af, ag);
  const double s1 = q + r, s2 = q - r, det = s1 * s2;
  JacobianHessian h;
  const double rq = 1.0 / (std::sqrt(2.0) * q);
  h.conformal = Vector4d(ce, -ch, ch, ce) * rq;
  h.twist = Vector4d(-ch, -ce, ce, -ch) * rq;
  // At s1 = s2 the anticonformal plane is one eigenspace: any orthonormal pair of it will do.
  if (r > 0.0) {
    const double ra = 1.0 / (std::sqrt(2.0) * r);
    h.anticonformal = Vector4d(af, ag, ag, -af) * ra;
    h.flip = Vector4d(-ag, af, af, ag) * ra;
  } else {
    h.anticonformal = Vector4d(1, 0, 0, -1) / std::sqrt(2.0);
    h.flip = Vector4d(0, 1, 1, 0) / std::sqrt(2.0);
  }
  h.twist_value = -4.0 * r * r / (det * det);
  h.flip_value = 4.0 * q * q / (det * det);
  // Hessian of s1/s2 + s2/s1 in (s1, s2), on the directions (conformal +- anticonformal) / sqrt 2.
  const double p11 = 2.0 * s2 / (s1 * s1 * s1), p22 = 2.0 * s1 / (s2 * s2 * s2);
  const double p12 = -(1.0 / (s1 * s1) + 1.0 / (s2 * s2));
  Eigen::Matrix2d m;
  m << 0.5 * (p11 + p22) + p12, 0.5 * (p11 - p22), 0.5 * (p11 - p22), 0.5 * (p11 + p22) - p12;
  if (absolute) {
    h.twist_value = std::abs(h.twist_value);
    h.flip_value = std::abs(h.flip_value);
    // |M| of a symmetric 2 x 2 with eigenvalues mean +- root: M if det M >= 0 (and the mean is
    // positive), else (mean M - det M I) / root.
    const double mean = 0.5 * m.trace(), det_m = m.determinant();
    if (det_m < 0.0) {
      m = (mean * m - det_m * Eigen::Matrix2d::Identity()) / std::sqrt(mean * mean - det_m);
    } else if (mean < 0.0) {
      m = -m;
    }
  }
  h.scaling = m;
  return h;
}

Eigen::Matrix4d JacobianHessian::matrix() const {
  Eigen::Matrix<double, 4, 2> basis;
  basis << conformal, anticonformal;
  return twist_value * twist * twist.transpose() + flip_value * flip * flip.transpose() +
         basis * scaling * basis.transpose();
}

struct GlobalNewton::Impl {
  const LevelMesh& level;
  int nv = 0;
  int nf = 0;
  // Per face: the gradient operator G (3 x 2, row-major: G(k, c) at 6 f + 2 k + c) with
  // J_rc = sum_k uv_k[r] G(k, c); whether the face carries energy.
  std::vector<double> grad_op;
  std::vector<std::uint8_t> weighted;
  std::vector<int> var;  // per vertex: first of its two variables, or -1 if fixed
  int num_vars = 0;
  // Lower triangle of the Hessian, compressed columns (rows sorted), as CHOLMOD reads it.
  std::vector<int> col_start, row_index;
  std::vector<double> values;
  std::vector<int> diagonal;  // per variable: its diagonal entry in values
  // Per variable vertex m (variables 2m, 2m + 1): the later ones sharing a face with it, sorted.
  std::vector<int> neighbour_start, neighbours;
  std::vector<int> slot;          // per face, 21 lower-triangle entries of the 6 x 6 block (or -1)
  std::vector<double> face_grad;  // 6 per face
  std::vector<double> face_hess;  // 21 per face (lower triangle, row by row)
  std::vector<double> grad;       // per variable
  std::vector<Vec2> trial, dir;
  std::unique_ptr<SparseCholesky> cholesky;  // analyzed on the first factorization
  double shift = 1e-8;
  bool reusable = false;        // cholesky holds the factor of a Hessian that gave a decrease
  double fresh_decrease = 0.0;  // E_M decrease of the last step with a fresh factor

  Impl(const LevelMesh& l, const std::vector<double>& positions) : level(l) {
    nv = l.num_vertices;
    nf = static_cast<int>(l.num_faces());
    grad_op.assign(6 * static_cast<std::size_t>(nf), 0.0);
    weighted.assign(nf, 0);
    for (int f = 0; f < nf; ++f) {
      const int* t = &l.tris[3 * f];
      auto p = [&](int k) {
        return Vec3(positions[3 * t[k]], positions[3 * t[k] + 1], positions[3 * t[k] + 2]);
      };
      const bool w = l.cot[3 * f] != 0.0 || l.cot[3 * f + 1] != 0.0 || l.cot[3 * f + 2] != 0.0;
      weighted[f] = w ? 1 : 0;
      if (!w) continue;
      const Vec3 e1 = p(1) - p(0), e2 = p(2) - p(0);
      const double l1 = e1.norm();
      const double area2 = e1.cross(e2).norm();
      // 2D frame of the face: P0 = 0, P1 = (l1, 0), P2 = (x2, y2).
      Eigen::Matrix2d m;
      m << l1, e1.dot(e2) / l1, 0.0, area2 / l1;
      const Eigen::Matrix2d minv = m.inverse();
      double* g = &grad_op[6 * static_cast<std::size_t>(f)];
      for (int c = 0; c < 2; ++c) {
        g[2 + c] = minv(0, c);
        g[4 + c] = minv(1, c);
        g[c] = -minv(0, c) - minv(1, c);
      }
    }
    var.assign(nv, -1);
    for (int v : l.vertices)
      if (l.movable[v]) {
        var[v] = num_vars;
        num_vars += 2;
      }
    build_pattern();
    face_grad.assign(6 * static_cast<std::size_t>(nf), 0.0);
    face_hess.assign(21 * static_cast<std::size_t>(nf), 0.0);
  }

  [[nodiscard]] int index(int f, int a) const {
    const int v = var[level.tris[3 * f + a / 2]];
    return v < 0 ? -1 : v + a % 2;
  }

  // The pattern: per column the rows >= it that share a face; every diagonal entry present.
  // A vertex's two variables are adjacent (var), so the pattern is made of 2 x 2 blocks: it is
  // built from the vertex pairs of the faces (3 per face instead of 21 variable pairs), two
  // passes into one flat array (count, then fill), each vertex's later neighbours sorted and made
  // unique in place: no allocation per column. Column 2m holds rows 2m, 2m + 1 and both rows of
  // every later neighbour n of m; column 2m + 1 the same without row 2m.
  void build_pattern() {
    const int nb = num_vars / 2;
    auto for_each_pair = [&](auto&& visit) {
      for (int f = 0; f < nf; ++f) {
        const int* t = &level.tris[3 * f];
        for (int a = 1; a < 3; ++a)
          for (int b = 0; b < a; ++b) {
            const int m = var[t[a]], n = var[t[b]];
            if (m >= 0 && n >= 0 && m != n) visit(std::min(m, n) / 2, std::max(m, n) / 2);
          }
      }
    };
    std::vector<int> fill(static_cast<std::size_t>(nb) + 1, 0);
    for_each_pair([&](int m, int) { ++fill[m + 1]; });
    for (int m = 0; m < nb; ++m) fill[m + 1] += fill[m];
    std::vector<int> pairs(fill[nb]);
    for_each_pair([&](int m, int n) { pairs[fill[m]++] = n; });
    neighbour_start.assign(static_cast<std::size_t>(nb) + 1, 0);
    neighbours.clear();
    neighbours.reserve(pairs.size());
    int begin = 0;
    for (int m = 0; m < nb; ++m) {
      const auto first = pairs.begin() + begin, last = pairs.begin() + fill[m];
      begin = fill[m];
      std::sort(first, last);
      neighbours.insert(neighbours.end(), first, std::unique(first, last));
      neighbour_start[m + 1] = static_cast<int>(neighbours.size());
    }
    col_start.assign(static_cast<std::size_t>(num_vars) + 1, 0);
    row_index.clear();
    row_index.reserve(4 * neighbours.size() + 3 * static_cast<std::size_t>(nb));
    diagonal.assign(num_vars, 0);
    for (int c = 0; c < num_vars; ++c) {
      const int m = c / 2;
      diagonal[c] = static_cast<int>(row_index.size());
      for (int r = c; r < 2 * m + 2; ++r) row_index.push_back(r);
      for (int k = neighbour_start[m]; k < neighbour_start[m + 1]; ++k) {
        row_index.push_back(2 * neighbours[k]);
        row_index.push_back(2 * neighbours[k] + 1);
      }
      col_start[c + 1] = static_cast<int>(row_index.size());
    }
    values.assign(row_index.size(), 0.0);
    slot.assign(21 * static_cast<std::size_t>(nf), -1);
    for (int f = 0; f < nf; ++f) {
      int s = 0;
      for (int a = 0; a < 6; ++a)
        for (int b = 0; b <= a; ++b, ++s) {
          int r = index(f, a), c = index(f, b);
          if (r < 0 || c < 0) continue;
          if (r < c) std::swap(r, c);
          slot[21 * static_cast<std::size_t>(f) + s] = entry(r, c);
        }
    }
  }

  // Position of the entry (r, c), r >= c, in values (the layout of build_pattern).
  [[nodiscard]] int entry(int r, int c) const {
    const int m = c / 2, n = r / 2;
    if (n == m) return col_start[c] + r - c;
    const int* begin = neighbours.data() + neighbour_start[m];
    const int* end = neighbours.data() + neighbour_start[m + 1];
    const int k = static_cast<int>(std::lower_bound(begin, end, n) - begin);
    return col_start[c] + (2 * m + 2 - c) + 2 * k + r % 2;
  }

  // E_2 of face f and, as asked, its gradient and projected Hessian in the 6 uv variables
  // (written to face_grad / face_hess). +inf (and no derivatives) for a flipped face.
  double face_terms(int f, const std::vector<Vec2>& uv, Derivatives wanted) {
    const bool derivatives = wanted != Derivatives::none;
    const int* t = &level.tris[3 * f];
    const double* g = &grad_op[6 * static_cast<std::size_t>(f)];
    if (!weighted[f]) {
      if (derivatives) std::fill_n(&face_grad[6 * static_cast<std::size_t>(f)], 6, 0.0);
      if (wanted == Derivatives::hessian)
        std::fill_n(&face_hess[21 * static_cast<std::size_t>(f)], 21, 0.0);
      return cross2(uv[t[1]] - uv[t[0]], uv[t[2]] - uv[t[0]]) > 0.0 ? 0.0 : kInf;
    }
    double a = 0, b = 0, c = 0, d = 0;
    for (int k = 0; k < 3; ++k) {
      const Vec2& p = uv[t[k]];
      a += p.x() * g[2 * k];
      b += p.x() * g[2 * k + 1];
      c += p.y() * g[2 * k];
      d += p.y() * g[2 * k + 1];
    }
    const double det = a * d - b * c;
    if (!(det > 0.0)) return kInf;
    const double fro = a * a + b * b + c * c + d * d;
    const double e = fro / det;
    if (!derivatives) return e;
    // J-space: x = (a, b, c, d), E = N / D with N = |x|^2, D = a d - b c.
    const Vector4d x(a, b, c, d);
    const Vector4d dd(d, -c, -b, a);
    const Vector4d ge = (2.0 * x - e * dd) / det;
    // Pull back: d J_rc / d uv_k[r] = G(k, c); J index 2 r + c, variable index 2 k + r.
    auto pull_back = [g](const Vector4d& q, double* out) {
      for (int k = 0; k < 3; ++k)
        for (int r = 0; r < 2; ++r)
          out[2 * k + r] = q[2 * r] * g[2 * k] + q[2 * r + 1] * g[2 * k + 1];
    };
    pull_back(ge, &face_grad[6 * static_cast<std::size_t>(f)]);
    if (wanted != Derivatives::hessian) return e;
    // The modified Hessian, sum of lambda_i q_i q_i^T over the J-space eigenvectors, pulled back
    // as sum of lambda_i (B^T q_i)(B^T q_i)^T.
    const JacobianHessian h = jacobian_hessian(a, b, c, d, true);
    double tw[6], fl[6], co[6], an[6];
    pull_back(h.twist, tw);
    pull_back(h.flip, fl);
    pull_back(h.conformal, co);
    pull_back(h.anticonformal, an);
    const double s00 = h.scaling(0, 0), s01 = h.scaling(0, 1), s11 = h.scaling(1, 1);
    double* out = &face_hess[21 * static_cast<std::size_t>(f)];
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j <= i; ++j)
        *out++ = h.twist_value * tw[i] * tw[j] + h.flip_value * fl[i] * fl[j] +
                 s00 * co[i] * co[j] + s01 * (co[i] * an[j] + an[i] * co[j]) + s11 * an[i] * an[j];
    return e;
  }

  double energy(const std::vector<Vec2>& uv) {
    return sum_range(nf, [&](const tbb::blocked_range<int>& r, double acc) {
      for (int f = r.begin(); f < r.end(); ++f) acc += face_terms(f, uv, Derivatives::none);
      return acc;
    });
  }

  // Nested-dissection ordering of the vertex graph (CHOLMOD's AMD below kNestedDissectionVertices;
  // the 2 x 2 blocks of a vertex stay together, and the graph is a quarter of the variable
  // graph's size), expanded to the variables, with a balanced first split on large levels; then
  // the symbolic analysis, once for all iterations.
  void analyze() {
    const int nb = num_vars / 2;
    if (nb < kNestedDissectionVertices) {  // CHOLMOD's AMD
      cholesky = std::make_unique<SparseCholesky>(LowerPattern{num_vars, col_start, row_index},
                                                  NestedDissection{});
      return;
    }
    std::vector<Eigen::Triplet<double, int>> edges;
    edges.reserve(row_index.size() / 4);
    for (int m = 0; m < nb; ++m)
      for (int k = col_start[2 * m]; k < col_start[2 * m + 1]; ++k)
        if (row_index[k] % 2 == 0) edges.emplace_back(row_index[k] / 2, m, 1.0);
    SparseMatrix graph(nb, nb);
    graph.setFromTriplets(edges.begin(), edges.end());
    NestedDissectionOptions options;
    const bool split = nb >= kSplitVertices;
    if (split) options.first_split_min_share = 0.4;
    const NestedDissection vertices = nested_dissection(graph, options);
    NestedDissection order;
    order.perm.resize(num_vars);
    for (int m = 0; m < nb; ++m) {
      order.perm[2 * m] = 2 * vertices.perm[m];
      order.perm[2 * m + 1] = 2 * vertices.perm[m] + 1;
    }
    if (split) {
      order.part_a = 2 * vertices.part_a;
      order.part_b = 2 * vertices.part_b;
    }
    cholesky =
        std::make_unique<SparseCholesky>(LowerPattern{num_vars, col_start, row_index}, order);
  }

  // Factors H + shift * mean(diag H) * I, raising the shift until it is positive definite.
  void factorize(double mean_diag) {
    if (!cholesky) analyze();
    for (int attempt = 0; attempt < 12; ++attempt) {
      if (cholesky->factorize(values.data(), shift * mean_diag)) return;
      shift *= 10.0;
    }
    throw SolverError(
        "global MIPS: the Cholesky factorization of the projected Hessian failed even with a "
        "diagonal shift; use the hierarchical optimizer");
  }

  // E_M at uv with the gradient (into grad) and, when `hessian`, the projected Hessian (into
  // values, the matrix CHOLMOD factors) summed over the faces.
  double evaluate(const std::vector<Vec2>& uv, bool hessian) {
    const Derivatives wanted = hessian ? Derivatives::hessian : Derivatives::gradient;
    const double e0 = sum_range(nf, [&](const tbb::blocked_range<int>& r, double acc) {
      for (int f = r.begin(); f < r.end(); ++f) acc += face_terms(f, uv, wanted);
      return acc;
    });
    if (!std::isfinite(e0))
      throw SolverError("global MIPS: the current map flips a triangle (internal error)");
    grad.assign(num_vars, 0.0);
    if (hessian) std::fill(values.begin(), values.end(), 0.0);
    for (int f = 0; f < nf; ++f) {
      const int* t = &level.tris[3 * f];
      const double* fg = &face_grad[6 * static_cast<std::size_t>(f)];
      for (int a = 0; a < 6; ++a) {
        const int v = var[t[a / 2]];
        if (v >= 0) grad[v + a % 2] += fg[a];
      }
      if (!hessian) continue;
      const int* s = &slot[21 * static_cast<std::size_t>(f)];
      const double* fh = &face_hess[21 * static_cast<std::size_t>(f)];
      for (int k = 0; k < 21; ++k)
        if (s[k] >= 0) values[s[k]] += fh[k];
    }
    return e0;
  }

  // Factors the Hessian in values. E_M is invariant under similarities, so H is singular:
  // the diagonal is shifted a little.
  void factorize_hessian() {
    double mean_diag = 0.0;
    for (int i = 0; i < num_vars; ++i) mean_diag += values[diagonal[i]];
    factorize(std::max(mean_diag / num_vars, 1e-300));
  }

  // One step from uv (energy e0, gradient grad) along -H^-1 grad with the current factor of H:
  // capped at the largest step that flips no triangle, backtracked until E_M decreases (Armijo).
  // Returns the new energy (e0 and uv unchanged when no step decreases E_M).
  double line_step(std::vector<Vec2>& uv, double e0) {
    const Eigen::VectorXd sol =
        cholesky->solve(Eigen::Map<const Eigen::VectorXd>(grad.data(), num_vars));
    dir.assign(nv, Vec2::Zero());
    double slope = 0.0;
    bool finite = true;
    for (int v = 0; v < nv; ++v)
      if (var[v] >= 0) {
        dir[v] = -Vec2(sol[var[v]], sol[var[v] + 1]);
        slope += grad[var[v]] * dir[v].x() + grad[var[v] + 1] * dir[v].y();
        finite = finite && dir[v].allFinite();
      }
    if (!finite || !(slope < 0.0)) return e0;
    // Largest step that flips no triangle: the signed area of each face is quadratic along d.
    auto bound = [&](const tbb::blocked_range<int>& r, double m) {
      for (int f = r.begin(); f < r.end(); ++f) {
        const int* t = &level.tris[3 * f];
        const Vec2 p1 = uv[t[1]] - uv[t[0]], p2 = uv[t[2]] - uv[t[0]];
        const Vec2 q1 = dir[t[1]] - dir[t[0]], q2 = dir[t[2]] - dir[t[0]];
        m = std::min(m,
                     first_root(cross2(p1, p2), cross2(p1, q2) + cross2(q1, p2), cross2(q1, q2)));
      }
      return m;
    };
    const double t_max = core_detail::reduce_range(
        nf, kInf, bound, [](double x, double y) { return std::min(x, y); });
    double step = std::min(1.0, 0.9 * t_max);
    trial.resize(nv);
    for (int halvings = 0; halvings < 50; ++halvings, step *= 0.5) {
      for_range(nv, [&](const tbb::blocked_range<int>& r) {
        for (int v = r.begin(); v < r.end(); ++v) trial[v] = uv[v] + step * dir[v];
      });
      const double e = energy(trial);
      if (e <= e0 + 1e-4 * step * slope && e < e0) {
        uv.swap(trial);
        return e;
      }
    }
    return e0;
  }

  // One iteration. Near convergence (kReuseBelow) it first tries the factor of the last Hessian
  // (a gradient pass and two triangular solves, about a tenth of a fresh iteration's cost on
  // lion-head-loop2: the numeric factorization dominates) and keeps that step while it gains at
  // least kReuseShare of the last fresh step's decrease; otherwise it factors the Hessian at the
  // current point and steps with it, so an iteration that ends on a stale-factor step gained at
  // least a tenth of a fresh step's decrease before the caller's stopping rule judges it.
  double iterate(std::vector<Vec2>& uv) {
    if (num_vars == 0) return energy(uv);
    double e = 0.0;
    if (reusable) {
      const double e0 = evaluate(uv, false);
      e = line_step(uv, e0);
      if (e0 - e >= kReuseShare * fresh_decrease) return e;
    }
    const double e0 = evaluate(uv, true);
    factorize_hessian();
    e = line_step(uv, e0);
    fresh_decrease = e0 - e;
    reusable = fresh_decrease > 0.0 && fresh_decrease < kReuseBelow * e;
    if (reusable) shift = std::max(1e-8, shift * 0.1);
    return e;
  }
};

GlobalNewton::GlobalNewton(const LevelMesh& level, const std::vector<double>& positions)
    : impl_(std::make_unique<Impl>(level, positions)) {}
GlobalNewton::~GlobalNewton() = default;
void GlobalNewton::analyze() {
  if (!impl_->cholesky && impl_->num_vars > 0) impl_->analyze();
}
double GlobalNewton::iterate(std::vector<Vec2>& uv) {
  return impl_->iterate(uv);
}

}  // namespace mercator::mips_detail
