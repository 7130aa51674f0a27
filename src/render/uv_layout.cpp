#include <mercator/error.hpp>
#include <mercator/render/uv_layout.hpp>

#include "render/drawing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

namespace mercator {
namespace {

using namespace render_detail;

constexpr int kBuckets = 256;         // colour levels of the map (faces are batched per level)
constexpr int kNanBucket = kBuckets;  // grey for NaN values
constexpr std::size_t kAutoEdgeFaceLimit = 200000;
const Rgb kNeutralFace{0.78, 0.83, 0.90};
const Rgb kNanFace{0.6, 0.6, 0.6};
const Rgb kInk{0.13, 0.13, 0.13};

Rgb bucket_color(Colormap map, int bucket) {
  if (bucket == kNanBucket) return kNanFace;
  return colormap_color(map, (bucket + 0.5) / kBuckets);
}

// Value at quantile q of the (unsorted) finite values, by selection with linear interpolation.
double quantile(std::vector<double>& values, double q) {
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(lo), values.end());
  const double a = values[lo];
  if (lo + 1 >= values.size()) return a;
  const double b =
      *std::min_element(values.begin() + static_cast<std::ptrdiff_t>(lo) + 1, values.end());
  return a + (pos - static_cast<double>(lo)) * (b - a);
}

std::pair<double, double> choose_range(const LayoutOptions& options) {
  if (options.value_range) {
    const auto [lo, hi] = *options.value_range;
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) {
      throw InputError("draw_uv_layout: value_range [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "] must be finite with min < max");
    }
    return {lo, hi};
  }
  std::vector<double> finite;
  finite.reserve(options.per_face_values.size());
  for (double v : options.per_face_values) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  double lo = 0.0, hi = 1.0;
  if (!finite.empty()) {
    lo = quantile(finite, 0.01);
    hi = quantile(finite, 0.99);
  }
  if (options.value_center) {
    const double c = *options.value_center;
    const double half = std::max(std::abs(lo - c), std::abs(hi - c));
    lo = c - half;
    hi = c + half;
  }
  // Constant or nearly constant values (E_M = 2 on an isometric map): a range of +-5 % around them.
  if (!(hi - lo > kRelativeResolution * std::max(std::abs(lo), std::abs(hi)))) {
    const double c = std::isfinite(hi - lo) ? lo + 0.5 * (hi - lo) : lo;
    const double d = c != 0.0 ? 0.05 * std::abs(c) : 1.0;
    lo = c - d;
    hi = c + d;
  }
  return {lo, hi};
}

struct Frame {  // uv -> picture coordinates
  double scale = 1.0, x0 = 0.0, y0 = 0.0, umin = 0.0, vmin = 0.0;
  [[nodiscard]] double x(const Vec2& p) const { return x0 + (p.x() - umin) * scale; }
  [[nodiscard]] double y(const Vec2& p) const { return y0 - (p.y() - vmin) * scale; }
};

// Adds the triangle to the current path, always in the same orientation, so that overlapping
// (flipped) triangles add up under the nonzero fill rule instead of cancelling.
void add_triangle(cairo_t* cr, const std::vector<double>& xy, const int* t) {
  const double ax = xy[2 * t[0]], ay = xy[2 * t[0] + 1];
  double bx = xy[2 * t[1]], by = xy[2 * t[1] + 1];
  double cx = xy[2 * t[2]], cy = xy[2 * t[2] + 1];
  if ((bx - ax) * (cy - ay) - (by - ay) * (cx - ax) < 0.0) {
    std::swap(bx, cx);
    std::swap(by, cy);
  }
  cairo_move_to(cr, ax, ay);
  cairo_line_to(cr, bx, by);
  cairo_line_to(cr, cx, cy);
  cairo_close_path(cr);
}

}  // namespace

