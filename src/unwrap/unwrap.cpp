// unwrap(): charts -> flatten (split until every chart is good) -> pack. Thesis 1.3 (MIPS) on
// charts cut from the mesh along its edges, the chart idea of 1.4 without refining the mesh.
#include <mercator/unwrap/unwrap.hpp>

#include "core/stopwatch.hpp"
#include "unwrap/detail/unwrap_detail.hpp"

#include <mercator/error.hpp>

#include <tbb/parallel_for_each.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <list>
#include <mutex>
#include <unordered_map>

namespace mercator {
namespace {

using namespace unwrap_detail;

void check_options(const UnwrapOptions& o) {
  auto bad = [](const std::string& what) { throw InputError("unwrap: " + what); };
  if (o.resolution < 16 || o.resolution > 65536)
    bad("resolution must be in [16, 65536], got " + std::to_string(o.resolution));
  if (!(o.padding_texels >= 0.0 && o.padding_texels <= o.resolution / 8.0))
    bad("padding_texels must be in [0, resolution / 8], got " + std::to_string(o.padding_texels));
  if (!(o.max_distortion > 2.0) || !std::isfinite(o.max_distortion))
    bad("max_distortion must be a number above 2 (E_2 of an isometry is 2), got " +
        std::to_string(o.max_distortion));
  if (!(o.max_area_distortion == 0.0 || o.max_area_distortion >= 1.0))
    bad("max_area_distortion must be 0 (off) or at least 1, got " +
        std::to_string(o.max_area_distortion));
  if (!(o.max_normal_angle > 0.0 && o.max_normal_angle <= 180.0))
    bad("max_normal_angle must be in (0, 180] degrees, got " + std::to_string(o.max_normal_angle));
  if (!(o.crease_angle > 0.0 && o.crease_angle <= 180.0))
    bad("crease_angle must be in (0, 180] degrees, got " + std::to_string(o.crease_angle));
  if (o.charts < 0)
    bad("charts must be 0 (automatic) or positive, got " + std::to_string(o.charts));
  if (!(o.mips_tolerance > 0.0)) bad("mips_tolerance must be positive");
}

//! A triangle laid out with its 3D edge lengths (the last resort for a one-face chart whose
//! flattening failed: a degenerate face).
FlatChart isometric_triangle(const FaceGraph& g, int f) {
  FlatChart chart;
  chart.faces = {f};
  chart.area = g.area[f];
  const Vec3 a = g.point(g.tri[3 * f]), b = g.point(g.tri[3 * f + 1]),
             c = g.point(g.tri[3 * f + 2]);
  const double ab = (b - a).norm();
  const Vec3 x = ab > 0 ? Vec3((b - a) / ab) : Vec3(1, 0, 0);
  const Vec3 ac = c - a;
  const double cx = ac.dot(x), cy = (ac - cx * x).norm();
  chart.uv = {{Vec2(0, 0), Vec2(ab, 0), Vec2(cx, cy)}};
  chart.ok = true;
  chart.mips_mean = chart.mips_max = 2.0;
  chart.boundary_edges = 3;
  return chart;
}

struct FlattenStats {
  int splits_not_disc = 0, splits_flatten = 0, degenerate = 0, merges = 0;
};

//! A chart to flatten and, for a half of a failed chart, the failed chart's flip-free map on its
//! faces as the start (empty otherwise).
struct PendingChart {
  std::vector<int> faces;
  std::vector<std::array<Vec2, 3>> start;
  //! The grown chart's index, then 0 or 1 for the half taken at each split.
  std::vector<int> lineage;
};

//! The halves of a failed chart, each with the failed map as its start when there is one.
std::array<PendingChart, 2> halves_of(const FaceGraph& g, const FlatChart& failed) {
  auto halves = split_in_two(g, failed.faces);
  std::array<PendingChart, 2> out;
  ScratchIndex index(g.num_faces);  // face -> position in the failed chart
  if (!failed.uv.empty())
    for (std::size_t i = 0; i < failed.faces.size(); ++i)
      index.set(failed.faces[i], static_cast<int>(i));
  for (int h = 0; h < 2; ++h) {
    if (!failed.uv.empty())
      for (int f : halves[h]) out[h].start.push_back(failed.uv[index.get(f)]);
    out[h].faces = std::move(halves[h]);
  }
  return out;
}

//! A flattened chart and the lineage of the pending chart it came from.
struct DoneChart {
  std::vector<int> lineage;
  FlatChart chart;
};

//! Splits first, then by grown chart and halves: the order in which rounds of splits (all
//! grown charts, then all their halves, ...) would finish them, whatever the schedule.
bool split_order(const DoneChart& a, const DoneChart& b) {
  if (a.lineage.size() != b.lineage.size()) return a.lineage.size() < b.lineage.size();
  return a.lineage < b.lineage;
}

//! Splits every grown chart that cannot be one chart as it is (topology_failure: no disc, or a
//! blocked edge inside) until all pieces can, in parallel and before any MIPS: these splits need
//! no flattening, so the flattening below sees every piece at once and starts with the largest.
std::vector<PendingChart> split_until_charts(const FaceGraph& g,
                                             const std::vector<std::vector<int>>& grown,
                                             FlattenStats& stats) {
  std::vector<PendingChart> pieces, pending;
  for (std::size_t i = 0; i < grown.size(); ++i)
    pending.push_back({grown[i], {}, {static_cast<int>(i)}});
  std::mutex mutex;  // pieces and stats
  tbb::parallel_for_each(
      pending.begin(), pending.end(), [&](PendingChart& p, tbb::feeder<PendingChart>& feeder) {
        const std::string failure = p.faces.size() > 1 ? topology_failure(g, p.faces) : "";
        if (failure.empty()) {
          const std::lock_guard<std::mutex> lock(mutex);
          pieces.push_back(std::move(p));
          return;
        }
        {
          const std::lock_guard<std::mutex> lock(mutex);
          ++(failure == "disc" ? stats.splits_not_disc : stats.splits_flatten);
        }
        auto halves = split_in_two(g, p.faces);
        for (int h = 0; h < 2; ++h) {
          std::vector<int> lineage = p.lineage;
          lineage.push_back(h);
          feeder.add({std::move(halves[h]), {}, std::move(lineage)});
        }
      });
  // Largest first (then split order: the same list for any schedule), so that no core idles
  // at the end while the other solves a large chart.
  std::sort(pieces.begin(), pieces.end(), [](const PendingChart& a, const PendingChart& b) {
    if (a.faces.size() != b.faces.size()) return a.faces.size() > b.faces.size();
    return a.lineage < b.lineage;
  });
  return pieces;
}

//! Flattens all charts in parallel, splitting every failed one in two and trying again; a half
//! starts its MIPS from the failed chart's map (projected Newton from near its minimum). The
//! charts start largest first and the halves join the running loop at once (no round waits for
//! its largest chart while a core idles); the charts are then put in split order (split_order),
//! the same for any schedule, before they are merged.
std::vector<FlatChart> flatten_all(const FaceGraph& g, const std::vector<std::vector<int>>& grown,
                                   const UnwrapOptions& options, FlattenStats& stats) {
  // a list, not a vector: tbb::parallel_for_each hands a random-access range out in halves (the
  // second thread would start from the smallest pieces), forward iterators in order, a few at once
  std::vector<PendingChart> pieces = split_until_charts(g, grown, stats);
  std::list<PendingChart> pending(std::make_move_iterator(pieces.begin()),
                                  std::make_move_iterator(pieces.end()));
  std::vector<DoneChart> finished;
  std::mutex mutex;  // finished, stats and the progress callback
  const double total = g.num_faces;
  double finished_faces = 0;
  auto finish = [&](std::vector<int> lineage, FlatChart chart, bool degenerate) {
    const std::lock_guard<std::mutex> lock(mutex);
    if (degenerate) ++stats.degenerate;
    finished_faces += static_cast<double>(chart.faces.size());
    finished.push_back({std::move(lineage), std::move(chart)});
    if (options.progress) options.progress("flatten", finished_faces / total);
  };
  tbb::parallel_for_each(
      pending.begin(), pending.end(), [&](PendingChart& p, tbb::feeder<PendingChart>& feeder) {
        const auto* start = p.start.empty() ? nullptr : &p.start;
        FlatChart r = flatten_chart(g, std::move(p.faces), options, start);
        if (r.ok) return finish(std::move(p.lineage), std::move(r), false);
        if (r.faces.size() == 1)
          return finish(std::move(p.lineage), isometric_triangle(g, r.faces[0]), true);
        {
          const std::lock_guard<std::mutex> lock(mutex);
          ++(r.failure == "disc" ? stats.splits_not_disc : stats.splits_flatten);
        }
        auto halves = halves_of(g, r);
        for (int h = 0; h < 2; ++h) {
          halves[h].lineage = p.lineage;
          halves[h].lineage.push_back(h);
          feeder.add(std::move(halves[h]));
        }
      });
  std::sort(finished.begin(), finished.end(), split_order);
  std::vector<FlatChart> done;
  done.reserve(finished.size());
  for (DoneChart& d : finished) done.push_back(std::move(d.chart));
  stats.merges = merge_flat_charts(g, done, options);
  // Deterministic chart order: by smallest face.
  std::sort(done.begin(), done.end(), [](const FlatChart& a, const FlatChart& b) {
    return a.faces.front() < b.faces.front();
  });
  return done;
}

int count_seams(const FaceGraph& g, const std::vector<int>& chart_of_face) {
  int seams = 0;
  for (int f = 0; f < g.num_faces; ++f)
    for (int k = 0; k < 3; ++k) {
      const int o = g.across[3 * f + k];
      if (o > f && chart_of_face[o] != chart_of_face[f]) ++seams;
    }
  return seams;
}

}  // namespace

Unwrap unwrap(const SurfaceMesh& mesh, const UnwrapOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  check_options(options);
  if (mesh.has_garbage())
    throw TopologyError("unwrap: the mesh has removed elements; call collect_garbage() first");
  if (mesh.number_of_faces() == 0) throw InputError("unwrap: the mesh has no faces");
  Unwrap result;
  const FaceGraph graph = build_face_graph(mesh, options);
  result.crease_edges = graph.crease_edges;
  if (options.progress) options.progress("charts", 0.0);
  std::vector<int> chart_of_face = grow_charts(graph, options);
  result.merges = merge_tiny_charts(graph, chart_of_face, 4);
  int count = 0;
  for (int c : chart_of_face) count = std::max(count, c + 1);
  result.seconds_charts = seconds_since(start);
  if (options.progress) options.progress("charts", 1.0);

  const auto flatten_start = std::chrono::steady_clock::now();
  FlattenStats stats;
  std::vector<FlatChart> charts =
      flatten_all(graph, charts_as_lists(chart_of_face, count), options, stats);
  result.splits_not_disc = stats.splits_not_disc;
  result.splits_flatten = stats.splits_flatten;
  result.merges += stats.merges;
  if (stats.degenerate > 0)
    result.warnings.push_back(std::to_string(stats.degenerate) +
                              " degenerate face(s) (zero area) laid out alone as charts of one "
                              "face; they stay degenerate in uv");
  result.seconds_flatten = seconds_since(flatten_start);

  const auto pack_start = std::chrono::steady_clock::now();
  if (options.progress) options.progress("pack", 0.0);
  result.corner_uv.assign(graph.num_faces, {Vec2::Zero(), Vec2::Zero(), Vec2::Zero()});
  const PackResult packed =
      pack_charts(charts, options.resolution, options.padding_texels, result.corner_uv);
  result.seconds_pack = seconds_since(pack_start);
  if (options.progress) options.progress("pack", 1.0);

  result.charts = static_cast<int>(charts.size());
  result.chart_of_face.assign(graph.num_faces, -1);
  result.chart_info.resize(charts.size());
  for (std::size_t c = 0; c < charts.size(); ++c) {
    for (int f : charts[c].faces) result.chart_of_face[f] = static_cast<int>(c);
    UnwrapChart& info = result.chart_info[c];
    info.faces = static_cast<int>(charts[c].faces.size());
    info.surface_area = charts[c].area;
    info.mips_energy_mean = charts[c].mips_mean;
    info.mips_energy_max = charts[c].mips_max;
    info.boundary_edges = charts[c].boundary_edges;
    info.rotation = packed.rotation[c];
  }
  result.coverage = packed.coverage;
  result.texel_density = packed.texel_density;
  result.seam_edges = count_seams(graph, result.chart_of_face);
  if (options.charts > 0 && result.charts != options.charts)
    result.warnings.push_back("asked for " + std::to_string(options.charts) + " charts, made " +
                              std::to_string(result.charts) +
                              " (creases, components and splits for discs and distortion)");
  result.seconds_total = seconds_since(start);
  return result;
}

SurfaceMesh cut_along_charts(const SurfaceMesh& mesh, const Unwrap& atlas,
                             std::vector<Vec2>* uv_out) {
  if (atlas.corner_uv.size() != mesh.number_of_faces() ||
      atlas.chart_of_face.size() != mesh.number_of_faces())
    throw InputError("cut_along_charts: the atlas has " + std::to_string(atlas.corner_uv.size()) +
                     " faces, the mesh " + std::to_string(mesh.number_of_faces()));
  SurfaceMesh cut;
  std::vector<Vec2> uv;
  std::unordered_map<std::uint64_t, Vertex> copy;  // (vertex, chart) -> vertex of the cut mesh
  int f = 0;
  for (const Face face : mesh.faces()) {
    Halfedge h = mesh.halfedge(face);
    std::array<Vertex, 3> corners;
    for (int k = 0; k < 3; ++k, h = mesh.next(h)) {
      const Vertex v = mesh.source(h);
      const std::uint64_t key =
          (std::uint64_t(v.idx()) << 32) | std::uint32_t(atlas.chart_of_face[f]);
      auto [it, inserted] = copy.emplace(key, Vertex());
      if (inserted) {
        it->second = cut.add_vertex(mesh.point(v));
        uv.push_back(atlas.corner_uv[f][k]);
      }
      corners[k] = it->second;
    }
    if (cut.add_face(corners[0], corners[1], corners[2]) == cut.null_face())
      throw InputError("cut_along_charts: face " + std::to_string(f) +
                       " cannot be added; the charts are not discs");
    ++f;
  }
  if (uv_out) *uv_out = std::move(uv);
  return cut;
}

}  // namespace mercator
