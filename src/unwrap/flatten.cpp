// Flattening one chart of unwrap(): the shape-preserving map onto a circle (thesis eq. 1.17,
// Thm. 1.1: one-to-one on a disc) as the start, free-boundary MIPS (thesis 1.3.2-1.3.3), then
// exact checks: no flipped face and a simple boundary, which together make the map one-to-one.
#include "unwrap/detail/unwrap_detail.hpp"

#include <mercator/error.hpp>
#include <mercator/param/linear.hpp>
#include <mercator/param/mips.hpp>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace mercator::unwrap_detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P2 = K::Point_2;

//! A chart's vertices numbered locally and its faces' corners in those numbers.
struct LocalMesh {
  std::vector<int> global;                  //!< local vertex -> mesh vertex
  std::vector<std::array<int, 3>> corners;  //!< per chart face, local vertex ids
};

LocalMesh number_vertices(const FaceGraph& g, const std::vector<int>& faces) {
  LocalMesh local;
  ScratchIndex id(g.num_vertices);
  local.corners.resize(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const int v = g.tri[3 * faces[i] + k];
      if (id.get(v) < 0) {
        id.set(v, static_cast<int>(local.global.size()));
        local.global.push_back(v);
      }
      local.corners[i][k] = id.get(v);
    }
  return local;
}

//! The chart as a SurfaceMesh for MIPS, faces added in breadth-first order so that every new
//! face touches the ones before; false when a face cannot be added (no disc after all).
bool build_surface(const FaceGraph& g, const std::vector<int>& faces, const LocalMesh& local,
                   SurfaceMesh& mesh) {
  for (int v : local.global) {
    const Vec3 p = g.point(v);
    mesh.add_vertex(Point3(p.x(), p.y(), p.z()));
  }
  ScratchIndex position(g.num_faces);  // face -> index in faces
  for (std::size_t i = 0; i < faces.size(); ++i) position.set(faces[i], static_cast<int>(i));
  std::vector<char> added(faces.size(), 0);
  std::vector<int> queue{0};
  added[0] = 1;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int i = queue[q];
    const auto& c = local.corners[i];
    if (mesh.add_face(Vertex(c[0]), Vertex(c[1]), Vertex(c[2])) == mesh.null_face()) return false;
    for (int k = 0; k < 3; ++k) {
      const int j = position.get(g.across[3 * faces[i] + k]);
      if (j >= 0 && !added[j]) {
        added[j] = 1;
        queue.push_back(j);
      }
    }
  }
  return queue.size() == faces.size();
}

bool any_flipped(const LocalMesh& local, const std::vector<Vec2>& uv) {
  for (const auto& c : local.corners) {
    const P2 a(uv[c[0]].x(), uv[c[0]].y()), b(uv[c[1]].x(), uv[c[1]].y()),
        d(uv[c[2]].x(), uv[c[2]].y());
    if (CGAL::orientation(a, b, d) != CGAL::LEFT_TURN) return true;
  }
  return false;
}

std::vector<std::array<int, 2>> boundary_segments(const FaceGraph& g, const std::vector<int>& faces,
                                                  const LocalMesh& local) {
  ScratchIndex in(g.num_faces);
  for (int f : faces) in.set(f, 0);
  std::vector<std::array<int, 2>> segments;
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      if (in.get(g.across[3 * faces[i] + k]) < 0)
        segments.push_back({local.corners[i][k], local.corners[i][(k + 1) % 3]});
    }
  return segments;
}

//! Area-weighted 99th percentile over the chart's faces of max(r, 1/r), r = (uv area share) /
//! (3D area share): how much the texel density varies inside the chart.
double area_distortion_p99(const FaceGraph& g, const std::vector<int>& faces,
                           const LocalMesh& local, const std::vector<Vec2>& uv, double uv_total,
                           double area_total) {
  if (!(uv_total > 0.0) || !(area_total > 0.0)) return 1.0;
  std::vector<std::pair<double, double>> ratio_area;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const double a = g.area[faces[i]];
    if (a <= 0.0) continue;
    const auto& c = local.corners[i];
    const Vec2 e1 = uv[c[1]] - uv[c[0]], e2 = uv[c[2]] - uv[c[0]];
    const double r = (0.5 * (e1.x() * e2.y() - e1.y() * e2.x()) / uv_total) / (a / area_total);
    ratio_area.emplace_back(r > 0.0 ? std::max(r, 1.0 / r) : 1e300, a);
  }
  std::sort(ratio_area.begin(), ratio_area.end());
  double acc = 0.0;
  for (const auto& [r, a] : ratio_area) {
    acc += a;
    if (acc >= 0.99 * area_total) return r;
  }
  return ratio_area.empty() ? 1.0 : ratio_area.back().first;
}

