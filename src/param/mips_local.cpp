// The local MIPS step of the thesis's procedure *optimize* (1.3.2): Prop. 1.6 in the
// shifted-neighbour form, Newton's method restricted to the kernel of the one-ring (Fig. 1.29),
// and the flat level meshes the sweeps run on.
#include "param/mips_detail.hpp"

#include <mercator/error.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace mercator {
namespace mips_detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

//! One triangle [u, v, w] of a one-ring, v and w relative to the current psi(u).
struct LocalTri {
  Vec2 v, w;
  double ca, cb, cc;  // cot of the 3D angles at u, v, w
  bool weighted;
};

//! E_u at displacement x of psi(u); +inf outside the kernel.
double local_energy(const LocalTri* t, int n, const Vec2& x) {
  double e = 0.0;
  for (int i = 0; i < n; ++i) {
    const Vec2 v = t[i].v - x, w = t[i].w - x;
    const double s = cross2(v, w);
    if (!(s > 0.0)) return kInf;
    if (!t[i].weighted) continue;
    e += (t[i].ca * (v - w).squaredNorm() + t[i].cb * w.squaredNorm() + t[i].cc * v.squaredNorm()) /
         s;
  }
  return e;
}

//! Newton's method on E_u (Thm. 1.12) from x = 0; returns the displacement of psi(u).
Vec2 newton_local(const LocalTri* t, int n, int max_iterations, double& e_before, double& e_after,
                  int& iterations) {
  Vec2 x = Vec2::Zero();
  double e = local_energy(t, n, x);
  e_before = e;
  iterations = 0;
  double scale2 = 0.0;
  for (int i = 0; i < n; ++i) scale2 += t[i].v.squaredNorm();
  scale2 /= std::max(n, 1);
  for (int it = 0; it < max_iterations && std::isfinite(e); ++it) {
    // Prop. 1.6 at the origin with the neighbours shifted by -x.
    double value = 0.0;
    Vec2 g = Vec2::Zero();
    Eigen::Matrix2d h = Eigen::Matrix2d::Zero();
    bool any = false;
    for (int i = 0; i < n; ++i) {
      if (!t[i].weighted) continue;
      const MipsLocalTerm term = mips_local_term(t[i].v - x, t[i].w - x, t[i].ca, t[i].cb, t[i].cc);
      value += term.value;
      g += term.gradient;
      h += term.hessian;
      any = true;
    }
    if (!any) break;
    // E_u is convex in the kernel, so H is positive semi-definite up to rounding; shift if not.
    const double tr = h.trace(), det = h.determinant();
    if (!(det > 1e-14 * tr * tr) || !(h(0, 0) > 0.0)) {
      const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
      const double lambda_min = 0.5 * tr - disc;
      h +=
          Eigen::Matrix2d::Identity() * (std::max(0.0, -lambda_min) + 1e-8 * std::abs(tr) + 1e-300);
    }
    const double hdet = h.determinant();
    const Vec2 d =
        -Vec2(h(1, 1) * g.x() - h(0, 1) * g.y(), h(0, 0) * g.y() - h(1, 0) * g.x()) / hdet;
    const double slope = g.dot(d);
    if (!(slope < 0.0) || !d.allFinite()) break;
    // Largest step that keeps every [x, v_i, w_i] counter-clockwise (the kernel, Fig. 1.29).
    double t_max = kInf;
    for (int i = 0; i < n; ++i) {
      const Vec2 v = t[i].v - x, w = t[i].w - x;
      const double s = cross2(v, w);
      const double rate = cross2(v - w, d);
      if (rate > 0.0) t_max = std::min(t_max, s / rate);
    }
    double step = std::min(1.0, 0.9 * t_max);
    double e_new = kInf;
    bool accepted = false;
    for (int halvings = 0; halvings < 40 && !accepted; ++halvings) {
      e_new = local_energy(t, n, x + step * d);
      if (e_new <= e + 1e-4 * step * slope) {
        accepted = true;
        break;
      }
      // Next to the minimum E_u is flat to rounding (the error is squared): take the full
      // Newton step when it changes E_u by rounding only, so the position still converges.
      if (halvings == 0 && step == 1.0 && e_new <= e + 1e-14 * std::abs(e)) {
        accepted = true;
        break;
      }
      step *= 0.5;
    }
    if (!accepted) break;
    x += step * d;
    ++iterations;
    const double decrease = e - e_new;
    e = e_new;
    // Quadratic convergence: after a step of relative length 1e-7 the error is negligible.
    if ((step * d).squaredNorm() < 1e-14 * scale2 || !(decrease > 0.0)) break;
  }
  e_after = e;
  return x;
}