LayoutResult draw_uv_layout(const SurfaceMesh& mesh, const std::vector<Vec2>& uv,
                            const LayoutOptions& options) {
  // ---- preconditions (before any file is touched)
  output_format(options.path);
  if (options.size_px < 64 || options.size_px > 16384) {
    throw InputError("draw_uv_layout: size_px " + std::to_string(options.size_px) +
                     " is out of range; use 64 .. 16384");
  }
  if (mesh.has_garbage()) {
    throw InputError("draw_uv_layout: the mesh has removed elements; call collect_garbage() first");
  }
  const std::size_t nv = mesh.number_of_vertices();
  const std::size_t nf = mesh.number_of_faces();
  if (nf == 0) throw InputError("draw_uv_layout: the mesh has no faces; nothing to draw");
  if (uv.size() != nv) {
    throw InputError("draw_uv_layout: " + std::to_string(uv.size()) + " uv positions for " +
                     std::to_string(nv) + " vertices; pass one per vertex");
  }
  for (std::size_t i = 0; i < nv; ++i) {
    if (!std::isfinite(uv[i].x()) || !std::isfinite(uv[i].y())) {
      throw InputError("draw_uv_layout: uv of vertex " + std::to_string(i) +
                       " is not finite; fix the parameterization first");
    }
  }
  const bool has_values = !options.per_face_values.empty();
  if (has_values && options.per_face_values.size() != nf) {
    throw InputError("draw_uv_layout: " + std::to_string(options.per_face_values.size()) +
                     " per-face values for " + std::to_string(nf) + " faces");
  }
  for (int f : options.highlight_faces) {
    if (f < 0 || static_cast<std::size_t>(f) >= nf) {
      throw InputError("draw_uv_layout: highlight face " + std::to_string(f) +
                       " is out of range (the mesh has " + std::to_string(nf) + " faces)");
    }
  }
  std::vector<int> triangles(3 * nf);
  for (Face f : mesh.faces()) {
    const Halfedge h0 = mesh.halfedge(f);
    Halfedge h = h0;
    int k = 0;
    do {
      if (k == 3) break;
      triangles[3 * f.idx() + k++] = static_cast<int>(mesh.target(h).idx());
      h = mesh.next(h);
    } while (h != h0);
    if (k != 3 || h != h0) {
      throw InputError("draw_uv_layout: face " + std::to_string(f.idx()) +
                       " is not a triangle; triangulate the mesh first");
    }
  }
  LayoutResult result;
  if (has_values) std::tie(result.value_min, result.value_max) = choose_range(options);
  check_output_path(options.path);

  // ---- picture layout
  const int size = options.size_px;
  Canvas canvas(options.path, size, size);
  cairo_t* cr = canvas.cr();
  result.width = result.height = size;
  const double font = std::max(9.0, 0.02 * size);
  const double margin = 0.035 * size;
  const double top = margin + (options.title.empty() ? 0.0 : 2.0 * font);
  const double bottom = size - margin;
  double area_right = size - margin;

  std::vector<Tick> ticks;
  double bar_x = 0.0, bar_w = 0.0, label_w = 0.0, tick_len = 0.0;
  if (has_values) {
    ticks = linear_ticks(result.value_min, result.value_max, 6);
    set_font(cr, font);
    for (const Tick& t : ticks) label_w = std::max(label_w, tick_label_width(cr, t));
    bar_w = 0.03 * size;
    tick_len = 0.35 * font;
    const double block = bar_w + tick_len + 0.4 * font + label_w + 2.0 * font;
    bar_x = size - margin - block;
    area_right = bar_x - 1.2 * margin;
  }

  // ---- fit the uv bounding box into [margin, area_right] x [top, bottom]
  double umin = uv[0].x(), umax = umin, vmin = uv[0].y(), vmax = vmin;
  for (const Vec2& p : uv) {
    umin = std::min(umin, p.x());
    umax = std::max(umax, p.x());
    vmin = std::min(vmin, p.y());
    vmax = std::max(vmax, p.y());
  }
  const double boundary_width = std::max(1.5, 0.0025 * size);
  const double aw = area_right - margin - boundary_width, ah = bottom - top - boundary_width;
  const double du = umax - umin, dv = vmax - vmin;
  Frame frame;
  frame.scale = (du > 0.0 || dv > 0.0)
                    ? std::min(du > 0.0 ? aw / du : 1e300, dv > 0.0 ? ah / dv : 1e300)
                    : 1.0;
  frame.umin = umin;
  frame.vmin = vmin;
  frame.x0 = margin + 0.5 * boundary_width + 0.5 * (aw - du * frame.scale);
  frame.y0 = bottom - 0.5 * boundary_width - 0.5 * (ah - dv * frame.scale);
  std::vector<double> xy(2 * nv);
  for (std::size_t i = 0; i < nv; ++i) {
    xy[2 * i] = frame.x(uv[i]);
    xy[2 * i + 1] = frame.y(uv[i]);
  }

  // ---- faces, batched per colour level
  cairo_set_fill_rule(cr, CAIRO_FILL_RULE_WINDING);
  // Exact pixel-centre coverage: no seams between neighbouring faces of different colours.
  if (canvas.is_raster()) cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
  double edge_sum = 0.0;
  for (std::size_t f = 0; f < nf; ++f) {
    const int* t = &triangles[3 * f];
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      edge_sum += std::hypot(xy[2 * a] - xy[2 * b], xy[2 * a + 1] - xy[2 * b + 1]);
    }
  }
  const double mean_edge_px = edge_sum / (3.0 * static_cast<double>(nf));
  result.edges_drawn = options.draw_edges.value_or(nf <= kAutoEdgeFaceLimit && mean_edge_px >= 2.0);
  // In vector formats viewers antialias each fill: a hairline of the same colour closes seams.
  const bool seam_strokes = !canvas.is_raster() && !result.edges_drawn;
  auto fill_batch = [&](const Rgb& color) {
    set_color(cr, color);
    if (seam_strokes) {
      cairo_fill_preserve(cr);
      cairo_set_line_width(cr, 0.4);
      cairo_stroke(cr);
    } else {
      cairo_fill(cr);
    }
  };
  if (!has_values) {
    for (std::size_t f = 0; f < nf; ++f) add_triangle(cr, xy, &triangles[3 * f]);
    fill_batch(kNeutralFace);
  } else {
    const double lo = result.value_min, hi = result.value_max;
    std::vector<int> bucket(nf);
    std::array<int, kBuckets + 2> start{};
    for (std::size_t f = 0; f < nf; ++f) {
      const double v = options.per_face_values[f];
      int b;
      if (std::isnan(v)) {
        b = kNanBucket;
        ++result.values_nan;
      } else {
        if (v < lo) ++result.values_below;
        if (v > hi) ++result.values_above;
        const double t = std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
        b = std::min(kBuckets - 1, static_cast<int>(t * kBuckets));
      }
      bucket[f] = b;
      ++start[b + 1];
    }
    for (int b = 0; b <= kBuckets; ++b) start[b + 1] += start[b];
    std::vector<int> order(nf);
    std::array<int, kBuckets + 2> fill = start;
    for (std::size_t f = 0; f < nf; ++f) order[fill[bucket[f]]++] = static_cast<int>(f);
    for (int b = 0; b <= kBuckets; ++b) {
      if (start[b] == start[b + 1]) continue;
      for (int i = start[b]; i < start[b + 1]; ++i) add_triangle(cr, xy, &triangles[3 * order[i]]);
      fill_batch(bucket_color(options.colormap, b));
    }
  }
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);

  // ---- edges (each once)
  if (result.edges_drawn) {
    for (Edge e : mesh.edges()) {
      const Halfedge h = mesh.halfedge(e);
      const auto a = mesh.source(h).idx(), b = mesh.target(h).idx();
      cairo_move_to(cr, xy[2 * a], xy[2 * a + 1]);
      cairo_line_to(cr, xy[2 * b], xy[2 * b + 1]);
    }
    cairo_set_line_width(cr, std::clamp(mean_edge_px / 10.0, 0.35, 1.0));
    cairo_set_source_rgba(cr, 0.0, 0.0, 0.0, std::clamp(mean_edge_px / 25.0, 0.15, 0.45));
    cairo_stroke(cr);
  }

  // ---- boundary loops as closed polylines
  if (options.draw_boundary) {
    std::vector<char> seen(mesh.number_of_halfedges(), 0);
    for (Halfedge h0 : mesh.halfedges()) {
      if (!mesh.is_border(h0) || seen[h0.idx()]) continue;
      Halfedge h = h0;
      bool first = true;
      do {
        seen[h.idx()] = 1;
        ++result.boundary_edges;
        const auto a = mesh.source(h).idx();
        if (first) {
          cairo_move_to(cr, xy[2 * a], xy[2 * a + 1]);
          first = false;
        } else {
          cairo_line_to(cr, xy[2 * a], xy[2 * a + 1]);
        }
        h = mesh.next(h);
      } while (h != h0 && !seen[h.idx()]);
      cairo_close_path(cr);
    }
    cairo_set_line_width(cr, boundary_width);
    set_color(cr, kInk);
    cairo_stroke(cr);
  }

  // ---- highlighted (flipped) faces on top, outlined so that tiny ones stay visible
  if (!options.highlight_faces.empty()) {
    for (int f : options.highlight_faces) add_triangle(cr, xy, &triangles[3 * f]);
    set_color(cr, options.highlight_color);
    cairo_fill_preserve(cr);
    cairo_set_line_width(cr, std::max(1.0, 0.001 * size));
    cairo_stroke(cr);
  }

  if (!options.highlight_faces.empty() && !options.highlight_label.empty()) {
    const double small = 0.85 * font;
    const double cy = size - 0.5 * margin;
    cairo_rectangle(cr, margin, cy - 0.4 * small, 0.8 * small, 0.8 * small);
    set_color(cr, options.highlight_color);
    cairo_fill(cr);
    set_color(cr, kInk);
    set_font(cr, small);
    draw_text(cr, margin + 1.3 * small, cy,
              options.highlight_label + ": " + std::to_string(options.highlight_faces.size()), 0.0,
              0.5);
  }

  // ---- title
  if (!options.title.empty()) {
    set_color(cr, kInk);
    set_font(cr, 1.35 * font, true);
    draw_text(cr, 0.5 * size, margin, options.title, 0.5, 0.0);
  }

  // ---- colour bar: one rectangle per colour level, ticks, label, arrows for clamped values
  if (has_values) {
    const double lo = result.value_min, hi = result.value_max;
    const double bar_top = top + 0.08 * (bottom - top);
    const double bar_bottom = bottom - 0.08 * (bottom - top);
    const double bar_h = bar_bottom - bar_top;
    auto y_of = [&](double v) { return bar_bottom - (v - lo) / (hi - lo) * bar_h; };
    cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
    for (int b = 0; b < kBuckets; ++b) {
      const double y1 = bar_bottom - bar_h * b / kBuckets;
      const double y0 = bar_bottom - bar_h * (b + 1) / kBuckets;
      cairo_rectangle(cr, bar_x, y0, bar_w, y1 - y0 + 0.5);  // overlap: no gaps between levels
      set_color(cr, bucket_color(options.colormap, b));
      cairo_fill(cr);
    }
    cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
    set_color(cr, kInk);
    const double arrow = 0.8 * bar_w;
    auto draw_arrow = [&](double y_base, double direction, const Rgb& color) {
      cairo_move_to(cr, bar_x, y_base);
      cairo_line_to(cr, bar_x + bar_w, y_base);
      cairo_line_to(cr, bar_x + 0.5 * bar_w, y_base - direction * arrow);
      cairo_close_path(cr);
      set_color(cr, color);
      cairo_fill_preserve(cr);
      set_color(cr, kInk);
      cairo_set_line_width(cr, 1.0);
      cairo_stroke(cr);
    };
    if (result.values_above > 0)
      draw_arrow(bar_top, 1.0, bucket_color(options.colormap, kBuckets - 1));
    if (result.values_below > 0) draw_arrow(bar_bottom, -1.0, bucket_color(options.colormap, 0));
    cairo_rectangle(cr, bar_x, bar_top, bar_w, bar_h);
    cairo_set_line_width(cr, 1.0);
    set_color(cr, kInk);
    cairo_stroke(cr);
    set_font(cr, font);
    for (const Tick& t : ticks) {
      const double y = y_of(t.value);
      cairo_move_to(cr, bar_x + bar_w, y);
      cairo_line_to(cr, bar_x + bar_w + tick_len, y);
      cairo_stroke(cr);
      draw_tick_label(cr, bar_x + bar_w + tick_len + 0.4 * font, y, t, 0.0, 0.5);
    }
    if (!options.value_label.empty()) {
      draw_text_vertical(cr, bar_x + bar_w + tick_len + 0.4 * font + label_w + 1.1 * font,
                         0.5 * (bar_top + bar_bottom), options.value_label);
    }
  }
  canvas.save();
  return result;
}

}  // namespace mercator