//! A chart all of whose boundary is border, crease or user seam needs only this share of
//! min_hull_fill: splitting it for its shape would put a seam where a smooth surface is
//! (fandisk's fillet bands fill 0.62-0.65 of their hulls).
constexpr double kCreaseBoundedFill = 0.75;

//! True when every boundary edge of the chart is blocked (a whole region between creases).
bool bounded_by_blocked_edges(const FaceGraph& g, const std::vector<int>& faces) {
  ScratchIndex in(g.num_faces);
  for (int f : faces) in.set(f, 0);
  for (int f : faces)
    for (int k = 0; k < 3; ++k) {
      const int o = g.across[3 * f + k];
      if (o >= 0 && in.get(o) < 0 && !g.blocked[3 * f + k]) return false;
    }
  return true;
}

//! With StartUse::pretest, a start whose hull fill is below this share of the fill the chart needs
//! is refused without MIPS: on lion-head loop1's merge trials MIPS from the start changed the
//! ratio by -0.025 to +0.024, and no trial whose start was below 0.995 passed; on loop2 one of the
//! 32 trials between 0.97 and 1 passed (at 0.998), their MIPS a third of the merge trials' time.
constexpr double kStartFillSlack = 0.99;

//! A merge trial (StartUse::pretest) whose start flips a face starts cold only up to this many
//! faces: on lion-head loop3 the 65 larger ones that did (unions of 20k-70k faces) cost the
//! collapse hierarchy and its sweeps each, 60% of the merge time, and 41 of them failed after it.
constexpr std::size_t kColdMergeFaces = 4096;

bool may_start_cold(std::size_t faces, StartUse use) {
  return use == StartUse::polish || faces <= kColdMergeFaces;
}

//! Area of the convex hull of a flip-free chart: its boundary's (segments from boundary_segments).
double hull_area(const std::vector<Vec2>& uv, const std::vector<std::array<int, 2>>& segments) {
  std::vector<Vec2> points;
  points.reserve(segments.size());
  for (const auto& s : segments) points.push_back(uv[s[0]]);
  const std::vector<Vec2> hull = convex_hull(std::move(points));
  double area = 0.0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Vec2& a = hull[i];
    const Vec2& b = hull[(i + 1) % hull.size()];
    area += 0.5 * (a.x() * b.y() - a.y() * b.x());
  }
  return area;
}

//! A start map given per corner, averaged per vertex (corners of one vertex may disagree).
std::vector<Vec2> average_corners(const LocalMesh& local,
                                  const std::vector<std::array<Vec2, 3>>& corner_uv) {
  std::vector<Vec2> uv(local.global.size(), Vec2::Zero());
  std::vector<int> count(local.global.size(), 0);
  for (std::size_t i = 0; i < local.corners.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      uv[local.corners[i][k]] += corner_uv[i][k];
      ++count[local.corners[i][k]];
    }
  for (std::size_t v = 0; v < uv.size(); ++v) uv[v] /= std::max(count[v], 1);
  return uv;
}

//! An early map fails clearly when its boundary overlaps or its area distortion is this many times
//! over the bound: the remaining Newton iterations lower E_M by a few tenths of a percent there.
constexpr double kClearAreaDistortion = 1.25;

bool fails_clearly(const FaceGraph& g, const std::vector<int>& faces, double area,
                   const LocalMesh& local, const std::vector<Vec2>& uv,
                   const UnwrapOptions& options) {
  if (boundary_overlaps(uv, boundary_segments(g, faces, local))) return true;
  if (!(options.max_area_distortion > 0.0)) return false;
  double uv_area = 0.0;
  for (const auto& c : local.corners) {
    const Vec2 e1 = uv[c[1]] - uv[c[0]], e2 = uv[c[2]] - uv[c[0]];
    uv_area += 0.5 * (e1.x() * e2.y() - e1.y() * e2.x());
  }
  return area_distortion_p99(g, faces, local, uv, uv_area, area) >
         kClearAreaDistortion * options.max_area_distortion;
}

