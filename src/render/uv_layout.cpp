#include <mercator/error.hpp>
#include <mercator/render/uv_layout.hpp>

#include "render/drawing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>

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

// What is drawn, in parameter coordinates: the face triangles, the thin edges (each once) and the
// thick lines (boundary loops, and seams where a face corner's UV differs across an edge).
struct LayoutGeometry {
  std::vector<Vec2> points;
  std::vector<int> triangles;  // 3 per face, into points
  std::vector<int> edges;      // 2 per edge, into points
  std::vector<int> boundary;   // 2 per segment, into points
};

void check_options(const LayoutOptions& options, std::size_t faces) {
  output_format(options.path);
  if (options.size_px < 64 || options.size_px > 16384) {
    throw InputError("draw_uv_layout: size_px " + std::to_string(options.size_px) +
                     " is out of range; use 64 .. 16384");
  }
  if (!options.per_face_values.empty() && options.per_face_values.size() != faces) {
    throw InputError("draw_uv_layout: " + std::to_string(options.per_face_values.size()) +
                     " per-face values for " + std::to_string(faces) + " faces");
  }
  for (int f : options.highlight_faces) {
    if (f < 0 || static_cast<std::size_t>(f) >= faces) {
      throw InputError("draw_uv_layout: highlight face " + std::to_string(f) +
                       " is out of range (the mesh has " + std::to_string(faces) + " faces)");
    }
  }
}

void check_mesh(const SurfaceMesh& mesh) {
  if (mesh.has_garbage()) {
    throw InputError("draw_uv_layout: the mesh has removed elements; call collect_garbage() first");
  }
  if (mesh.number_of_faces() == 0) {
    throw InputError("draw_uv_layout: the mesh has no faces; nothing to draw");
  }
  for (Face f : mesh.faces()) {
    if (mesh.degree(f) != 3) {
      throw InputError("draw_uv_layout: face " + std::to_string(f.idx()) +
                       " is not a triangle; triangulate the mesh first");
    }
  }
}

void check_finite(const Vec2& p, const std::string& what) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
    throw InputError("draw_uv_layout: uv of " + what +
                     " is not finite; fix the parameterization first");
  }
}

// Corner k of face f is the source of the k-th halfedge from halfedge(f) (FlatMesh order).
Halfedge corner_halfedge(const SurfaceMesh& mesh, Face f, int k) {
  Halfedge h = mesh.halfedge(f);
  for (int i = 0; i < k; ++i) h = mesh.next(h);
  return h;
}

LayoutGeometry per_vertex_geometry(const SurfaceMesh& mesh, const std::vector<Vec2>& uv) {
  const std::size_t nv = mesh.number_of_vertices();
  if (uv.size() != nv) {
    throw InputError("draw_uv_layout: " + std::to_string(uv.size()) + " uv positions for " +
                     std::to_string(nv) + " vertices; pass one per vertex");
  }
  for (std::size_t i = 0; i < nv; ++i) check_finite(uv[i], "vertex " + std::to_string(i));
  LayoutGeometry g;
  g.points = uv;
  g.triangles.reserve(3 * mesh.number_of_faces());
  for (Face f : mesh.faces()) {
    for (int k = 0; k < 3; ++k) {
      g.triangles.push_back(static_cast<int>(mesh.source(corner_halfedge(mesh, f, k)).idx()));
    }
  }
  for (Edge e : mesh.edges()) {
    const Halfedge h = mesh.halfedge(e);
    g.edges.push_back(static_cast<int>(mesh.source(h).idx()));
    g.edges.push_back(static_cast<int>(mesh.target(h).idx()));
  }
  for (Halfedge h : mesh.halfedges()) {
    if (!mesh.is_border(h)) continue;
    g.boundary.push_back(static_cast<int>(mesh.source(h).idx()));
    g.boundary.push_back(static_cast<int>(mesh.target(h).idx()));
  }
  return g;
}