double face_cot(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a;
  return e1.dot(e2) / e1.cross(e2).norm();
}

}  // namespace

LevelMesh make_level(int num_vertices, std::vector<int> tris, const std::vector<double>& positions,
                     const std::vector<std::uint8_t>& on_boundary, bool free_boundary) {
  LevelMesh level;
  level.num_vertices = num_vertices;
  level.tris = std::move(tris);
  const std::size_t nf = level.num_faces();
  level.cot.assign(3 * nf, 0.0);
  auto pos = [&](int v) {
    return Vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
  };
  for (std::size_t f = 0; f < nf; ++f) {
    const Vec3 p[3] = {pos(level.tris[3 * f]), pos(level.tris[3 * f + 1]),
                       pos(level.tris[3 * f + 2])};
    const double area2 = (p[1] - p[0]).cross(p[2] - p[0]).norm();
    const double len2 =
        (p[1] - p[0]).squaredNorm() + (p[2] - p[1]).squaredNorm() + (p[0] - p[2]).squaredNorm();
    if (!(area2 > 1e-12 * len2)) continue;  // degenerate in 3D: no energy (as the metrics do)
    for (int k = 0; k < 3; ++k)
      level.cot[3 * f + k] = face_cot(p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
  }
  level.corner_offsets.assign(static_cast<std::size_t>(num_vertices) + 1, 0);
  for (int v : level.tris) ++level.corner_offsets[v + 1];
  for (int v = 0; v < num_vertices; ++v) level.corner_offsets[v + 1] += level.corner_offsets[v];
  level.corners.resize(level.tris.size());
  std::vector<int> fill(level.corner_offsets.begin(), level.corner_offsets.end() - 1);
  for (std::size_t c = 0; c < level.tris.size(); ++c)
    level.corners[fill[level.tris[c]]++] = static_cast<int>(c);
  level.movable.assign(num_vertices, 0);
  for (int v = 0; v < num_vertices; ++v) {
    if (level.corner_offsets[v + 1] == level.corner_offsets[v]) continue;
    level.vertices.push_back(v);
    level.movable[v] = (free_boundary || !on_boundary[v]) ? 1 : 0;
  }
  return level;
}

double level_energy(const LevelMesh& level, const std::vector<Vec2>& uv) {
  double e = 0.0;
  const std::size_t nf = level.num_faces();
  for (std::size_t f = 0; f < nf; ++f) {
    const Vec2& a = uv[level.tris[3 * f]];
    const Vec2& b = uv[level.tris[3 * f + 1]];
    const Vec2& c = uv[level.tris[3 * f + 2]];
    const double ca = level.cot[3 * f], cb = level.cot[3 * f + 1], cc = level.cot[3 * f + 2];
    if (ca == 0.0 && cb == 0.0 && cc == 0.0) continue;
    const double s = cross2(b - a, c - a);
    if (!(s > 0.0)) return kInf;
    // eq. 1.21: the edge opposite each corner weighted by the corner's cotangent.
    e += (ca * (b - c).squaredNorm() + cb * (c - a).squaredNorm() + cc * (a - b).squaredNorm()) / s;
  }
  return e;
}

std::size_t level_flips(const LevelMesh& level, const std::vector<Vec2>& uv) {
  std::size_t flips = 0;
  for (std::size_t f = 0; f < level.num_faces(); ++f) {
    const Vec2& a = uv[level.tris[3 * f]];
    if (!(cross2(uv[level.tris[3 * f + 1]] - a, uv[level.tris[3 * f + 2]] - a) > 0.0)) ++flips;
  }
  return flips;
}

namespace {

// One visit of *optimize* (thesis 1.3.2): vertex u moved to the minimum of its local energy
// (Newton in the kernel of its one-ring, Prop. 1.6) if that lowers it. `ring` is scratch space.
void relax_vertex(const LevelMesh& level, int u, std::vector<Vec2>& uv, int newton_iterations,
                  std::vector<LocalTri>& ring) {
  ring.clear();
  const Vec2 pu = uv[u];
  for (int k = level.corner_offsets[u]; k < level.corner_offsets[u + 1]; ++k) {
    const int c = level.corners[k];
    const int f = c / 3, j = c % 3;
    const int jv = f * 3 + (j + 1) % 3, jw = f * 3 + (j + 2) % 3;
    LocalTri t;
    t.v = uv[level.tris[jv]] - pu;
    t.w = uv[level.tris[jw]] - pu;
    t.ca = level.cot[c];
    t.cb = level.cot[jv];
    t.cc = level.cot[jw];
    t.weighted = t.ca != 0.0 || t.cb != 0.0 || t.cc != 0.0;
    ring.push_back(t);
  }
  double before = 0, after = 0;
  int iterations = 0;
  const Vec2 x = newton_local(ring.data(), static_cast<int>(ring.size()), newton_iterations, before,
                              after, iterations);
  if (after < before) uv[u] = pu + x;
}

}  // namespace

void local_sweep(const LevelMesh& level, const std::vector<int>& order, std::vector<Vec2>& uv,
                 int newton_iterations) {
  std::vector<LocalTri> ring;
  for (int u : order)
    if (level.movable[u]) relax_vertex(level, u, uv, newton_iterations, ring);
}

ColoredOrder color_order(const LevelMesh& level, const std::vector<int>& order) {
  // Greedy: each vertex takes the first colour none of its face neighbours has taken yet.
  std::vector<int> color(static_cast<std::size_t>(level.num_vertices), -1);
  std::vector<char> taken;
  int colors = 0;
  for (int u : order) {
    taken.assign(static_cast<std::size_t>(colors) + 1, 0);
    for (int k = level.corner_offsets[u]; k < level.corner_offsets[u + 1]; ++k) {
      const int f = level.corners[k] / 3;
      for (int j = 0; j < 3; ++j)
        if (const int c = color[level.tris[3 * f + j]]; c >= 0) taken[c] = 1;
    }
    const int c = static_cast<int>(std::find(taken.begin(), taken.end(), 0) - taken.begin());
    color[u] = c;
    colors = std::max(colors, c + 1);
  }
  ColoredOrder out;
  out.color_start.assign(static_cast<std::size_t>(colors) + 1, 0);
  for (int u : order) ++out.color_start[color[u] + 1];
  for (int c = 0; c < colors; ++c) out.color_start[c + 1] += out.color_start[c];
  std::vector<int> next(out.color_start.begin(), out.color_start.end() - 1);
  out.vertices.resize(order.size());
  for (int u : order) out.vertices[next[color[u]]++] = u;
  return out;
}

void colored_sweep(const LevelMesh& level, const ColoredOrder& order, std::vector<Vec2>& uv,
                   int newton_iterations) {
  // A vertex visit costs microseconds (several Newton steps on its ring), so colours from a few
  // thousand vertices on pay for TBB's fork and join; smaller ones run on this thread.
  constexpr int kParallelColor = 2000, kGrain = 256;
  auto relax = [&](int first, const tbb::blocked_range<int>& r) {
    std::vector<LocalTri> ring;
    for (int i = r.begin(); i < r.end(); ++i)
      if (const int u = order.vertices[first + i]; level.movable[u])
        relax_vertex(level, u, uv, newton_iterations, ring);
  };
  for (std::size_t c = 0; c + 1 < order.color_start.size(); ++c) {
    const int first = order.color_start[c], count = order.color_start[c + 1] - first;
    if (count < kParallelColor) {
      relax(first, tbb::blocked_range<int>(0, count));
    } else {
      tbb::parallel_for(tbb::blocked_range<int>(0, count, kGrain),
                        [&](const tbb::blocked_range<int>& r) { relax(first, r); });
    }
  }
}

AndersonAcceleration::AndersonAcceleration(const LevelMesh& level, int depth)
    : level_(&level), depth_(depth) {
  for (int v : level.vertices)
    if (level.movable[v]) movable_.push_back(v);
}

double AndersonAcceleration::accelerate(const std::vector<Vec2>& start, std::vector<Vec2>& uv,
                                        double swept_energy) {
  const std::size_t n = 2 * movable_.size();
  Eigen::VectorXd g(n), f(n);
  for (std::size_t i = 0; i < movable_.size(); ++i) {
    const int v = movable_[i];
    g.segment<2>(2 * i) = uv[v];
    f.segment<2>(2 * i) = uv[v] - start[v];
  }
  if (last_g_.size() == g.size()) {
    if (static_cast<int>(df_.size()) == depth_) {
      df_.erase(df_.begin());
      dg_.erase(dg_.begin());
    }
    df_.push_back(f - last_f_);
    dg_.push_back(g - last_g_);
  }
  last_f_ = f;
  last_g_ = g;
  const int m = static_cast<int>(df_.size());
  if (m == 0) return swept_energy;
  // gamma = argmin |f - dF gamma| from the normal equations, regularized a little (the columns
  // become nearly dependent near convergence).
  Eigen::MatrixXd normal(m, m);
  Eigen::VectorXd rhs(m);
  for (int i = 0; i < m; ++i) {
    rhs[i] = df_[i].dot(f);
    for (int j = 0; j <= i; ++j) normal(i, j) = normal(j, i) = df_[i].dot(df_[j]);
  }
  normal.diagonal().array() += kRegularization * normal.diagonal().maxCoeff() + 1e-300;
  const Eigen::VectorXd gamma = normal.ldlt().solve(rhs);
  if (!gamma.allFinite()) return swept_energy;
  Eigen::VectorXd mixed = g;
  for (int i = 0; i < m; ++i) mixed -= gamma[i] * dg_[i];
  // The mix, damped toward the sweep's result by halves, replaces it only when it is flip-free
  // and lower in E_M: E_M still never increases.
  trial_ = uv;
  for (double beta = 1.0; beta >= kSmallestDamping; beta *= 0.5) {
    for (std::size_t i = 0; i < movable_.size(); ++i) {
      const int v = movable_[i];
      trial_[v] = uv[v] + beta * (Vec2(mixed.segment<2>(2 * i)) - uv[v]);
    }
    const double e = level_energy(*level_, trial_);
    if (e < swept_energy && level_flips(*level_, trial_) == 0) {
      ++accepted_;
      uv.swap(trial_);
      return e;
    }
  }
  return swept_energy;
}

}  // namespace mips_detail

