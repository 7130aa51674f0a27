#include <mercator/error.hpp>
#include <mercator/render/plot.hpp>

#include "render/drawing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace mercator {
namespace {

using namespace render_detail;

const Rgb kInk{0.13, 0.13, 0.13};
const Rgb kGrid{0.88, 0.88, 0.88};
const Rgb kBar{0.30, 0.47, 0.66};
// The ten "tableau" category colours.
constexpr std::array<Rgb, 10> kPalette{{{0.122, 0.467, 0.706},
                                        {1.000, 0.498, 0.055},
                                        {0.173, 0.627, 0.173},
                                        {0.839, 0.153, 0.157},
                                        {0.580, 0.404, 0.741},
                                        {0.549, 0.337, 0.294},
                                        {0.890, 0.467, 0.761},
                                        {0.498, 0.498, 0.498},
                                        {0.737, 0.741, 0.133},
                                        {0.090, 0.745, 0.812}}};

struct Axis {
  double lo = 0.0, hi = 1.0;
  bool log = false;
  double p0 = 0.0, p1 = 1.0;  // picture coordinates of lo and hi
  [[nodiscard]] double map(double v) const {
    const double t = log ? (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo))
                         : (v - lo) / (hi - lo);
    return p0 + t * (p1 - p0);
  }
  [[nodiscard]] std::vector<Tick> ticks(int target) const {
    return log ? log_ticks(lo, hi) : linear_ticks(lo, hi, target);
  }
};

// Range of data values [lo, hi] as an axis: whole decades on a log axis, padded on a linear one.
void set_range(Axis& axis, double lo, double hi, bool pad, bool decades) {
  if (!(lo <= hi)) {  // no data
    lo = axis.log ? 1.0 : 0.0;
    hi = axis.log ? 10.0 : 1.0;
  }
  if (axis.log) {
    if (decades) {
      lo = std::pow(10.0, std::floor(std::log10(lo) + 1e-9));
      hi = std::pow(10.0, std::ceil(std::log10(hi) - 1e-9));
    }
    // Whole decades of finite doubles: 10^309 would be infinite.
    lo = std::clamp(lo, std::numeric_limits<double>::denorm_min(), 1e307);
    hi = std::min(hi, std::numeric_limits<double>::max());
    if (!(hi > lo)) hi = lo * 10.0;
  } else {
    if (!(hi - lo > kRelativeResolution * std::max(std::abs(lo), std::abs(hi)))) {
      const double d = lo != 0.0 ? 0.1 * std::abs(lo) : 1.0;
      lo -= d;
      hi += d;
    } else if (pad && std::isfinite(0.05 * (hi - lo))) {
      const double d = 0.05 * (hi - lo);
      lo -= d;
      hi += d;
    }
  }
  axis.lo = lo;
  axis.hi = hi;
}

struct Frame {
  Axis x, y;
  double font = 12.0;
  double left = 0, right = 0, top = 0, bottom = 0;
  std::vector<Tick> xt, yt;
};

// Lays out the plot rectangle (room for title, labels and tick labels) and draws the grid.
Frame layout_frame(Canvas& canvas, Axis x, Axis y, const std::string& title,
                   const std::string& x_label, const std::string& y_label) {
  cairo_t* cr = canvas.cr();
  const double w = canvas.width(), h = canvas.height();
  Frame f;
  f.x = x;
  f.y = y;
  f.font = std::clamp(0.028 * h, 9.0, 48.0);
  const double font = f.font;
  set_font(cr, font);
  f.top = title.empty() ? 1.2 * font : 2.6 * font;
  f.bottom = h - (0.8 * font + 1.6 * font + (x_label.empty() ? 0.0 : 1.5 * font));
  f.yt = f.y.ticks(std::max(2, static_cast<int>((f.bottom - f.top) / (3.0 * font))));
  double label_w = 0.0;
  for (const Tick& t : f.yt) {
    if (!t.label.empty()) label_w = std::max(label_w, tick_label_width(cr, t));
  }
  f.left = 0.8 * font + (y_label.empty() ? 0.0 : 1.6 * font) + label_w + 0.8 * font;
  f.right = w - 1.8 * font;
  f.xt = f.x.ticks(std::max(2, static_cast<int>((f.right - f.left) / (7.0 * font))));
  f.x.p0 = f.left;
  f.x.p1 = f.right;
  f.y.p0 = f.bottom;
  f.y.p1 = f.top;

  const bool raster = canvas.is_raster();
  auto crisp = [raster](double v) { return raster ? std::floor(v) + 0.5 : v; };
  cairo_set_line_width(cr, 1.0);
  for (const Tick& t : f.xt) {
    const double px = crisp(f.x.map(t.value));
    cairo_move_to(cr, px, f.top);
    cairo_line_to(cr, px, f.bottom);
    set_color(cr, kGrid, t.major ? 1.0 : 0.5);
    cairo_stroke(cr);
  }
  for (const Tick& t : f.yt) {
    const double py = crisp(f.y.map(t.value));
    cairo_move_to(cr, f.left, py);
    cairo_line_to(cr, f.right, py);
    set_color(cr, kGrid, t.major ? 1.0 : 0.5);
    cairo_stroke(cr);
  }
  if (!title.empty()) {
    set_color(cr, kInk);
    set_font(cr, 1.25 * font, true);
    draw_text(cr, 0.5 * (f.left + f.right), 0.7 * font, title, 0.5, 0.0);
    set_font(cr, font);
  }
  return f;
}

