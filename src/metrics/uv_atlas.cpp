// Seam-aware atlas metrics: charts from equal corner UVs, exact overlap tests on a uniform grid,
// coverage by rasterization, area-weighted E_2 statistics (thesis eq. 1.23, Cor. 1.4).
#include <mercator/metrics/uv_atlas.hpp>

#include <mercator/error.hpp>
#include <mercator/metrics/distortion.hpp>

#include "core/orientation.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

namespace mercator {

namespace {

using CornerUv = std::vector<std::array<Vec2, 3>>;

// Orientation of (a, b, c): the filtered determinant (core/orientation.hpp), else 0 for two equal
// points, else CGAL's exact predicate.
int orientation_sign(const Vec2& a, const Vec2& b, const Vec2& c) {
  if (const int s = core_detail::orientation_filtered(a, b, c); s != 0) return s;
  if (c == a || c == b || a == b) return 0;  // corners that faces share: no exact arithmetic
  return core_detail::orientation_exact(a, b, c);
}

// The mesh as flat arrays: corner 3f+k is the k-th vertex of face f; edge 3f+k runs from corner
// k to corner k+1 of f and `across` names the corner 3g+j whose edge is its opposite (-1: border).
struct Corners {
  int faces = 0;
  std::vector<int> vertex;  // 3F
  std::vector<int> across;  // 3F
  std::vector<Vec3> position;
};

Corners corners_of(const SurfaceMesh& mesh) {
  if (mesh.has_garbage())
    throw InputError("measure_uv_atlas: the mesh has removed elements; call collect_garbage()");
  Corners c;
  c.faces = static_cast<int>(mesh.number_of_faces());
  c.vertex.resize(3 * std::size_t(c.faces));
  c.across.assign(3 * std::size_t(c.faces), -1);
  std::vector<int> corner_of_halfedge(mesh.number_of_halfedges(), -1);
  for (const Face f : mesh.faces()) {
    Halfedge h = mesh.halfedge(f);
    for (int k = 0; k < 3; ++k, h = mesh.next(h)) {
      if (k > 0 && h == mesh.halfedge(f)) break;
      const std::size_t i = 3 * std::size_t(f.idx()) + k;
      c.vertex[i] = static_cast<int>(mesh.source(h).idx());
      corner_of_halfedge[h.idx()] = static_cast<int>(i);
    }
    if (h != mesh.halfedge(f))
      throw InputError("measure_uv_atlas: face " + std::to_string(f.idx()) +
                       " is not a triangle; triangulate the mesh first");
  }
  for (const Face f : mesh.faces()) {
    Halfedge h = mesh.halfedge(f);
    for (int k = 0; k < 3; ++k, h = mesh.next(h)) {
      const Halfedge o = mesh.opposite(h);
      if (!mesh.is_border(o)) c.across[3 * std::size_t(f.idx()) + k] = corner_of_halfedge[o.idx()];
    }
  }
  c.position.reserve(mesh.number_of_vertices());
  for (const Vertex v : mesh.vertices()) {
    const Point3& p = mesh.point(v);
    c.position.emplace_back(p.x(), p.y(), p.z());
  }
  return c;
}

void check_input(const Corners& c, const CornerUv& uv, const UvAtlasOptions& options) {
  if (uv.size() != std::size_t(c.faces))
    throw InputError("measure_uv_atlas: " + std::to_string(uv.size()) + " corner uv triples for " +
                     std::to_string(c.faces) + " faces; give one per face");
  if (options.resolution < 1 || options.resolution > 16384)
    throw InputError("measure_uv_atlas: resolution " + std::to_string(options.resolution) +
                     " is out of range; use 1 .. 16384");
  for (std::size_t f = 0; f < uv.size(); ++f)
    for (const Vec2& u : uv[f])
      if (!std::isfinite(u.x()) || !std::isfinite(u.y()))
        throw InputError("measure_uv_atlas: face " + std::to_string(f) +
                         " has a non-finite uv; fix the texture coordinates");
}

int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

// Edge 3f+k is glued to its opposite when both ends carry equal uv on the two sides.
bool glued(const Corners& c, const CornerUv& uv, int edge) {
  const int other = c.across[edge];
  if (other < 0) return false;
  const int f = edge / 3, k = edge % 3, g = other / 3, j = other % 3;
  return uv[f][k] == uv[g][(j + 1) % 3] && uv[f][(k + 1) % 3] == uv[g][j];
}

// Charts numbered 0.. in the order of their first face.
int label_charts(const Corners& c, const CornerUv& uv, std::vector<int>& chart_of_face) {
  std::vector<int> parent(c.faces);
  std::iota(parent.begin(), parent.end(), 0);
  for (int e = 0; e < 3 * c.faces; ++e) {
    if (!glued(c, uv, e)) continue;
    const int a = find_root(parent, e / 3), b = find_root(parent, c.across[e] / 3);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  chart_of_face.assign(c.faces, -1);
  std::vector<int> id_of_root(c.faces, -1);
  int charts = 0;
  for (int f = 0; f < c.faces; ++f) {
    const int r = find_root(parent, f);
    if (id_of_root[r] < 0) id_of_root[r] = charts++;
    chart_of_face[f] = id_of_root[r];
  }
  return charts;
}

// ------------------------------------------------------------------ exact overlap of triangles

// Counter-clockwise copy of a non-degenerate triangle.
std::array<Vec2, 3> ccw(const std::array<Vec2, 3>& t, int sign) {
  return sign > 0 ? t : std::array<Vec2, 3>{t[0], t[2], t[1]};
}

// Some edge line of `a` (counter-clockwise) has all of `b` on its closed right side.
bool separated_by_edge_of(const std::array<Vec2, 3>& a, const std::array<Vec2, 3>& b) {
  for (int k = 0; k < 3; ++k) {
    const Vec2 &p = a[k], &q = a[(k + 1) % 3];
    if (orientation_sign(p, q, b[0]) <= 0 && orientation_sign(p, q, b[1]) <= 0 &&
        orientation_sign(p, q, b[2]) <= 0)
      return true;
  }
  return false;
}

// Interiors intersect: no edge line weakly separates the two convex triangles.
bool interiors_overlap(const std::array<Vec2, 3>& a, const std::array<Vec2, 3>& b) {
  return !separated_by_edge_of(a, b) && !separated_by_edge_of(b, a);
}

struct Box {
  double x0, y0, x1, y1;
};

Box box_of(const std::array<Vec2, 3>& t) {
  return {std::min({t[0].x(), t[1].x(), t[2].x()}), std::min({t[0].y(), t[1].y(), t[2].y()}),
          std::max({t[0].x(), t[1].x(), t[2].x()}), std::max({t[0].y(), t[1].y(), t[2].y()})};
}

// A uniform grid over the boxes of the triangles, in CSR form.
struct Grid {
  double x0 = 0, y0 = 0, cell_w = 1, cell_h = 1;
  int nx = 1, ny = 1;
  std::vector<int> offsets, items;
  [[nodiscard]] int cx(double x) const {
    return std::clamp(static_cast<int>(std::floor((x - x0) / cell_w)), 0, nx - 1);
  }
  [[nodiscard]] int cy(double y) const {
    return std::clamp(static_cast<int>(std::floor((y - y0) / cell_h)), 0, ny - 1);
  }
};

std::size_t grid_entries(const Grid& g, const std::vector<Box>& boxes) {
  std::size_t n = 0;
  for (const Box& b : boxes)
    n += std::size_t(g.cx(b.x1) - g.cx(b.x0) + 1) * std::size_t(g.cy(b.y1) - g.cy(b.y0) + 1);
  return n;
}

// About one cell per triangle; coarser while huge triangles would fill too many cells.
Grid build_grid(const std::vector<Box>& boxes, const std::vector<int>& ids) {
  Grid g;
  if (ids.empty()) return g;
  double x0 = boxes[0].x0, y0 = boxes[0].y0, x1 = boxes[0].x1, y1 = boxes[0].y1;
  for (const Box& b : boxes) {
    x0 = std::min(x0, b.x0), y0 = std::min(y0, b.y0);
    x1 = std::max(x1, b.x1), y1 = std::max(y1, b.y1);
  }
  const double w = std::max(x1 - x0, 1e-300), h = std::max(y1 - y0, 1e-300);
  const double n = static_cast<double>(ids.size());
  const double side = std::sqrt(w * h / n);
  g.x0 = x0, g.y0 = y0;
  g.nx = static_cast<int>(std::clamp(std::ceil(w / side), 1.0, 4096.0));
  g.ny = static_cast<int>(std::clamp(std::ceil(h / side), 1.0, 4096.0));
  for (;;) {
    g.cell_w = w / g.nx, g.cell_h = h / g.ny;
    if ((g.nx == 1 && g.ny == 1) || grid_entries(g, boxes) <= 32 * ids.size() + 1024) break;
    g.nx = std::max(1, g.nx / 2), g.ny = std::max(1, g.ny / 2);
  }
  g.offsets.assign(std::size_t(g.nx) * g.ny + 1, 0);
  auto for_cells = [&](const Box& b, auto&& visit) {
    for (int j = g.cy(b.y0); j <= g.cy(b.y1); ++j)
      for (int i = g.cx(b.x0); i <= g.cx(b.x1); ++i) visit(std::size_t(j) * g.nx + i);
  };
  for (const Box& b : boxes) for_cells(b, [&](std::size_t cell) { ++g.offsets[cell + 1]; });
  std::partial_sum(g.offsets.begin(), g.offsets.end(), g.offsets.begin());
  g.items.resize(g.offsets.back());
  std::vector<int> fill(g.offsets.begin(), g.offsets.end() - 1);
  for (std::size_t t = 0; t < boxes.size(); ++t)
    for_cells(boxes[t], [&](std::size_t cell) { g.items[fill[cell]++] = static_cast<int>(t); });
  return g;
}

// Every pair (face, face) of overlapping uv triangles, each once, smaller face first, sorted.
std::vector<std::pair<int, int>> overlapping_pairs(const CornerUv& uv,
                                                   const std::vector<int>& orientation) {
  std::vector<int> ids;  // non-degenerate faces
  for (int f = 0; f < static_cast<int>(uv.size()); ++f)
    if (orientation[f] != 0) ids.push_back(f);
  std::vector<Box> boxes;
  boxes.reserve(ids.size());
  for (const int f : ids) boxes.push_back(box_of(uv[f]));
  const Grid g = build_grid(boxes, ids);
  tbb::enumerable_thread_specific<std::vector<std::pair<int, int>>> found;
  const int cells = g.nx * g.ny;
  tbb::parallel_for(0, ids.empty() ? 0 : cells, [&](int cell) {
    const int ci = cell % g.nx, cj = cell / g.nx;
    auto& out = found.local();
    for (int s = g.offsets[cell]; s < g.offsets[cell + 1]; ++s) {
      for (int t = s + 1; t < g.offsets[cell + 1]; ++t) {
        const int a = g.items[s], b = g.items[t];
        const Box &ba = boxes[a], &bb = boxes[b];
        const double lx = std::max(ba.x0, bb.x0), ly = std::max(ba.y0, bb.y0);
        if (lx >= std::min(ba.x1, bb.x1) || ly >= std::min(ba.y1, bb.y1)) continue;
        if (g.cx(lx) != ci || g.cy(ly) != cj) continue;  // the pair's one cell
        const int fa = ids[a], fb = ids[b];
        if (interiors_overlap(ccw(uv[fa], orientation[fa]), ccw(uv[fb], orientation[fb])))
          out.emplace_back(std::min(fa, fb), std::max(fa, fb));
      }
    }
  });
  std::vector<std::pair<int, int>> pairs;
  for (const auto& local : found) pairs.insert(pairs.end(), local.begin(), local.end());
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

// ------------------------------------------------------------------------------ coverage

// Share of the pixel centres of [0,1]^2 inside some closed uv triangle. Along a pixel row the
// side of a triangle's edge changes once (the orientation is affine in x), so the centres inside
// are one run: per edge its end near the edge's crossing of the row, confirmed or moved by the
// exact orientation of the centres at the end; the run's pixels are then set without tests.
double coverage_of(const CornerUv& uv, const std::vector<int>& orientation, int resolution) {
  const int n = resolution;
  std::vector<std::uint8_t> covered(std::size_t(n) * n, 0);
  auto centre = [n](int i) { return (i + 0.5) / n; };
  // The first and last pixel centre at or after / before v, clamped in double before the
  // conversion (a far corner's v * n may not fit an int).
  auto first_pixel = [n](double v) {
    return static_cast<int>(std::clamp(std::ceil(v * n - 0.5), 0.0, double(n)));
  };
  auto last_pixel = [n](double v) {
    return static_cast<int>(std::clamp(std::floor(v * n - 0.5), -1.0, double(n - 1)));
  };
  // Column v (a whole number) clamped to [lo, hi]; NaN gives lo.
  auto column = [](double v, int lo, int hi) {
    return v >= hi ? hi : v > lo ? static_cast<int>(v) : lo;
  };
  for (std::size_t f = 0; f < uv.size(); ++f) {
    if (orientation[f] == 0) continue;
    const std::array<Vec2, 3> t = ccw(uv[f], orientation[f]);
    const Box b = box_of(t);
    for (int j = first_pixel(b.y0); j <= last_pixel(b.y1); ++j) {
      const double y = centre(j);
      int lo = first_pixel(b.x0), hi = last_pixel(b.x1);  // the run so far
      for (int k = 0; k < 3 && lo <= hi; ++k) {
        const Vec2 &p = t[k], &q = t[(k + 1) % 3];
        auto inside = [&](int i) { return orientation_sign(p, q, Vec2(centre(i), y)) >= 0; };
        if (p.y() == q.y()) {  // the same side all along the row
          if (!inside(lo)) hi = lo - 1;
          continue;
        }
        const double x = (p.x() + (q.x() - p.x()) * (y - p.y()) / (q.y() - p.y())) * n - 0.5;
        if (p.y() > q.y()) {  // inside from the crossing on: the first such centre, or hi + 1
          int i = column(std::ceil(x), lo, hi + 1);
          while (i > lo && inside(i - 1)) --i;
          while (i <= hi && !inside(i)) ++i;
          lo = i;
        } else {  // inside up to the crossing: the last such centre, or lo - 1
          int i = column(std::floor(x), lo - 1, hi);
          while (i < hi && inside(i + 1)) ++i;
          while (i >= lo && !inside(i)) --i;
          hi = i;
        }
      }
      if (lo <= hi) std::fill_n(covered.begin() + std::ptrdiff_t(j) * n + lo, hi - lo + 1, 1);
    }
  }
  const std::size_t count = std::count(covered.begin(), covered.end(), std::uint8_t{1});
  return static_cast<double>(count) / (double(n) * n);
}

// ------------------------------------------------------------------ distortion statistics

// The smallest value whose cumulative weight reaches `share` of the total.
double weighted_quantile(std::vector<std::pair<double, double>> value_weight, double share) {
  if (value_weight.empty()) return 0.0;
  std::sort(value_weight.begin(), value_weight.end());
  double total = 0.0;
  for (const auto& vw : value_weight) total += vw.second;
  double sum = 0.0;
  for (const auto& [value, weight] : value_weight) {
    sum += weight;
    if (sum >= share * total) return value;
  }
  return value_weight.back().first;
}

struct FaceAreas {
  std::vector<double> area_3d, area_uv;  // A_f, |a_f|
  std::vector<double> mips;              // E_2, NaN when not measured
};

FaceAreas face_areas(const Corners& c, const CornerUv& uv, const std::vector<int>& orientation) {
  FaceAreas a;
  a.area_3d.resize(c.faces), a.area_uv.resize(c.faces), a.mips.resize(c.faces);
  tbb::parallel_for(0, c.faces, [&](int f) {
    std::array<Vec2, 3> u = uv[f];
    if (orientation[f] < 0)
      for (Vec2& p : u) p.x() = -p.x();  // mirror image: E_2 with |a_f| (header)
    const int* v = &c.vertex[3 * std::size_t(f)];
    const TriangleDistortion t =
        triangle_distortion(c.position[v[0]], c.position[v[1]], c.position[v[2]], u[0], u[1], u[2]);
    a.area_3d[f] = t.area_3d;
    a.area_uv[f] = std::abs(t.area_uv);
    const bool measured = orientation[f] != 0 && t.area_3d > 0.0 && t.area_uv > 0.0;
    a.mips[f] = measured ? t.mips() : std::numeric_limits<double>::quiet_NaN();
  });
  return a;
}

void energy_statistics(const FaceAreas& a, UvAtlasMetrics& m) {
  double sum_3d = 0.0, sum_uv = 0.0, weighted = 0.0;
  std::vector<std::pair<double, double>> energy;
  for (std::size_t f = 0; f < a.mips.size(); ++f) {
    if (std::isnan(a.mips[f])) continue;
    sum_3d += a.area_3d[f], sum_uv += a.area_uv[f];
    weighted += a.area_3d[f] * a.mips[f];
    energy.emplace_back(a.mips[f], a.area_3d[f]);
    m.mips_energy_max = std::max(m.mips_energy_max, a.mips[f]);
  }
  m.per_face_mips = a.mips;
  m.per_face_area_ratio.assign(a.mips.size(), std::numeric_limits<double>::quiet_NaN());
  if (energy.empty()) return;
  m.mips_energy_mean = weighted / sum_3d;
  m.mips_energy_p99 = weighted_quantile(std::move(energy), 0.99);
  std::vector<std::pair<double, double>> area;
  for (std::size_t f = 0; f < a.mips.size(); ++f) {
    if (std::isnan(a.mips[f])) continue;
    const double r = (a.area_uv[f] / sum_uv) / (a.area_3d[f] / sum_3d);
    area.emplace_back(std::max(r, 1.0 / r), a.area_3d[f]);
  }
  m.area_distortion_p99 = weighted_quantile(std::move(area), 0.99);
  for (std::size_t f = 0; f < a.mips.size(); ++f)
    if (!std::isnan(a.mips[f]))
      m.per_face_area_ratio[f] = (a.area_uv[f] / sum_uv) / (a.area_3d[f] / sum_3d);
}

double density_spread(const FaceAreas& a, const std::vector<int>& chart_of_face, int charts) {
  std::vector<double> uv(charts, 0.0), surface(charts, 0.0);
  for (std::size_t f = 0; f < a.mips.size(); ++f) {
    if (std::isnan(a.mips[f])) continue;
    uv[chart_of_face[f]] += a.area_uv[f];
    surface[chart_of_face[f]] += a.area_3d[f];
  }
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (int c = 0; c < charts; ++c) {
    if (!(surface[c] > 0.0)) continue;
    lo = std::min(lo, uv[c] / surface[c]);
    hi = std::max(hi, uv[c] / surface[c]);
  }
  return hi > 0.0 ? hi / lo - 1.0 : 0.0;
}

void seam_statistics(const Corners& c, const CornerUv& uv, UvAtlasMetrics& m) {
  double seam = 0.0, total = 0.0;
  for (int e = 0; e < 3 * c.faces; ++e) {
    if (c.across[e] >= 0 && c.across[e] < e) continue;  // each interior edge once
    const int f = e / 3, k = e % 3;
    const double length =
        (c.position[c.vertex[3 * f + (k + 1) % 3]] - c.position[c.vertex[3 * f + k]]).norm();
    total += length;
    if (c.across[e] >= 0 && !glued(c, uv, e)) {
      seam += length;
      ++m.seam_edges;
    }
  }
  m.seam_length_ratio = total > 0.0 ? seam / total : 0.0;
}

bool outside_unit_square(const std::array<Vec2, 3>& t) {
  for (const Vec2& u : t)
    if (u.x() < 0.0 || u.x() > 1.0 || u.y() < 0.0 || u.y() > 1.0) return true;
  return false;
}

}  // namespace

UvAtlasMetrics measure_uv_atlas(const SurfaceMesh& mesh, const CornerUv& corner_uv,
                                const UvAtlasOptions& options) {
  const Corners c = corners_of(mesh);
  check_input(c, corner_uv, options);
  UvAtlasMetrics m;
  m.charts = label_charts(c, corner_uv, m.chart_of_face);

  std::vector<int> orientation(c.faces);
  std::vector<double> chart_area(m.charts, 0.0);
  for (int f = 0; f < c.faces; ++f) {
    const auto& t = corner_uv[f];
    orientation[f] = orientation_sign(t[0], t[1], t[2]);
    chart_area[m.chart_of_face[f]] +=
        0.5 * ((t[1] - t[0]).x() * (t[2] - t[0]).y() - (t[1] - t[0]).y() * (t[2] - t[0]).x());
    m.faces_outside_unit_square += outside_unit_square(t) ? 1 : 0;
  }
  for (const double a : chart_area) m.mirrored_charts += a < 0.0 ? 1 : 0;
  for (int f = 0; f < c.faces; ++f) {
    const int chart_sign = chart_area[m.chart_of_face[f]] < 0.0 ? -1 : 1;
    if (orientation[f] == 0) ++m.degenerate_uv_faces;
    if (orientation[f] != chart_sign) m.flipped_face_ids.push_back(f);
  }
  m.flipped_triangles = static_cast<int>(m.flipped_face_ids.size());

  std::vector<std::pair<int, int>> chart_pairs;
  std::vector<char> folded(c.faces, 0);
  for (const auto& [a, b] : overlapping_pairs(corner_uv, orientation)) {
    const int ca = m.chart_of_face[a], cb = m.chart_of_face[b];
    if (ca == cb) {
      folded[a] = folded[b] = 1;
    } else {
      chart_pairs.emplace_back(std::min(ca, cb), std::max(ca, cb));
    }
  }
  std::sort(chart_pairs.begin(), chart_pairs.end());
  m.overlapping_charts =
      static_cast<int>(std::unique(chart_pairs.begin(), chart_pairs.end()) - chart_pairs.begin());
  for (int f = 0; f < c.faces; ++f)
    if (folded[f]) m.folded_face_ids.push_back(f);
  m.folded_faces = static_cast<int>(m.folded_face_ids.size());

  m.coverage = coverage_of(corner_uv, orientation, options.resolution);
  const FaceAreas areas = face_areas(c, corner_uv, orientation);
  energy_statistics(areas, m);
  m.texel_density_spread = density_spread(areas, m.chart_of_face, m.charts);
  seam_statistics(c, corner_uv, m);
  return m;
}

CornerUv corner_uv_of(const SurfaceMesh& mesh, const std::vector<Vec2>& uv) {
  if (uv.size() != mesh.number_of_vertices())
    throw InputError("corner_uv_of: " + std::to_string(uv.size()) + " uv points for " +
                     std::to_string(mesh.number_of_vertices()) + " vertices; give one per vertex");
  CornerUv out;
  out.reserve(mesh.number_of_faces());
  for (const Face f : mesh.faces()) {
    std::array<Vec2, 3> t{};
    Halfedge h = mesh.halfedge(f);
    for (int k = 0; k < 3; ++k, h = mesh.next(h)) t[k] = uv[mesh.source(h).idx()];
    out.push_back(t);
  }
  return out;
}

}  // namespace mercator
