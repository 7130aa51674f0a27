// The subdivision remesh relaxed on the input surface: the area weights (3.2), scaled by the
// curvature density, applied to the lifted vertices themselves instead of their parameter points
// (thesis 3.2.2 measures the weights on the surface T; here the vertices also move on T), so that
// the distortion of a patch map near its base paths does not reach the remesh.
#include <mercator/core/topology.hpp>

#include "remesh/detail/disc.hpp"
#include "remesh/detail/surface_relax.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>

namespace mercator::remesh_detail {

namespace {

double corner_angle(const Vec3& p, const Vec3& q, const Vec3& r) {
  const Vec3 a = q - p, b = r - p;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Barycentric coordinates of q (on triangle f of `flat`, or near it) in that triangle.
Vec3 barycentric(const FlatMesh& flat, int f, const Vec3& q) {
  const Vec3 a = flat.position(flat.triangles[3 * f]), b = flat.position(flat.triangles[3 * f + 1]),
             c = flat.position(flat.triangles[3 * f + 2]);
  const Vec3 n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (!(n2 > 0.0)) return Vec3(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0);
  const double u = (c - b).cross(q - b).dot(n) / n2, v = (a - c).cross(q - c).dot(n) / n2;
  return Vec3(u, v, 1.0 - u - v);
}

std::vector<Vec3> vertex_positions(const FlatMesh& flat) {
  std::vector<Vec3> p(flat.num_vertices);
  for (int v = 0; v < flat.num_vertices; ++v) p[v] = flat.position(v);
  return p;
}

// Area-weighted vertex normals of the remesh.
std::vector<Vec3> vertex_normals(const std::vector<Vec3>& p, const std::vector<int>& tris) {
  std::vector<Vec3> n(p.size(), Vec3::Zero());
  for (std::size_t f = 0; f * 3 < tris.size(); ++f) {
    const int* v = &tris[3 * f];
    const Vec3 nf = (p[v[1]] - p[v[0]]).cross(p[v[2]] - p[v[0]]);
    for (int k = 0; k < 3; ++k) n[v[k]] += nf;
  }
  for (Vec3& x : n)
    if (x.squaredNorm() > 0.0) x.normalize();
  return n;
}

// Per face of `mesh` (FlatMesh order) and corner k: the face across the edge opposite corner k,
// or -1 on the boundary.
std::vector<std::array<int, 3>> face_neighbours(const SurfaceMesh& mesh) {
  std::vector<std::array<int, 3>> n(mesh.number_of_faces(), {-1, -1, -1});
  for (Face f : mesh.faces()) {
    const Halfedge h = mesh.halfedge(f);
    const Halfedge across[3] = {mesh.next(h), mesh.prev(h), h};
    for (int k = 0; k < 3; ++k) {
      const Face g = mesh.face(mesh.opposite(across[k]));
      if (g != SurfaceMesh::null_face()) n[f.idx()][k] = static_cast<int>(g.idx());
    }
  }
  return n;
}

// The closest point to p on the input, found by walking from face `face` to neighbouring faces
// while the distance drops (a local descent: the point stays on the sheet of the surface it
// started on, where a global closest point could jump across a thin gap such as a mouth).
struct SurfaceWalk {
  const FlatMesh& flat;
  const std::vector<std::array<int, 3>>& neighbours;
  Vec3 on_face(int f, const Vec3& p) const {
    return closest_on_triangle(p, flat.position(flat.triangles[3 * f]),
                               flat.position(flat.triangles[3 * f + 1]),
                               flat.position(flat.triangles[3 * f + 2]));
  }
  Vec3 project(const Vec3& p, int& face) const {
    Vec3 best = on_face(face, p);
    double best_d = (best - p).squaredNorm();
    for (int step = 0; step < 256; ++step) {
      int next = -1;
      for (int g : neighbours[face]) {
        if (g < 0) continue;
        const Vec3 q = on_face(g, p);
        const double d = (q - p).squaredNorm();
        if (d < best_d * (1.0 - 1e-12)) {
          best_d = d;
          best = q;
          next = g;
        }
      }
      if (next < 0) break;
      face = next;
    }
    return best;
  }
};

}  // namespace

double mean_edge_length(const std::vector<Vec3>& points, const std::vector<int>& tris) {
  double h = 0.0;
  for (std::size_t f = 0; f * 3 < tris.size(); ++f)
    h += (points[tris[3 * f]] - points[tris[3 * f + 1]]).norm();
  return tris.empty() ? 0.0 : h / double(tris.size() / 3);
}

// The closest point to p of triangle (a, b, c) (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + d1 / (d1 - d3) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Cubes wider than this many cells are not scanned cell by cell (a point far outside the grid).
constexpr double kMaxCellsPerSide = 1 << 20;
// A triangle whose box spans more cells per side than this goes to the large list.
constexpr long long kMaxTriangleCells = 8;

namespace {

// Cell coordinates, clamped so that the cast stays defined (callers bound the cell count).
Eigen::Array3d cell_floor(const Eigen::Array3d& x, double inv_cell) {
  constexpr double kLimit = 4e18;
  return (x * inv_cell).floor().max(-kLimit).min(kLimit);
}

// The cell: the mean edge length, widened where more than 16 + sqrt(n) triangles would span
// more than kMaxTriangleCells cells per side (they go to the large list that every query scans).
double hash_cell(const std::vector<Vec3>& points, const std::vector<int>& tris) {
  const double mean = mean_edge_length(points, tris);
  std::vector<double> sides;
  sides.reserve(tris.size() / 3);
  for (std::size_t t = 0; 3 * t < tris.size(); ++t) {
    Eigen::AlignedBox3d b(points[tris[3 * t]]);
    b.extend(points[tris[3 * t + 1]]);
    b.extend(points[tris[3 * t + 2]]);
    const double side = b.sizes().maxCoeff();
    if (std::isfinite(side)) sides.push_back(side);
  }
  const auto allowed = static_cast<std::size_t>(16.0 + std::sqrt(double(sides.size())));
  if (sides.size() <= allowed) return mean;
  const auto at = sides.end() - static_cast<std::ptrdiff_t>(allowed) - 1;
  std::nth_element(sides.begin(), at, sides.end());  // all but `allowed` are no wider than *at
  return std::max(mean, *at / double(kMaxTriangleCells - 1));
}

}  // namespace

TriangleHash::TriangleHash(const std::vector<Vec3>& points, const std::vector<int>& tris)
    : points_(points), tris_(tris) {
  const std::size_t nt = tris.size() / 3;
  Eigen::AlignedBox3d box;
  for (int v : tris) box.extend(points[v]);
  extent_ = nt > 0 ? box.diagonal().norm() : 0.0;
  const double cell = hash_cell(points, tris);
  inv_cell_ = cell > 0.0 ? 1.0 / cell : extent_ > 0.0 ? 1.0 / extent_ : 1.0;
  std::size_t size = 1;
  while (size < 2 * nt) size <<= 1;
  mask_ = size - 1;
  // Both passes visit each triangle's cells: count per bucket, then fill (CSR).
  const auto for_cells = [&](std::size_t t, const auto& visit) {
    Eigen::AlignedBox3d b(points[tris[3 * t]]);
    b.extend(points[tris[3 * t + 1]]);
    b.extend(points[tris[3 * t + 2]]);
    if (!b.min().allFinite() || !b.max().allFinite()) return;  // found by closest's full scan
    const Eigen::Array3d lo = cell_floor(b.min().array(), inv_cell_);
    const Eigen::Array3d hi = cell_floor(b.max().array(), inv_cell_);
    if ((hi - lo).maxCoeff() >= double(kMaxTriangleCells)) return;  // in large_
    for (auto i = static_cast<long long>(lo.x()); i <= static_cast<long long>(hi.x()); ++i)
      for (auto j = static_cast<long long>(lo.y()); j <= static_cast<long long>(hi.y()); ++j)
        for (auto k = static_cast<long long>(lo.z()); k <= static_cast<long long>(hi.z()); ++k)
          visit(bucket(i, j, k));
  };
  offsets_.assign(size + 1, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    bool bucketed = false;
    for_cells(t, [&](std::size_t b) {
      ++offsets_[b + 1];
      bucketed = true;
    });
    if (!bucketed) large_.push_back(static_cast<int>(t));  // non-finite ones too: never missed
  }
  for (std::size_t b = 0; b < size; ++b) offsets_[b + 1] += offsets_[b];
  triangles_.resize(offsets_[size]);
  std::vector<std::size_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (std::size_t t = 0; t < nt; ++t)
    for_cells(t, [&](std::size_t b) { triangles_[fill[b]++] = static_cast<int>(t); });
}

std::size_t TriangleHash::bucket(long long i, long long j, long long k) const {
  const std::uint64_t h = (static_cast<std::uint64_t>(i) * 73856093u) ^
                          (static_cast<std::uint64_t>(j) * 19349663u) ^
                          (static_cast<std::uint64_t>(k) * 83492791u);
  return static_cast<std::size_t>(h) & mask_;
}

double TriangleHash::squared_distance(int t, const Vec3& p) const {
  const int* v = &tris_[3 * t];
  return (closest_on_triangle(p, points_[v[0]], points_[v[1]], points_[v[2]]) - p).squaredNorm();
}

void TriangleHash::scan(const Vec3& p, double r, double stop2, int& best, double& best2) const {
  const auto consider = [&](int t) {
    const double d2 = squared_distance(t, p);
    if (d2 < best2) {
      best2 = d2;
      best = t;
    }
    return best2 <= stop2;
  };
  for (int t : large_)
    if (consider(t)) return;
  const Eigen::Array3d lo = cell_floor(p.array() - r, inv_cell_);
  const Eigen::Array3d hi = cell_floor(p.array() + r, inv_cell_);
  for (auto i = static_cast<long long>(lo.x()); i <= static_cast<long long>(hi.x()); ++i)
    for (auto j = static_cast<long long>(lo.y()); j <= static_cast<long long>(hi.y()); ++j)
      for (auto k = static_cast<long long>(lo.z()); k <= static_cast<long long>(hi.z()); ++k) {
        const std::size_t b = bucket(i, j, k);
        for (std::size_t e = offsets_[b]; e < offsets_[b + 1]; ++e)
          if (consider(triangles_[e])) return;
      }
}

int TriangleHash::any_within(const Vec3& p, double r) const {
  int best = -1;
  double best2 = std::numeric_limits<double>::infinity();
  if (!p.allFinite()) return -1;
  const double side = 2.0 * r * inv_cell_ + 2.0;
  if (side * side * side > static_cast<double>(tris_.size() / 3) || side > kMaxCellsPerSide) {
    const auto [t, d] = closest(p);  // a cube of more cells than triangles
    return d <= r ? t : -1;
  }
  scan(p, r, r * r, best, best2);
  return best2 <= r * r ? best : -1;
}

std::pair<int, double> TriangleHash::closest(const Vec3& p) const {
  int best = -1;
  double best2 = std::numeric_limits<double>::infinity();
  // A triangle closer than r meets the cube of half side r around p, so a best within r is the
  // closest; otherwise the cube doubles (from a quarter cell: most queries lie on or next to the
  // triangles), up to a full scan where it would visit more cells than
  // there are triangles.
  const double nt = static_cast<double>(tris_.size() / 3);
  for (double r = 0.25 / inv_cell_; p.allFinite(); r *= 2.0) {
    const double side = 2.0 * r * inv_cell_ + 2.0;
    if (side * side * side > nt || side > kMaxCellsPerSide) break;
    scan(p, r, -1.0, best, best2);
    if (best >= 0 && best2 <= r * r) return {best, std::sqrt(best2)};
  }
  for (std::size_t t = 0; t < tris_.size() / 3; ++t) {
    const double d2 = squared_distance(static_cast<int>(t), p);
    if (d2 < best2 || best < 0) {
      best2 = d2;
      best = static_cast<int>(t);
    }
  }
  return {best, std::sqrt(best2)};
}

std::vector<double> curvature_density(const FlatMesh& flat, const std::vector<Vec3>& positions,
                                      double beta) {
  const int n = flat.num_vertices;
  const std::vector<Vec3> normal = vertex_normals(positions, flat.triangles);
  std::vector<double> kappa(n, 0.0);
  double mean = 0.0;
  for (int v = 0; v < n; ++v) {
    for (int k = flat.adjacency_offsets[v]; k < flat.adjacency_offsets[v + 1]; ++k) {
      const int w = flat.adjacency[k];
      const double len = (positions[w] - positions[v]).norm();
      if (len > 0.0)
        kappa[v] =
            std::max(kappa[v],
                     std::atan2(normal[v].cross(normal[w]).norm(), normal[v].dot(normal[w])) / len);
    }
    mean += kappa[v] / n;
  }
  // A surface that turns by less than a radian over its diagonal counts as flat: the floor keeps
  // rounding noise on a plane from becoming the density.
  Eigen::AlignedBox3d box;
  for (const Vec3& p : positions) box.extend(p);
  mean = std::max(mean, n > 0 ? 1.0 / std::max(box.diagonal().norm(), 1e-300) : 1.0);
  for (double& k : kappa) k = 1.0 + beta * k / mean;
  return kappa;
}

std::vector<double> fan_areas(const std::vector<Vec3>& p, const std::vector<int>& tris,
                              const std::vector<std::uint8_t>& on_boundary) {
  std::vector<double> area(p.size(), 0.0), angle(p.size(), 0.0);
  for (std::size_t f = 0; f * 3 < tris.size(); ++f) {
    const int* v = &tris[3 * f];
    const double a = 0.5 * (p[v[1]] - p[v[0]]).cross(p[v[2]] - p[v[0]]).norm();
    for (int k = 0; k < 3; ++k) {
      area[v[k]] += a;
      if (on_boundary[v[k]])
        angle[v[k]] += corner_angle(p[v[k]], p[v[(k + 1) % 3]], p[v[(k + 2) % 3]]);
    }
  }
  for (std::size_t u = 0; u < p.size(); ++u)
    if (on_boundary[u] && angle[u] > 0.0) area[u] *= 2.0 * std::numbers::pi / angle[u];
  return area;
}

struct SurfaceRelaxer::Impl {
  Impl(const SurfaceMesh& input_mesh, const std::vector<int>& triangles, int num_vertices,
       double beta)
      : input(input_mesh),
        tris(triangles),
        flat(flatten(input_mesh)),
        positions(vertex_positions(flat)),
        hash(positions, flat.triangles),
        neighbours(face_neighbours(input_mesh)),
        walk{flat, neighbours},
        face(num_vertices, -1),
        density(num_vertices, 1.0),
        diag(bounding_box(input_mesh).diagonal()) {
    input_density = curvature_density(flat, positions, beta);
    triangle_adjacency(num_vertices, tris, off, adj);
    vertex_fans(num_vertices, tris, fan_off, fan);
  }