//! MIPS of the chart from start (mips.optimizer: hierarchical from a cold start, global Newton from
//! a warm one); above kEarlyJudgeFaces the map is judged once it is on the input mesh (cold) or
//! after its first Newton iteration (warm) and returned at once when it fails clearly (the chart
//! is split, the halves start from it).
std::vector<Vec2> judged_mips(const FaceGraph& g, const std::vector<int>& faces, double area,
                              const LocalMesh& local, const SurfaceMesh& mesh,
                              const std::vector<Vec2>& start, const UnwrapOptions& options,
                              const MipsOptions& mips) {
  MipsSolver solver(mesh, start, mips);
  if (faces.size() > kEarlyJudgeFaces) {
    // Warm (the global optimizer): one Newton iteration from the start; cold: up to the input mesh
    // (a hierarchy of one level is there from the start).
    if (mips.optimizer == MipsOptimizer::global) solver.step();
    while (solver.level() + 1 < solver.levels() && solver.step()) {
    }
    if (!solver.finished() && fails_clearly(g, faces, area, local, solver.uv(), options))
      return solver.uv();
  }
  return solver.finish().uv;
}

//! Free-boundary MIPS of the chart. From a flip-free warm start (two flattened charts glued
//! together, or the map of the failed chart this one is half of: near the minimum of E_M)
//! projected Newton alone converges in a few iterations; otherwise the shape-preserving map onto a
//! circle (eq. 1.17) starts the hierarchical optimizer (thesis 1.3.3), except for a merge trial of
//! more than kColdMergeFaces faces. Throws Error when neither can start or that trial cannot.
std::vector<Vec2> mips_map(const FaceGraph& g, const std::vector<int>& faces, double area,
                           const LocalMesh& local, const SurfaceMesh& mesh,
                           const UnwrapOptions& options,
                           const std::vector<std::array<Vec2, 3>>* start, StartUse use) {
  MipsOptions mips;
  mips.seed = options.seed;
  mips.tolerance = options.mips_tolerance;
  mips.free_boundary = true;
  if (start) {
    std::vector<Vec2> uv = average_corners(local, *start);
    if (!any_flipped(local, uv)) {
      mips.optimizer = MipsOptimizer::global;
      try {
        return judged_mips(g, faces, area, local, mesh, uv, options, mips);
      } catch (const Error&) {
        if (!may_start_cold(local.corners.size(), use)) throw;
        // not flip-free in floating point after all: start cold
      }
      mips.optimizer = MipsOptimizer::hierarchical;
    }
  }
  std::vector<Vec2> uv = parameterize_linear(mesh).uv;
  if (!any_flipped(local, uv)) uv = judged_mips(g, faces, area, local, mesh, uv, options, mips);
  return uv;
}

}  // namespace

bool boundary_overlaps(const std::vector<Vec2>& points,
                       const std::vector<std::array<int, 2>>& segments) {
  struct Box {
    double x0, x1, y0, y1;
    int s;
  };
  std::vector<Box> boxes;
  boxes.reserve(segments.size());
  for (int s = 0; s < static_cast<int>(segments.size()); ++s) {
    const Vec2& a = points[segments[s][0]];
    const Vec2& b = points[segments[s][1]];
    boxes.push_back({std::min(a.x(), b.x()), std::max(a.x(), b.x()), std::min(a.y(), b.y()),
                     std::max(a.y(), b.y()), s});
  }
  std::sort(boxes.begin(), boxes.end(),
            [](const Box& a, const Box& b) { return a.x0 < b.x0 || (a.x0 == b.x0 && a.s < b.s); });
  auto point = [&](int id) { return P2(points[id].x(), points[id].y()); };
  for (std::size_t i = 0; i < boxes.size(); ++i)
    for (std::size_t j = i + 1; j < boxes.size() && boxes[j].x0 <= boxes[i].x1; ++j) {
      if (boxes[j].y0 > boxes[i].y1 || boxes[j].y1 < boxes[i].y0) continue;
      const auto& s = segments[boxes[i].s];
      const auto& t = segments[boxes[j].s];
      int shared = -1, other_s = -1, other_t = -1;
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          if (s[a] == t[b]) {
            shared = s[a];
            other_s = s[1 - a];
            other_t = t[1 - b];
          }
      if (shared >= 0) {
        // Adjacent segments overlap only when they fold back onto each other.
        if (other_s == other_t) return true;  // the same edge twice
        if (CGAL::collinear(point(other_s), point(shared), point(other_t)) &&
            CGAL::angle(point(other_s), point(shared), point(other_t)) == CGAL::ACUTE)
          return true;
        continue;
      }
      if (CGAL::do_intersect(K::Segment_2(point(s[0]), point(s[1])),
                             K::Segment_2(point(t[0]), point(t[1]))))
        return true;
    }
  return false;
}

