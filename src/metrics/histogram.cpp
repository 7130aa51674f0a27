// Histograms (thesis Figs. 3.14, 3.15, 3.19).
#include <mercator/metrics/histogram.hpp>

#include <mercator/core/flat_mesh.hpp>
#include <mercator/error.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace mercator {

std::size_t Histogram::total() const {
  std::size_t n = below + above + non_finite;
  for (std::size_t c : counts) n += c;
  return n;
}

int Histogram::bin_of(double value) const {
  if (!std::isfinite(value) || edges.size() < 2) return -1;
  if (log_scale && value <= 0.0) return -1;
  const int bins = int(edges.size()) - 1;
  if (value < edges.front() || value > edges.back()) return -1;
  const double lo = log_scale ? std::log10(edges.front()) : edges.front();
  const double hi = log_scale ? std::log10(edges.back()) : edges.back();
  const double x = log_scale ? std::log10(value) : value;
  int i = int(std::floor((x - lo) / (hi - lo) * bins));
  i = std::clamp(i, 0, bins - 1);
  // The floor may be off by one next to an edge; the stored edges decide.
  while (i > 0 && value < edges[i]) --i;
  while (i < bins - 1 && value >= edges[i + 1]) ++i;
  return i;
}

Histogram histogram(const std::vector<double>& values, const HistogramOptions& options) {
  if (options.bins < 1) {
    throw InputError("histogram: bins = " + std::to_string(options.bins) + "; give at least 1");
  }
  for (const auto& bound : {options.min, options.max}) {
    if (bound && !std::isfinite(*bound)) throw InputError("histogram: a range bound is not finite");
  }
  if (options.min && options.max && !(*options.min < *options.max)) {
    throw InputError("histogram: min >= max; give a range with min < max");
  }
  if (options.log_scale &&
      ((options.min && *options.min <= 0.0) || (options.max && *options.max <= 0.0))) {
    throw InputError("histogram: a log-scale histogram needs a range of positive values");
  }
  const bool log = options.log_scale;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : values) {
    if (!std::isfinite(v) || (log && v <= 0.0)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (lo > hi) {  // no usable value
    lo = log ? 1.0 : 0.0;
    hi = log ? 10.0 : 1.0;
  }
  if (options.min) lo = *options.min;
  if (options.max) hi = *options.max;
  if (lo >= hi) {  // empty range: move the bounds that were not given
    if (!options.max) hi = log ? 2.0 * lo : lo + 0.5;
    if (!options.min) lo = log ? 0.5 * std::min(lo, hi) : std::min(lo, hi) - 0.5;
  }
  Histogram h;
  h.log_scale = log;
  const int bins = options.bins;
  h.edges.resize(bins + 1);
  h.counts.assign(bins, 0);
  const double a = log ? std::log10(lo) : lo, b = log ? std::log10(hi) : hi;
  for (int i = 0; i <= bins; ++i) {
    const double t = a + (b - a) * double(i) / double(bins);
    h.edges[i] = log ? std::pow(10.0, t) : t;
  }
  h.edges.front() = lo;
  h.edges.back() = hi;
  for (int i = 1; i <= bins; ++i) h.edges[i] = std::max(h.edges[i], h.edges[i - 1]);

  for (double v : values) {
    if (!std::isfinite(v)) {
      ++h.non_finite;
    } else if ((log && v <= 0.0) || v < lo) {
      ++h.below;
    } else if (v > hi) {
      ++h.above;
    } else {
      ++h.counts[h.bin_of(v)];
    }
  }
  return h;
}

std::vector<double> relative_triangle_sizes(const SurfaceMesh& mesh) {
  const FlatMesh flat = flatten(mesh);
  const std::size_t faces = std::size_t(flat.num_faces);
  std::vector<double> area(faces);
  double total = 0.0;
  for (std::size_t f = 0; f < faces; ++f) {
    const Vec3 p0 = flat.position(flat.triangles[3 * f]);
    const Vec3 p1 = flat.position(flat.triangles[3 * f + 1]);
    const Vec3 p2 = flat.position(flat.triangles[3 * f + 2]);
    area[f] = 0.5 * (p1 - p0).cross(p2 - p0).norm();
    total += area[f];
  }
  const double mean = faces > 0 ? total / double(faces) : 0.0;
  for (double& a : area) a = mean > 0.0 ? a / mean : std::numeric_limits<double>::quiet_NaN();
  return area;
}

std::vector<double> triangle_shape_deformation(const SurfaceMesh& mesh) {
  const FlatMesh flat = flatten(mesh);
  const std::size_t faces = std::size_t(flat.num_faces);
  std::vector<double> e(faces);
  for (std::size_t f = 0; f < faces; ++f) {
    const Vec3 p0 = flat.position(flat.triangles[3 * f]);
    const Vec3 p1 = flat.position(flat.triangles[3 * f + 1]);
    const Vec3 p2 = flat.position(flat.triangles[3 * f + 2]);
    const double twice_area = (p1 - p0).cross(p2 - p0).norm();
    const double sides2 =
        (p1 - p0).squaredNorm() + (p2 - p1).squaredNorm() + (p0 - p2).squaredNorm();
    // Eq. 1.21 with the domain's cotangents all 1/sqrt(3) and |b x c| = 2 area(T).
    e[f] = twice_area > 0.0 ? sides2 / (std::sqrt(3.0) * twice_area)
                            : std::numeric_limits<double>::infinity();
  }
  return e;
}

namespace {

QualityHistograms quality_histograms(const std::vector<double>& size,
                                     const std::vector<double>& shape, int bins) {
  double r = 1.0, top = 2.0;
  for (double v : size) {
    if (std::isfinite(v) && v > 0.0) r = std::max({r, v, 1.0 / v});
  }
  for (double v : shape) {
    if (std::isfinite(v)) top = std::max(top, v);
  }
  if (!std::isfinite(r)) r = std::numeric_limits<double>::max();
  if (r == 1.0) r = 2.0;      // all of one size: still a range about 1
  if (top == 2.0) top = 3.0;  // all equilateral
  QualityHistograms q;
  q.relative_size = histogram(size, {bins, 1.0 / r, r, true});
  q.shape_deformation = histogram(shape, {bins, 2.0, top, false});
  return q;
}

}  // namespace

QualityHistograms mesh_quality_histograms(const SurfaceMesh& mesh, int bins) {
  return quality_histograms(relative_triangle_sizes(mesh), triangle_shape_deformation(mesh), bins);
}

QualityHistograms distortion_histograms(const DistortionMetrics& metrics, int bins) {
  if (metrics.per_face_mips.size() != metrics.faces ||
      metrics.per_face_area_ratio.size() != metrics.faces) {
    throw InputError(
        "distortion_histograms: the metrics have no per-face arrays; measure with per_face = true");
  }
  return quality_histograms(metrics.per_face_area_ratio, metrics.per_face_mips, bins);
}

}  // namespace mercator