// Axes box, ticks and labels, drawn over the data.
void draw_axes(Canvas& canvas, const Frame& f, const std::string& x_label,
               const std::string& y_label) {
  cairo_t* cr = canvas.cr();
  const bool raster = canvas.is_raster();
  auto crisp = [raster](double v) { return raster ? std::floor(v) + 0.5 : v; };
  const double font = f.font;
  set_font(cr, font);
  set_color(cr, kInk);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, crisp(f.left), crisp(f.top), std::round(f.right - f.left),
                  std::round(f.bottom - f.top));
  cairo_stroke(cr);
  for (const Tick& t : f.xt) {
    const double px = crisp(f.x.map(t.value));
    const double len = (t.major ? 0.4 : 0.22) * font;
    cairo_move_to(cr, px, f.bottom);
    cairo_line_to(cr, px, f.bottom + len);
    cairo_stroke(cr);
    if (!t.label.empty()) draw_tick_label(cr, px, f.bottom + 0.55 * font, t, 0.5, 0.0);
  }
  for (const Tick& t : f.yt) {
    const double py = crisp(f.y.map(t.value));
    const double len = (t.major ? 0.4 : 0.22) * font;
    cairo_move_to(cr, f.left, py);
    cairo_line_to(cr, f.left - len, py);
    cairo_stroke(cr);
    if (!t.label.empty()) draw_tick_label(cr, f.left - 0.6 * font, py, t, 1.0, 0.5);
  }
  if (!x_label.empty()) {
    draw_text(cr, 0.5 * (f.left + f.right), canvas.height() - 0.6 * font, x_label, 0.5, 1.0);
  }
  if (!y_label.empty()) {
    draw_text_vertical(cr, 1.4 * font, 0.5 * (f.top + f.bottom), y_label);
  }
}

void check_size(int w, int h) {
  if (w < 200 || w > 16384 || h < 150 || h > 16384) {
    throw InputError("plot size " + std::to_string(w) + " x " + std::to_string(h) +
                     " is out of range; use 200 .. 16384 x 150 .. 16384");
  }
}

}  // namespace