  // The input face closest to p.
  int input_face_at(const Vec3& p) const { return hash.closest(p).first; }

  // The input face under every remesh vertex with face -1, in breadth-first order over the
  // remesh: walked to from a located neighbour's face, where the walk ends on the surface (the
  // remesh vertices lie on it), else the closest face. A walk of a few faces replaces a global
  // query per vertex.
  void locate(const std::vector<Vec3>& points) {
    const int nv = static_cast<int>(points.size());
    const double on_surface = 1e-9 * diag;
    std::vector<int> queue;
    queue.reserve(nv);
    for (int v = 0; v < nv; ++v)
      if (face[v] >= 0) queue.push_back(v);
    std::size_t head = 0;
    for (int seed = 0; seed <= nv; ++seed) {
      for (; head < queue.size(); ++head) {
        const int v = queue[head];
        for (int k = off[v]; k < off[v + 1]; ++k) {
          const int w = adj[k];
          if (face[w] >= 0) continue;
          int f = face[v];
          const bool reached = (walk.project(points[w], f) - points[w]).norm() <= on_surface;
          face[w] = reached ? f : input_face_at(points[w]);
          set_density(w, points[w]);
          queue.push_back(w);
        }
      }
      // A remesh piece with no located vertex yet starts from its first vertex's closest face.
      while (seed < nv && face[seed] >= 0) ++seed;
      if (seed == nv) break;
      face[seed] = input_face_at(points[seed]);
      set_density(seed, points[seed]);
      queue.push_back(seed);
    }
  }