LayoutGeometry per_corner_geometry(const SurfaceMesh& mesh,
                                   const std::vector<std::array<Vec2, 3>>& corner_uv) {
  const std::size_t nf = mesh.number_of_faces();
  if (corner_uv.size() != nf) {
    throw InputError("draw_uv_layout: " + std::to_string(corner_uv.size()) +
                     " corner uv triples for " + std::to_string(nf) + " faces; pass one per face");
  }
  LayoutGeometry g;
  g.points.reserve(3 * nf);
  std::vector<int> corner_of(mesh.number_of_halfedges(), -1);  // point of the halfedge's source
  for (Face f : mesh.faces()) {
    for (int k = 0; k < 3; ++k) {
      const Vec2& p = corner_uv[f.idx()][k];
      check_finite(p, "corner " + std::to_string(k) + " of face " + std::to_string(f.idx()));
      corner_of[corner_halfedge(mesh, f, k).idx()] = static_cast<int>(g.points.size());
      g.triangles.push_back(static_cast<int>(g.points.size()));
      g.points.push_back(p);
    }
  }
  for (Halfedge h : mesh.halfedges()) {
    if (mesh.is_border(h)) continue;
    const int a = corner_of[h.idx()], b = corner_of[mesh.next(h).idx()];
    const Halfedge o = mesh.opposite(h);
    const bool seam = mesh.is_border(o) || g.points[a] != g.points[corner_of[mesh.next(o).idx()]] ||
                      g.points[b] != g.points[corner_of[o.idx()]];
    if (seam) {
      g.boundary.push_back(a);
      g.boundary.push_back(b);
    }
    if (seam || h.idx() < o.idx()) {  // a shared edge once, each side of a seam on its own
      g.edges.push_back(a);
      g.edges.push_back(b);
    }
  }
  return g;
}

// Where the parts of the picture go.
struct PageLayout {
  int size = 0;
  double font = 0, margin = 0, top = 0, bottom = 0, area_right = 0;
  double bar_x = 0, bar_w = 0, label_w = 0, tick_len = 0;
  std::vector<Tick> ticks;
};

PageLayout plan_page(cairo_t* cr, const LayoutOptions& options, const LayoutResult& result,
                     bool has_values) {
  PageLayout page;
  page.size = options.size_px;
  const double size = page.size;
  page.font = std::max(9.0, 0.02 * size);
  page.margin = 0.035 * size;
  page.top = page.margin + (options.title.empty() ? 0.0 : 2.0 * page.font);
  page.bottom = size - page.margin;
  page.area_right = size - page.margin;
  if (has_values) {
    page.ticks = linear_ticks(result.value_min, result.value_max, 6);
    set_font(cr, page.font);
    for (const Tick& t : page.ticks) page.label_w = std::max(page.label_w, tick_label_width(cr, t));
    page.bar_w = 0.03 * size;
    page.tick_len = 0.35 * page.font;
    const double block =
        page.bar_w + page.tick_len + 0.4 * page.font + page.label_w + 2 * page.font;
    page.bar_x = size - page.margin - block;
    page.area_right = page.bar_x - 1.2 * page.margin;
  }
  return page;
}

// Fits the uv bounding box into [margin, area_right] x [top, bottom], aspect kept.
Frame fit_frame(const std::vector<Vec2>& points, const PageLayout& page, double line_width) {
  double umin = points[0].x(), umax = umin, vmin = points[0].y(), vmax = vmin;
  for (const Vec2& p : points) {
    umin = std::min(umin, p.x());
    umax = std::max(umax, p.x());
    vmin = std::min(vmin, p.y());
    vmax = std::max(vmax, p.y());
  }
  const double aw = page.area_right - page.margin - line_width;
  const double ah = page.bottom - page.top - line_width;
  const double du = umax - umin, dv = vmax - vmin;
  Frame frame;
  frame.scale = (du > 0.0 || dv > 0.0)
                    ? std::min(du > 0.0 ? aw / du : 1e300, dv > 0.0 ? ah / dv : 1e300)
                    : 1.0;
  frame.umin = umin;
  frame.vmin = vmin;
  frame.x0 = page.margin + 0.5 * line_width + 0.5 * (aw - du * frame.scale);
  frame.y0 = page.bottom - 0.5 * line_width - 0.5 * (ah - dv * frame.scale);
  return frame;
}

double mean_edge_length(const std::vector<double>& xy, const std::vector<int>& triangles) {
  double sum = 0.0;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    const int a = triangles[i], b = triangles[i % 3 == 2 ? i - 2 : i + 1];
    sum += std::hypot(xy[2 * a] - xy[2 * b], xy[2 * a + 1] - xy[2 * b + 1]);
  }
  return triangles.empty() ? 0.0 : sum / static_cast<double>(triangles.size());
}

// Face ids sorted by colour level (counting sort), and where each level starts.
struct ColourLevels {
  std::vector<int> order;
  std::array<int, kBuckets + 2> start{};
};