PlotResult plot_lines(const PlotOptions& options) {
  output_format(options.path);
  check_size(options.width_px, options.height_px);
  for (std::size_t s = 0; s < options.series.size(); ++s) {
    const PlotSeries& series = options.series[s];
    if (series.xs.size() != series.ys.size()) {
      throw InputError("plot_lines: series " + std::to_string(s) + " '" + series.name + "' has " +
                       std::to_string(series.xs.size()) + " x values but " +
                       std::to_string(series.ys.size()) + " y values");
    }
  }
  check_output_path(options.path);

  PlotResult result;
  auto valid = [&](double x, double y) {
    return std::isfinite(x) && std::isfinite(y) && (!options.log_x || x > 0.0) &&
           (!options.log_y || y > 0.0);
  };
  constexpr double inf = std::numeric_limits<double>::infinity();
  double xlo = inf, xhi = -inf, ylo = inf, yhi = -inf;
  for (const PlotSeries& series : options.series) {
    for (std::size_t i = 0; i < series.xs.size(); ++i) {
      const double x = series.xs[i], y = series.ys[i];
      if (!valid(x, y)) {
        ++result.points_skipped;
        continue;
      }
      ++result.points_drawn;
      xlo = std::min(xlo, x);
      xhi = std::max(xhi, x);
      ylo = std::min(ylo, y);
      yhi = std::max(yhi, y);
    }
  }
  if (result.points_skipped > 0) {
    result.warnings.push_back(std::to_string(result.points_skipped) +
                              " points were left out (not finite, or <= 0 on a log axis)");
  }
  if (result.points_drawn == 0)
    result.warnings.emplace_back("no drawable points; empty axes drawn");

  Axis xa, ya;
  xa.log = options.log_x;
  ya.log = options.log_y;
  set_range(xa, xlo, xhi, false, true);
  set_range(ya, ylo, yhi, true, true);
  result.x_min = xa.lo;
  result.x_max = xa.hi;
  result.y_min = ya.lo;
  result.y_max = ya.hi;

  Canvas canvas(options.path, options.width_px, options.height_px);
  cairo_t* cr = canvas.cr();
  const Frame f = layout_frame(canvas, xa, ya, options.title, options.x_label, options.y_label);
  const double line_width = std::max(1.5, canvas.height() / 300.0);

  cairo_save(cr);
  cairo_rectangle(cr, f.left, f.top, f.right - f.left, f.bottom - f.top);
  cairo_clip(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (std::size_t s = 0; s < options.series.size(); ++s) {
    const PlotSeries& series = options.series[s];
    const Rgb& color = kPalette[s % kPalette.size()];
    std::size_t count = 0;
    bool pen_down = false;
    for (std::size_t i = 0; i < series.xs.size(); ++i) {
      const double x = series.xs[i], y = series.ys[i];
      if (!valid(x, y)) {  // break the line here
        pen_down = false;
        continue;
      }
      ++count;
      const double px = f.x.map(x), py = f.y.map(y);
      if (pen_down) {
        cairo_line_to(cr, px, py);
      } else {
        cairo_move_to(cr, px, py);
        cairo_line_to(cr, px, py);  // a lone point still shows with round caps
        pen_down = true;
      }
    }
    set_color(cr, color);
    cairo_set_line_width(cr, line_width);
    cairo_stroke(cr);
    if (count > 0 && count <= 40) {
      for (std::size_t i = 0; i < series.xs.size(); ++i) {
        if (!valid(series.xs[i], series.ys[i])) continue;
        const double px = f.x.map(series.xs[i]), py = f.y.map(series.ys[i]);
        cairo_new_sub_path(cr);
        cairo_arc(cr, px, py, 1.6 * line_width, 0.0, 2.0 * M_PI);
      }
      cairo_fill(cr);
    }
  }
  cairo_restore(cr);
  draw_axes(canvas, f, options.x_label, options.y_label);

  // Legend, top right inside the plot.
  std::vector<std::size_t> named;
  for (std::size_t s = 0; s < options.series.size(); ++s) {
    if (!options.series[s].name.empty()) named.push_back(s);
  }
  if (!named.empty()) {
    const double font = f.font;
    set_font(cr, font);
    double name_w = 0.0;
    for (std::size_t s : named) name_w = std::max(name_w, text_width(cr, options.series[s].name));
    const double row = 1.45 * font, pad = 0.6 * font, swatch = 2.0 * font;
    const double box_w = pad + swatch + 0.5 * font + name_w + pad;
    const double box_h = 2 * pad + row * static_cast<double>(named.size()) - 0.45 * font;
    // The corner whose box covers the fewest samples of the drawn lines (top right on ties).
    const double inset = 0.6 * font;
    const std::array<std::array<double, 2>, 4> corners{
        {{f.right - inset - box_w, f.top + inset},
         {f.left + inset, f.top + inset},
         {f.right - inset - box_w, f.bottom - inset - box_h},
         {f.left + inset, f.bottom - inset - box_h}}};
    std::array<std::size_t, 4> covered{};
    auto sample = [&](double px, double py) {
      for (std::size_t c = 0; c < 4; ++c) {
        if (px >= corners[c][0] && px <= corners[c][0] + box_w && py >= corners[c][1] &&
            py <= corners[c][1] + box_h) {
          ++covered[c];
        }
      }
    };
    for (const PlotSeries& series : options.series) {
      bool have_previous = false;
      double qx = 0.0, qy = 0.0;
      for (std::size_t i = 0; i < series.xs.size(); ++i) {
        if (!valid(series.xs[i], series.ys[i])) {
          have_previous = false;
          continue;
        }
        const double px = f.x.map(series.xs[i]), py = f.y.map(series.ys[i]);
        if (have_previous) {
          for (int k = 1; k <= 8; ++k) sample(qx + k / 8.0 * (px - qx), qy + k / 8.0 * (py - qy));
        } else {
          sample(px, py);
        }
        qx = px;
        qy = py;
        have_previous = true;
      }
    }
    const std::size_t best = static_cast<std::size_t>(
        std::min_element(covered.begin(), covered.end()) - covered.begin());
    const double bx = corners[best][0], by = corners[best][1];
    cairo_rectangle(cr, bx, by, box_w, box_h);
    cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.88);
    cairo_fill_preserve(cr);
    set_color(cr, {0.7, 0.7, 0.7});
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
    for (std::size_t k = 0; k < named.size(); ++k) {
      const double cy = by + pad + 0.5 * font + row * static_cast<double>(k);
      cairo_move_to(cr, bx + pad, cy);
      cairo_line_to(cr, bx + pad + swatch, cy);
      set_color(cr, kPalette[named[k] % kPalette.size()]);
      cairo_set_line_width(cr, line_width);
      cairo_stroke(cr);
      set_color(cr, kInk);
      draw_text(cr, bx + pad + swatch + 0.5 * font, cy, options.series[named[k]].name, 0.0, 0.5);
    }
  }
  canvas.save();
  return result;
}

