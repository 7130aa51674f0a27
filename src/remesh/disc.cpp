// Shared steps of the disc remeshers (thesis 3.2, 3.3).
#include "remesh/detail/disc.hpp"

#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/param/mips.hpp>
#include <mercator/param/weights.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

namespace mercator::remesh_detail {
namespace {

double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

DiscParam parameterize_disc(const SurfaceMesh& mesh, const RemeshParamOptions& param,
                            const BoundaryOptions& boundary) {
  const auto start = std::chrono::steady_clock::now();
  if (!is_disc(mesh)) {
    const auto loops = boundary_loops(mesh);
    throw TopologyError("the mesh is not a disc (" + std::to_string(loops.size()) +
                        " boundary loops, genus " + std::to_string(genus(mesh)) +
                        "); quad remeshing needs a disc: use --type subdivision, which goes "
                        "through the atlas for other topologies");
  }
  DiscParam d;
  d.flat = flatten(mesh);
  d.positions.resize(d.flat.num_vertices);
  for (int v = 0; v < d.flat.num_vertices; ++v) d.positions[v] = d.flat.position(v);
  const auto loops = boundary_loops(mesh);
  for (Vertex v : loops.front().vertices) d.loop.push_back(static_cast<int>(v.idx()));
  const BoundaryParameterization border = map_boundary(d.flat, d.loop, boundary);
  d.loop = border.vertices;
  d.corners = border.corners;
  WeightRows weights = compute_weights(d.flat, param.weights);
  Parameterization p = solve_linear_map(d.flat, weights, border.vertices, border.uv);
  d.warnings = weights.warnings;
  d.uv = std::move(p.uv);
  if (param.mips) {
    MipsResult m = optimize_mips(mesh, d.uv);
    d.uv = std::move(m.uv);
    d.warnings.insert(d.warnings.end(), m.warnings.begin(), m.warnings.end());
  }
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return d;
}

Vec2 BoundaryCurve::at(double s) const {
  s = std::fmod(s, length);
  if (s < 0.0) s += length;
  const auto it = std::upper_bound(t.begin(), t.end(), s);
  const std::size_t n = uv.size();
  std::size_t i = std::min<std::size_t>(std::max<std::ptrdiff_t>(it - t.begin(), 1) - 1, n - 1);
  const double span = t[i + 1] - t[i];
  const double f = span > 0.0 ? std::clamp((s - t[i]) / span, 0.0, 1.0) : 0.0;
  return (1.0 - f) * uv[i] + f * uv[(i + 1) % n];
}

BoundaryCurve boundary_curve(const DiscParam& disc, RemeshSpace space) {
  BoundaryCurve c;
  const std::size_t n = disc.loop.size();
  c.uv.resize(n);
  c.t.assign(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) c.uv[i] = disc.uv[disc.loop[i]];
  for (std::size_t i = 0; i < n; ++i) {
    const int a = disc.loop[i], b = disc.loop[(i + 1) % n];
    const double len = space == RemeshSpace::planar
                           ? (disc.uv[b] - disc.uv[a]).norm()
                           : (disc.positions[b] - disc.positions[a]).norm();
    c.t[i + 1] = c.t[i] + len;
  }
  c.length = c.t[n];
  if (!(c.length > 0.0)) throw InputError("the boundary has zero length; the mesh is degenerate");
  return c;
}

std::vector<double> boundary_angles(const DiscParam& disc, RemeshSpace space) {
  const std::size_t n = disc.loop.size();
  std::vector<double> angles(n, 0.0);
  if (space == RemeshSpace::planar) {
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 p = disc.uv[disc.loop[(i + n - 1) % n]], v = disc.uv[disc.loop[i]],
                 q = disc.uv[disc.loop[(i + 1) % n]];
      const Vec2 a = q - v, b = p - v;
      double ang = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
      if (ang < 0.0) ang += 2.0 * std::numbers::pi;
      angles[i] = ang;  // counter-clockwise from the next to the previous: the inside
    }
    return angles;
  }
  std::vector<int> position_in_loop(disc.flat.num_vertices, -1);
  for (std::size_t i = 0; i < n; ++i) position_in_loop[disc.loop[i]] = static_cast<int>(i);
  const auto& tri = disc.flat.triangles;
  for (std::size_t f = 0; f * 3 < tri.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = tri[3 * f + k];
      if (position_in_loop[v] < 0) continue;
      const Vec3& p = disc.positions[v];
      angles[position_in_loop[v]] += angle_between(disc.positions[tri[3 * f + (k + 1) % 3]] - p,
                                                   disc.positions[tri[3 * f + (k + 2) % 3]] - p);
    }
  return angles;
}

std::vector<int> sharpest_corners(const std::vector<double>& angles, const BoundaryCurve& curve,
                                  int k) {
  std::vector<int> order(angles.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return angles[a] < angles[b]; });
  const double min_gap = curve.length / (2.0 * k);
  std::vector<int> chosen;
  for (int i : order) {
    if (static_cast<int>(chosen.size()) == k) break;
    bool far = true;
    for (int c : chosen) {
      const double d = std::abs(curve.t[i] - curve.t[c]);
      if (std::min(d, curve.length - d) < min_gap) far = false;
    }
    if (far) chosen.push_back(i);
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

double wrap_mid(double t0, double t1, double length) {
  double d = t1 - t0;
  if (d <= 0.0) d += length;
  double m = t0 + 0.5 * d;
  return m >= length ? m - length : m;
}

namespace {

// Systems (3.1) with at most this many free vertices are solved densely: the atlas path solves
// one per patch and area step (camel 100k faces: 1562 patches of 21 free vertices), where the
// sparse solver's analysis and factorization cost far more than the elimination.
constexpr int kDenseFreeVertices = 128;

// (3.1) over the free vertices `free` (their row in the dense system: row[v]), by LU with
// partial pivoting; the fixed neighbours move to the right-hand side.
void solve_interior_dense(const std::vector<int>& offsets, const std::vector<int>& adjacency,
                          const std::vector<double>& weights, const std::vector<int>& free,
                          const std::vector<int>& row, std::vector<Vec2>& uv) {
  const int n = static_cast<int>(free.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixX2d b = Eigen::MatrixX2d::Zero(n, 2);
  for (int i = 0; i < n; ++i) {
    const int v = free[i];
    for (int k = offsets[v]; k < offsets[v + 1]; ++k) {
      const int w = adjacency[k];
      a(i, i) += weights[k];
      if (row[w] >= 0)
        a(i, row[w]) -= weights[k];
      else
        b.row(i) += weights[k] * uv[w].transpose();
    }
  }
  const Eigen::MatrixX2d x = a.partialPivLu().solve(b);
  if (!x.allFinite())
    throw SolverError("the remesh's interior system (3.1) is singular: a vertex has no weights");
  for (int i = 0; i < n; ++i) uv[free[i]] = x.row(i).transpose();
}

}  // namespace

void solve_interior(const std::vector<int>& offsets, const std::vector<int>& adjacency,
                    const std::vector<double>& weights, bool symmetric,
                    const std::vector<std::uint8_t>& fixed, std::vector<Vec2>& uv) {
  std::vector<int> free, row(uv.size(), -1);
  for (std::size_t v = 0; v < uv.size() && free.size() <= kDenseFreeVertices; ++v)
    if (!fixed[v]) {
      row[v] = static_cast<int>(free.size());
      free.push_back(static_cast<int>(v));
    }
  if (free.size() <= kDenseFreeVertices) {
    solve_interior_dense(offsets, adjacency, weights, free, row, uv);
    return;
  }
  FlatMesh graph;
  graph.num_vertices = static_cast<int>(uv.size());
  graph.adjacency_offsets = offsets;
  graph.adjacency = adjacency;
  graph.positions.resize(3 * uv.size());
  for (std::size_t v = 0; v < uv.size(); ++v) {
    graph.positions[3 * v] = uv[v].x();
    graph.positions[3 * v + 1] = uv[v].y();
    graph.positions[3 * v + 2] = 0.0;
  }
  graph.on_boundary = fixed;
  WeightRows rows;
  rows.values = weights;
  rows.symmetric = symmetric;
  std::vector<int> ids;
  std::vector<Vec2> at;
  for (std::size_t v = 0; v < uv.size(); ++v)
    if (fixed[v]) {
      ids.push_back(static_cast<int>(v));
      at.push_back(uv[v]);
    }
  Parameterization p = solve_linear_map(graph, rows, ids, at);
  uv = std::move(p.uv);
}

double relaxed_area_solve(const std::vector<int>& offsets, const std::vector<int>& adjacency,
                          const std::vector<double>& a, const std::vector<std::uint8_t>& fixed,
                          double relaxation, std::vector<Vec2>& uv) {
  if (std::all_of(fixed.begin(), fixed.end(), [](std::uint8_t f) { return f != 0; })) return 0.0;
  std::vector<double> w(adjacency.size());
  for (std::size_t k = 0; k < adjacency.size(); ++k) w[k] = a[adjacency[k]];
  const std::vector<Vec2> before = uv;
  solve_interior(offsets, adjacency, w, false, fixed, uv);
  double moved = 0.0;
  for (std::size_t v = 0; v < uv.size(); ++v) {
    uv[v] = before[v] + relaxation * (uv[v] - before[v]);
    moved = std::max(moved, (uv[v] - before[v]).norm());
  }
  return moved;
}

double area_sweep(const std::vector<int>& offsets, const std::vector<int>& adjacency,
                  const std::vector<double>& a, const std::vector<std::uint8_t>& fixed, double step,
                  std::span<Vec2> uv) {
  double moved = 0.0;
  for (std::size_t v = 0; v < uv.size(); ++v) {
    if (fixed[v]) continue;
    Vec2 sum = Vec2::Zero();
    double total = 0.0;
    for (int k = offsets[v]; k < offsets[v + 1]; ++k) {
      sum += a[adjacency[k]] * uv[adjacency[k]];
      total += a[adjacency[k]];
    }
    if (!(total > 0.0)) continue;
    const Vec2 next = uv[v] + step * (sum / total - uv[v]);
    moved = std::max(moved, (next - uv[v]).norm());
    uv[v] = next;
  }
  return moved;
}

void triangle_adjacency(int num_vertices, std::span<const int> triangles, std::vector<int>& offsets,
                        std::vector<int>& adjacency) {
  // Per vertex: the other two corners of every triangle of its fan, sorted, repeats removed
  // (small sorts per vertex instead of one sort of all directed edges).
  std::vector<int> fan_off, fan;
  vertex_fans(num_vertices, triangles, fan_off, fan);
  offsets.assign(num_vertices + 1, 0);
  adjacency.clear();
  adjacency.reserve(triangles.size() + triangles.size() / 2);
  for (int v = 0; v < num_vertices; ++v) {
    const std::size_t start = adjacency.size();
    for (int k = fan_off[v]; k < fan_off[v + 1]; ++k) {
      const int* t = &triangles[3 * fan[k]];
      for (int c = 0; c < 3; ++c)
        if (t[c] == v) {
          adjacency.push_back(t[(c + 1) % 3]);
          adjacency.push_back(t[(c + 2) % 3]);
        }
    }
    std::sort(adjacency.begin() + std::ptrdiff_t(start), adjacency.end());
    adjacency.erase(std::unique(adjacency.begin() + std::ptrdiff_t(start), adjacency.end()),
                    adjacency.end());
    offsets[v + 1] = static_cast<int>(adjacency.size());
  }
}

void vertex_fans(int num_vertices, std::span<const int> triangles, std::vector<int>& offsets,
                 std::vector<int>& fans) {
  offsets.assign(num_vertices + 1, 0);
  for (int v : triangles) ++offsets[v + 1];
  for (int v = 0; v < num_vertices; ++v) offsets[v + 1] += offsets[v];
  fans.resize(triangles.size());
  std::vector<int> fill(offsets.begin(), offsets.end() - 1);
  for (std::size_t c = 0; c < triangles.size(); ++c) fans[fill[triangles[c]]++] = int(c / 3);
}

double diameter(std::span<const Vec2> uv) {
  if (uv.empty()) return 0.0;
  Vec2 lo = uv[0], hi = uv[0];
  for (const Vec2& p : uv) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

}  // namespace mercator::remesh_detail