ColourLevels sort_by_colour_level(const LayoutOptions& options, LayoutResult& result) {
  const std::size_t nf = options.per_face_values.size();
  const double lo = result.value_min, hi = result.value_max;
  ColourLevels levels;
  std::vector<int> bucket(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const double v = options.per_face_values[f];
    int b = kNanBucket;
    if (std::isnan(v)) {
      ++result.values_nan;
    } else {
      if (v < lo) ++result.values_below;
      if (v > hi) ++result.values_above;
      const double t = std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
      b = std::min(kBuckets - 1, static_cast<int>(t * kBuckets));
    }
    bucket[f] = b;
    ++levels.start[b + 1];
  }
  for (int b = 0; b <= kBuckets; ++b) levels.start[b + 1] += levels.start[b];
  levels.order.resize(nf);
  std::array<int, kBuckets + 2> fill = levels.start;
  for (std::size_t f = 0; f < nf; ++f) levels.order[fill[bucket[f]]++] = static_cast<int>(f);
  return levels;
}

// Faces batched per colour level, so that a million faces take 257 fills.
void fill_faces(cairo_t* cr, const Canvas& canvas, const std::vector<double>& xy,
                const std::vector<int>& triangles, const LayoutOptions& options,
                LayoutResult& result) {
  cairo_set_fill_rule(cr, CAIRO_FILL_RULE_WINDING);
  // Exact pixel-centre coverage: no seams between neighbouring faces of different colours.
  if (canvas.is_raster()) cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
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
  const std::size_t nf = triangles.size() / 3;
  if (options.per_face_values.empty()) {
    for (std::size_t f = 0; f < nf; ++f) add_triangle(cr, xy, &triangles[3 * f]);
    fill_batch(kNeutralFace);
  } else {
    const ColourLevels levels = sort_by_colour_level(options, result);
    for (int b = 0; b <= kBuckets; ++b) {
      if (levels.start[b] == levels.start[b + 1]) continue;
      for (int i = levels.start[b]; i < levels.start[b + 1]; ++i) {
        add_triangle(cr, xy, &triangles[3 * levels.order[i]]);
      }
      fill_batch(bucket_color(options.colormap, b));
    }
  }
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
}

void add_segments(cairo_t* cr, const std::vector<double>& xy, const std::vector<int>& segments) {
  for (std::size_t i = 0; i + 1 < segments.size(); i += 2) {
    const int a = segments[i], b = segments[i + 1];
    cairo_move_to(cr, xy[2 * a], xy[2 * a + 1]);
    cairo_line_to(cr, xy[2 * b], xy[2 * b + 1]);
  }
}

void stroke_edges(cairo_t* cr, const std::vector<double>& xy, const std::vector<int>& edges,
                  double mean_edge_px) {
  add_segments(cr, xy, edges);
  cairo_set_line_width(cr, std::clamp(mean_edge_px / 10.0, 0.35, 1.0));
  cairo_set_source_rgba(cr, 0.0, 0.0, 0.0, std::clamp(mean_edge_px / 25.0, 0.15, 0.45));
  cairo_stroke(cr);
}

void stroke_boundary(cairo_t* cr, const std::vector<double>& xy, const std::vector<int>& boundary,
                     double width) {
  add_segments(cr, xy, boundary);  // round caps and joins: the segments read as closed loops
  cairo_set_line_width(cr, width);
  set_color(cr, kInk);
  cairo_stroke(cr);
}

// Highlighted (flipped) faces on top, outlined so that tiny ones stay visible, and their legend.
void draw_highlights(cairo_t* cr, const std::vector<double>& xy, const std::vector<int>& triangles,
                     const LayoutOptions& options, const PageLayout& page) {
  if (options.highlight_faces.empty()) return;
  for (int f : options.highlight_faces) add_triangle(cr, xy, &triangles[3 * f]);
  set_color(cr, options.highlight_color);
  cairo_fill_preserve(cr);
  cairo_set_line_width(cr, std::max(1.0, 0.001 * page.size));
  cairo_stroke(cr);
  if (options.highlight_label.empty()) return;
  const double small = 0.85 * page.font;
  const double cy = page.size - 0.5 * page.margin;
  cairo_rectangle(cr, page.margin, cy - 0.4 * small, 0.8 * small, 0.8 * small);
  set_color(cr, options.highlight_color);
  cairo_fill(cr);
  set_color(cr, kInk);
  set_font(cr, small);
  draw_text(cr, page.margin + 1.3 * small, cy,
            options.highlight_label + ": " + std::to_string(options.highlight_faces.size()), 0.0,
            0.5);
}

// The title, centred on top; a title wider than the picture's margins is drawn smaller to fit.
void draw_title(cairo_t* cr, const std::string& title, const PageLayout& page) {
  if (title.empty()) return;
  double font = 1.35 * page.font;
  set_font(cr, font, true);
  const double room = page.size - 2.0 * page.margin;
  const double width = text_width(cr, title);
  if (width > room) {
    font *= room / width;
    set_font(cr, font, true);
  }
  set_color(cr, kInk);
  draw_text(cr, 0.5 * page.size, page.margin, title, 0.5, 0.0);
}