  // The curvature density of the input at v's point, interpolated over its input face.
  void set_density(int v, const Vec3& p) {
    const int f = face[v];
    const Vec3 b = barycentric(flat, f, p);
    density[v] = 0.0;
    for (int k = 0; k < 3; ++k) density[v] += b[k] * input_density[flat.triangles[3 * f + k]];
  }

  const SurfaceMesh& input;
  const std::vector<int>& tris;
  FlatMesh flat;
  std::vector<Vec3> positions;  // of the input's vertices
  TriangleHash hash;            // of the input's triangles
  std::vector<std::array<int, 3>> neighbours;
  SurfaceWalk walk;
  std::vector<double> input_density;
  std::vector<int> off, adj;      // remesh neighbours (CSR)
  std::vector<int> fan_off, fan;  // remesh triangles around each vertex (CSR)
  std::vector<int> face;          // per remesh vertex: its input face (-1: to locate)
  std::vector<double> density;    // per remesh vertex: set_density at its point
  double diag = 0.0;
};

SurfaceRelaxer::SurfaceRelaxer(const SurfaceMesh& input, const std::vector<int>& tris,
                               int num_vertices, double beta)
    : impl_(std::make_unique<Impl>(input, tris, num_vertices, beta)) {}

SurfaceRelaxer::~SurfaceRelaxer() = default;

double SurfaceRelaxer::relax(const SurfaceRelaxation& options,
                             const std::vector<std::uint8_t>& fixed, std::vector<Vec3>& points) {
  Impl& m = *impl_;
  const int nv = static_cast<int>(points.size());
  if (options.iterations <= 0 || nv == 0) return 0.0;
  m.locate(points);
  std::vector<std::uint8_t> on_boundary(nv, 0);  // a_w's rho_w (3.2); boundary vertices are fixed
  std::vector<Vec3> next = points;
  std::vector<double> step(nv, 0.0);
  for (int it = 0; it < options.iterations; ++it) {
    const std::vector<double> area = fan_areas(points, m.tris, on_boundary);
    const std::vector<Vec3> normal = vertex_normals(points, m.tris);
    tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const auto& range) {
      for (int v = range.begin(); v < range.end(); ++v) {
        if (fixed[v]) continue;
        Vec3 sum = Vec3::Zero();
        double total = 0.0;
        for (int k = m.off[v]; k < m.off[v + 1]; ++k) {
          const double w = area[m.adj[k]] * m.density[m.adj[k]];
          sum += w * points[m.adj[k]];
          total += w;
        }
        if (!(total > 0.0)) continue;
        Vec3 d = options.step * (sum / total - points[v]);
        d -= d.dot(normal[v]) * normal[v];
        next[v] = m.walk.project(points[v] + d, m.face[v]);
        step[v] = (next[v] - points[v]).norm();
      }
    });
    // Jacobi: every vertex moved from the same positions, so the steps ran in any order.
    tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const auto& range) {
      for (int v = range.begin(); v < range.end(); ++v)
        if (!fixed[v]) {
          points[v] = next[v];
          m.set_density(v, points[v]);
        }
    });
  }
  const double moved = *std::max_element(step.begin(), step.end());
  return m.diag > 0.0 ? moved / m.diag : moved;
}