namespace {

//! The checks after MIPS on a flip-free map uv of the chart (simple boundary, distortion, area
//! distortion, hull fill): fills chart's uv (scaled to 3D area when ok), energies and failure.
//! Returns the hull fill over the fill the chart needs (1 when the check was not reached).
double judge_map(const FaceGraph& g, const LocalMesh& local, const std::vector<Vec2>& uv,
                 const UnwrapOptions& options, FlatChart& chart) {
  chart.uv.resize(chart.faces.size());  // flip-free: kept on a failure as the halves' start
  for (std::size_t i = 0; i < chart.faces.size(); ++i)
    for (int k = 0; k < 3; ++k) chart.uv[i][k] = uv[local.corners[i][k]];
  const auto segments = boundary_segments(g, chart.faces, local);
  chart.boundary_edges = static_cast<int>(segments.size());
  if (boundary_overlaps(uv, segments)) {
    chart.failure = "overlap";
    return 1.0;
  }
  // Energies and the scale that makes the uv area equal the 3D area.
  double uv_area = 0.0, weighted = 0.0, weight = 0.0;
  chart.mips_max = 0.0;
  for (std::size_t i = 0; i < chart.faces.size(); ++i) {
    const auto& c = local.corners[i];
    const Vec2 e1 = uv[c[1]] - uv[c[0]], e2 = uv[c[2]] - uv[c[0]];
    uv_area += 0.5 * (e1.x() * e2.y() - e1.y() * e2.x());
    const int f = chart.faces[i];
    if (g.area[f] <= 0.0) continue;
    const double e = mips_triangle_energy(g.point(g.tri[3 * f]), g.point(g.tri[3 * f + 1]),
                                          g.point(g.tri[3 * f + 2]), uv[c[0]], uv[c[1]], uv[c[2]]);
    weighted += e * g.area[f];
    weight += g.area[f];
    chart.mips_max = std::max(chart.mips_max, e);
  }
  chart.mips_mean = weight > 0.0 ? weighted / weight : 2.0;
  if (chart.faces.size() > 1 && options.max_area_distortion > 0.0 &&
      area_distortion_p99(g, chart.faces, local, uv, uv_area, chart.area) >
          options.max_area_distortion) {
    chart.failure = "distortion";  // texel density would vary too much inside the chart
    return 1.0;
  }
  if (chart.mips_mean > options.max_distortion && chart.faces.size() > 1) {
    chart.failure = "distortion";
    return 1.0;
  }
  const double fill = bounded_by_blocked_edges(g, chart.faces)
                          ? kCreaseBoundedFill * options.min_hull_fill
                          : options.min_hull_fill;
  const double fill_ratio = chart.faces.size() > 1 && fill > 0.0
                                ? uv_area / (fill * hull_area(uv, segments))
                                : std::numeric_limits<double>::infinity();
  if (fill_ratio < 1.0) {
    chart.failure = "shape";  // a banana or a star packs badly: two halves pack better
    return fill_ratio;
  }
  const double scale = uv_area > 0.0 && chart.area > 0.0 ? std::sqrt(chart.area / uv_area) : 1.0;
  for (auto& tri : chart.uv)
    for (Vec2& p : tri) p *= scale;
  chart.ok = true;
  return fill_ratio;
}

}  // namespace

FlatChart flatten_chart(const FaceGraph& g, std::vector<int> faces, const UnwrapOptions& options,
                        const std::vector<std::array<Vec2, 3>>* start, StartUse use) {
  FlatChart chart;
  chart.faces = std::move(faces);
  for (int f : chart.faces) chart.area += g.area[f];
  chart.failure = topology_failure(g, chart.faces);
  if (!chart.failure.empty()) return chart;
  const LocalMesh local = number_vertices(g, chart.faces);
  if (start && use == StartUse::pretest) {
    const std::vector<Vec2> uv = average_corners(local, *start);
    if (!any_flipped(local, uv)) {
      FlatChart judged;
      judged.faces = chart.faces;
      judged.area = chart.area;
      // MIPS from the start moves the hull fill by -2.5% to +2.4% (loop1); no start below 0.995
      // of the bound passed after it on loop1, one at 0.998 on loop2: below 0.99 it is refused.
      if (judge_map(g, local, uv, options, judged) < kStartFillSlack) return judged;
    } else if (!may_start_cold(chart.faces.size(), use)) {
      chart.failure = "flip";
      return chart;
    }
  }
  SurfaceMesh mesh;
  if (!build_surface(g, chart.faces, local, mesh)) {
    chart.failure = "disc";
    return chart;
  }
  std::vector<Vec2> uv;
  try {
    uv = mips_map(g, chart.faces, chart.area, local, mesh, options, start, use);
  } catch (const Error&) {
    chart.failure = "flip";  // degenerate faces: the linear map or MIPS could not start
    return chart;
  }
  if (any_flipped(local, uv)) {
    chart.failure = "flip";
    return chart;
  }
  judge_map(g, local, uv, options, chart);
  return chart;
}

}  // namespace mercator::unwrap_detail