// One rectangle per colour level, ticks, the label, and arrows for clamped values.
void draw_colour_bar(cairo_t* cr, const LayoutOptions& options, const LayoutResult& result,
                     const PageLayout& page) {
  const double lo = result.value_min, hi = result.value_max;
  const double bar_top = page.top + 0.08 * (page.bottom - page.top);
  const double bar_bottom = page.bottom - 0.08 * (page.bottom - page.top);
  const double bar_h = bar_bottom - bar_top, bar_x = page.bar_x, bar_w = page.bar_w;
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
  for (int b = 0; b < kBuckets; ++b) {
    const double y1 = bar_bottom - bar_h * b / kBuckets;
    const double y0 = bar_bottom - bar_h * (b + 1) / kBuckets;
    cairo_rectangle(cr, bar_x, y0, bar_w, y1 - y0 + 0.5);  // overlap: no gaps between levels
    set_color(cr, bucket_color(options.colormap, b));
    cairo_fill(cr);
  }
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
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
  if (result.values_above > 0) {
    draw_arrow(bar_top, 1.0, bucket_color(options.colormap, kBuckets - 1));
  }
  if (result.values_below > 0) draw_arrow(bar_bottom, -1.0, bucket_color(options.colormap, 0));
  cairo_rectangle(cr, bar_x, bar_top, bar_w, bar_h);
  cairo_set_line_width(cr, 1.0);
  set_color(cr, kInk);
  cairo_stroke(cr);
  set_font(cr, page.font);
  const double label_x = bar_x + bar_w + page.tick_len + 0.4 * page.font;
  for (const Tick& t : page.ticks) {
    const double y = bar_bottom - (t.value - lo) / (hi - lo) * bar_h;
    cairo_move_to(cr, bar_x + bar_w, y);
    cairo_line_to(cr, bar_x + bar_w + page.tick_len, y);
    cairo_stroke(cr);
    draw_tick_label(cr, label_x, y, t, 0.0, 0.5);
  }
  if (!options.value_label.empty()) {
    draw_text_vertical(cr, label_x + page.label_w + 1.1 * page.font, 0.5 * (bar_top + bar_bottom),
                       options.value_label);
  }
}

LayoutResult draw_layout(const LayoutGeometry& geometry, const LayoutOptions& options) {
  LayoutResult result;
  const bool has_values = !options.per_face_values.empty();
  if (has_values) std::tie(result.value_min, result.value_max) = choose_range(options);
  check_output_path(options.path);

  Canvas canvas(options.path, options.size_px, options.size_px);
  cairo_t* cr = canvas.cr();
  result.width = result.height = options.size_px;
  const PageLayout page = plan_page(cr, options, result, has_values);
  const double boundary_width = std::max(1.5, 0.0025 * page.size);
  const Frame frame = fit_frame(geometry.points, page, boundary_width);
  std::vector<double> xy(2 * geometry.points.size());
  for (std::size_t i = 0; i < geometry.points.size(); ++i) {
    xy[2 * i] = frame.x(geometry.points[i]);
    xy[2 * i + 1] = frame.y(geometry.points[i]);
  }
  const std::size_t nf = geometry.triangles.size() / 3;
  const double mean_edge_px = mean_edge_length(xy, geometry.triangles);
  result.edges_drawn = options.draw_edges.value_or(nf <= kAutoEdgeFaceLimit && mean_edge_px >= 2.0);

  fill_faces(cr, canvas, xy, geometry.triangles, options, result);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  if (result.edges_drawn) stroke_edges(cr, xy, geometry.edges, mean_edge_px);
  if (options.draw_boundary) {
    stroke_boundary(cr, xy, geometry.boundary, boundary_width);
    result.boundary_edges = geometry.boundary.size() / 2;
  }
  draw_highlights(cr, xy, geometry.triangles, options, page);
  draw_title(cr, options.title, page);
  if (has_values) draw_colour_bar(cr, options, result, page);
  canvas.save();
  return result;
}

}  // namespace

LayoutResult draw_uv_layout(const SurfaceMesh& mesh, const std::vector<Vec2>& uv,
                            const LayoutOptions& options) {
  check_options(options, mesh.number_of_faces());
  check_mesh(mesh);
  return draw_layout(per_vertex_geometry(mesh, uv), options);
}

LayoutResult draw_uv_layout(const SurfaceMesh& mesh,
                            const std::vector<std::array<Vec2, 3>>& corner_uv,
                            const LayoutOptions& options) {
  check_options(options, mesh.number_of_faces());
  check_mesh(mesh);
  return draw_layout(per_corner_geometry(mesh, corner_uv), options);
}

}  // namespace mercator