int SurfaceRelaxer::snap(const SurfaceSnap& options, std::vector<std::uint8_t>& fixed,
                         std::vector<Vec3>& points) {
  Impl& m = *impl_;
  const std::vector<int>& tris = m.tris;
  const TriangleHash remesh(points, tris);
  struct Far {
    double distance;
    int triangle;  // the closest remesh triangle
    Vec3 target;
  };
  std::vector<Far> far;
  const auto add_if_far = [&](const Vec3& p) {
    if (remesh.any_within(p, options.threshold) >= 0) return;
    const auto [triangle, distance] = remesh.closest(p);
    if (triangle >= 0 && distance > options.threshold) far.push_back({distance, triangle, p});
  };
  const FlatMesh& in = m.flat;
  for (int u = 0; u < in.num_vertices; ++u) add_if_far(in.position(u));
  if (options.edge_midpoints)
    for (int u = 0; u < in.num_vertices; ++u)
      for (int k = in.adjacency_offsets[u]; k < in.adjacency_offsets[u + 1]; ++k)
        if (in.adjacency[k] > u) add_if_far(0.5 * (in.position(u) + in.position(in.adjacency[k])));
  std::stable_sort(far.begin(), far.end(),
                   [](const Far& a, const Far& b) { return a.distance > b.distance; });
  const auto fan_min_angle = [&](int v, const Vec3& q) {
    double smallest = std::numbers::pi;
    for (int k = m.fan_off[v]; k < m.fan_off[v + 1]; ++k) {
      const int* t = &tris[3 * m.fan[k]];
      const auto at = [&](int i) { return t[i] == v ? q : points[t[i]]; };
      for (int i = 0; i < 3; ++i)
        smallest = std::min(smallest, corner_angle(at(i), at((i + 1) % 3), at((i + 2) % 3)));
    }
    return smallest;
  };
  // The largest distance to the input of v's fan's edge midpoints and centroids with v at q.
  const auto fan_gap = [&](int v, const Vec3& q) {
    double gap = 0.0;
    for (int k = m.fan_off[v]; k < m.fan_off[v + 1]; ++k) {
      const int* t = &tris[3 * m.fan[k]];
      const auto at = [&](int i) { return t[i] == v ? q : points[t[i]]; };
      const Vec3 samples[4] = {0.5 * (at(0) + at(1)), 0.5 * (at(1) + at(2)), 0.5 * (at(2) + at(0)),
                               (at(0) + at(1) + at(2)) / 3.0};
      for (const Vec3& x : samples) gap = std::max(gap, m.hash.closest(x).second);
    }
    return gap;
  };
  const double min_angle = options.min_angle_degrees * std::numbers::pi / 180.0;
  const double min_turn_cos = std::cos(options.max_turn_degrees * std::numbers::pi / 180.0);
  // Moving v to q turns no triangle of its fan by more than max_turn_degrees and opens no angle
  // below min_angle (one already below may not get smaller).
  const auto keeps_fan = [&](int v, const Vec3& q) {
    for (int k = m.fan_off[v]; k < m.fan_off[v + 1]; ++k) {
      const int* t = &tris[3 * m.fan[k]];
      const auto at = [&](int i) { return t[i] == v ? q : points[t[i]]; };
      const Vec3 before = (points[t[1]] - points[t[0]]).cross(points[t[2]] - points[t[0]]);
      const Vec3 after = (at(1) - at(0)).cross(at(2) - at(0));
      if (!(after.dot(before) > min_turn_cos * after.norm() * before.norm())) return false;
    }
    if (fan_min_angle(v, q) < std::min(min_angle, fan_min_angle(v, points[v]))) return false;
    return !options.keep_gaps ||
           fan_gap(v, q) <= std::max(options.threshold, fan_gap(v, points[v]));
  };
  int moved = 0;
  for (const Far& f : far) {
    const Vec3& q = f.target;
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    const auto consider = [&](int v) {
      const double d = (points[v] - q).squaredNorm();
      if (!fixed[v] && d < best_d && keeps_fan(v, q)) {
        best = v;
        best_d = d;
      }
    };
    for (int c = 0; c < 3; ++c) {
      const int corner = tris[3 * f.triangle + c];
      for (int k = m.off[corner]; k < m.off[corner + 1]; ++k) {
        consider(m.adj[k]);
        for (int l = m.off[m.adj[k]]; l < m.off[m.adj[k] + 1]; ++l) consider(m.adj[l]);
      }
    }
    if (best < 0) continue;
    points[best] = q;
    fixed[best] = 1;
    m.face[best] = -1;  // relax locates it again
    ++moved;
  }
  return moved;
}

}  // namespace mercator::remesh_detail