// Prop. 1.6, with m = w_x v_y - w_y v_x, d = v - w, m_{a,b,c} = cot / |m|, m_{x,y} = d_{x,y} / m.
MipsLocalTerm mips_local_term(const Vec2& v, const Vec2& w, double cot_alpha, double cot_beta,
                              double cot_gamma) {
  MipsLocalTerm r;
  const double m = w.x() * v.y() - w.y() * v.x();
  const double am = std::abs(m);
  const double ma = cot_alpha / am, mb = cot_beta / am, mc = cot_gamma / am;
  const double dx = v.x() - w.x(), dy = v.y() - w.y();
  const double mx = dx / m, my = dy / m;
  const double e = ma * (dx * dx + dy * dy) + mb * w.squaredNorm() + mc * v.squaredNorm();
  const double ex = -2.0 * (mb * w.x() + mc * v.x()) + my * e;
  const double ey = -2.0 * (mb * w.y() + mc * v.y()) - mx * e;
  r.value = e;
  r.gradient = Vec2(ex, ey);
  const double off = my * ey - mx * ex;
  r.hessian << 2.0 * (mb + mc + my * ex), off, off, 2.0 * (mb + mc - mx * ey);
  return r;
}

MipsVertexStep minimize_local_energy(const Vec2& start, const std::vector<Vec2>& v,
                                     const std::vector<Vec2>& w,
                                     const std::vector<Eigen::Vector3d>& cots, int max_iterations) {
  if (v.size() != w.size() || v.size() != cots.size())
    throw InputError("minimize_local_energy: v, w and cots must have the same size (got " +
                     std::to_string(v.size()) + ", " + std::to_string(w.size()) + ", " +
                     std::to_string(cots.size()) + ")");
  std::vector<mips_detail::LocalTri> ring(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    ring[i].v = v[i] - start;
    ring[i].w = w[i] - start;
    ring[i].ca = cots[i][0];
    ring[i].cb = cots[i][1];
    ring[i].cc = cots[i][2];
    ring[i].weighted = !cots[i].isZero(0.0);
    if (!(mips_detail::cross2(ring[i].v, ring[i].w) > 0.0))
      throw InputError("minimize_local_energy: triangle " + std::to_string(i) +
                       " [start, v, w] is not counter-clockwise; the start must lie inside the "
                       "kernel of the one-ring");
  }
  MipsVertexStep r;
  const Vec2 x =
      mips_detail::newton_local(ring.data(), static_cast<int>(ring.size()), max_iterations,
                                r.energy_before, r.energy_after, r.iterations);
  r.position = start + x;
  return r;
}

double mips_triangle_energy(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec2& u0,
                            const Vec2& u1, const Vec2& u2) {
  const Vec3 n = (p1 - p0).cross(p2 - p0);
  const double area2 = n.norm();
  if (!(area2 > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double s = std::abs(mips_detail::cross2(u1 - u0, u2 - u0));
  if (!(s > 0.0)) return std::numeric_limits<double>::infinity();
  const double c0 = (p1 - p0).dot(p2 - p0) / area2, c1 = (p2 - p1).dot(p0 - p1) / area2,
               c2 = (p0 - p2).dot(p1 - p2) / area2;
  // eq. 1.21
  return (c0 * (u1 - u2).squaredNorm() + c1 * (u2 - u0).squaredNorm() +
          c2 * (u0 - u1).squaredNorm()) /
         s;
}

}  // namespace mercator