PlotResult plot_histogram(const HistogramPlotOptions& options) {
  output_format(options.path);
  check_size(options.width_px, options.height_px);
  const auto& edges = options.bin_edges;
  const auto& counts = options.counts;
  if (counts.empty() || edges.size() != counts.size() + 1) {
    throw InputError("plot_histogram: " + std::to_string(edges.size()) + " bin edges for " +
                     std::to_string(counts.size()) +
                     " counts; pass at least one bin and one more edge than counts");
  }
  for (std::size_t i = 0; i < edges.size(); ++i) {
    if (!std::isfinite(edges[i]) || (options.log_x && edges[i] <= 0.0) ||
        (i > 0 && !(edges[i] > edges[i - 1]))) {
      throw InputError("plot_histogram: bin edge " + std::to_string(i) + " (" +
                       std::to_string(edges[i]) + ") must be finite, larger than the one before" +
                       (options.log_x ? " and > 0 on a log axis" : ""));
    }
  }
  double cmax = 0.0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (!std::isfinite(counts[i]) || counts[i] < 0.0) {
      throw InputError("plot_histogram: count " + std::to_string(i) + " (" +
                       std::to_string(counts[i]) + ") must be finite and >= 0");
    }
    cmax = std::max(cmax, counts[i]);
  }
  check_output_path(options.path);

  PlotResult result;
  Axis xa, ya;
  xa.log = options.log_x;
  set_range(xa, edges.front(), edges.back(), false, false);
  set_range(ya, 0.0, cmax > 0.0 ? 1.06 * cmax : 1.0, false, false);
  result.x_min = xa.lo;
  result.x_max = xa.hi;
  result.y_min = ya.lo;
  result.y_max = ya.hi;
  result.points_drawn = counts.size();

  Canvas canvas(options.path, options.width_px, options.height_px);
  cairo_t* cr = canvas.cr();
  const Frame f = layout_frame(canvas, xa, ya, options.title, options.x_label, options.y_label);
  double min_bar_w = 1e300;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const double x0 = f.x.map(edges[i]), x1 = f.x.map(edges[i + 1]);
    min_bar_w = std::min(min_bar_w, x1 - x0);
    if (counts[i] > 0.0) {
      cairo_rectangle(cr, x0, f.y.map(counts[i]), x1 - x0, f.bottom - f.y.map(counts[i]));
    }
  }
  set_color(cr, kBar);
  if (min_bar_w > 4.0) {  // thin white gaps separate the bars when there is room
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
  } else {
    cairo_fill(cr);
  }
  draw_axes(canvas, f, options.x_label, options.y_label);
  canvas.save();
  return result;
}

}  // namespace mercator
