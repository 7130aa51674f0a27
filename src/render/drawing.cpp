#include "render/drawing.hpp"

#include <mercator/core/atomic_file.hpp>
#include <mercator/error.hpp>

#include <cairo-pdf.h>
#include <cairo-svg.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

namespace mercator::render_detail {
namespace fs = std::filesystem;

OutputFormat output_format(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".png") return OutputFormat::png;
  if (ext == ".svg") return OutputFormat::svg;
  if (ext == ".pdf") return OutputFormat::pdf;
  throw InputError("cannot write picture '" + path.string() + "': unknown extension '" +
                   path.extension().string() + "'; use .png, .svg or .pdf");
}

OutputFormat check_output_path(const fs::path& path) {
  const OutputFormat format = output_format(path);
  const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw IOError("cannot write '" + path.string() + "': folder '" + folder.string() +
                  "' does not exist; create it first");
  }
  return format;
}

namespace {

cairo_status_t append_to_string(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

Canvas::Canvas(const fs::path& path, int width, int height)
    : path_(path), format_(check_output_path(path)), width_(width), height_(height) {
  switch (format_) {
    case OutputFormat::png:
      surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
      break;
    case OutputFormat::svg:
      surface_ = cairo_svg_surface_create_for_stream(append_to_string, &bytes_, width, height);
      cairo_svg_surface_set_document_unit(surface_, CAIRO_SVG_UNIT_PX);
      break;
    case OutputFormat::pdf:
      surface_ = cairo_pdf_surface_create_for_stream(append_to_string, &bytes_, width, height);
      break;
  }
  if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_surface_status(surface_));
    cairo_surface_destroy(surface_);
    throw IOError("cannot render '" + path.string() + "' (" + std::to_string(width) + " x " +
                  std::to_string(height) + "): " + why);
  }
  cr_ = cairo_create(surface_);
  // White background, also for vector formats (viewers differ in what they show otherwise).
  cairo_set_source_rgb(cr_, 1.0, 1.0, 1.0);
  cairo_paint(cr_);
}

Canvas::~Canvas() {
  if (cr_ != nullptr) cairo_destroy(cr_);
  if (surface_ != nullptr) cairo_surface_destroy(surface_);
}

void Canvas::save() {
  cairo_status_t status = cairo_status(cr_);
  if (status == CAIRO_STATUS_SUCCESS) {
    cairo_surface_flush(surface_);
    if (format_ == OutputFormat::png) {
      status = cairo_surface_write_to_png_stream(surface_, append_to_string, &bytes_);
    } else {
      cairo_surface_finish(surface_);
      status = cairo_surface_status(surface_);
    }
  }
  if (status != CAIRO_STATUS_SUCCESS) {
    throw IOError("cannot render '" + path_.string() + "': " + cairo_status_to_string(status));
  }
  write_file_atomically(
      path_,
      [this](std::ostream& out) {
        out.write(bytes_.data(), static_cast<std::streamsize>(bytes_.size()));
      },
      true);
}

void set_color(cairo_t* cr, const Rgb& c, double alpha) {
  cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
}

void set_font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

double text_width(cairo_t* cr, const std::string& text) {
  cairo_text_extents_t te;
  cairo_text_extents(cr, text.c_str(), &te);
  return te.x_advance;
}

double draw_text(cairo_t* cr, double x, double y, const std::string& text, double ax, double ay) {
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  const double w = text_width(cr, text);
  cairo_move_to(cr, x - ax * w, y + fe.ascent - ay * (fe.ascent + fe.descent));
  cairo_show_text(cr, text.c_str());
  cairo_new_path(cr);
  return w;
}

void draw_text_vertical(cairo_t* cr, double x, double y, const std::string& text) {
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, -M_PI / 2.0);
  draw_text(cr, 0.0, 0.0, text, 0.5, 0.5);
  cairo_restore(cr);
}

namespace {

std::string format_value(double v, double step) {
  char buffer[64];
  const double magnitude = std::max(std::abs(v), std::abs(step));
  if (magnitude >= 1e6 || step < 1e-5) {
    std::snprintf(buffer, sizeof buffer, "%.3g", v);
  } else {
    const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  }
  std::string s = buffer;
  if (s.starts_with("-") && s.find_first_not_of("-0.") == std::string::npos) {
    s.erase(0, 1);
  }
  return s;
}

std::string exponent_text(int e) {
  std::string s = std::to_string(std::abs(e));
  return e < 0 ? "\u2212" + s : s;  // a real minus sign
}

}  // namespace

std::vector<Tick> linear_ticks(double lo, double hi, int target) {
  std::vector<Tick> ticks;
  auto single = [&ticks](double v) {
    ticks.push_back({v, format_value(v, std::max(std::abs(v), 1.0) * 0.01)});
    return ticks;
  };
  if (!std::isfinite(lo) && !std::isfinite(hi)) return ticks;  // nothing to label
  if (!std::isfinite(lo) || !std::isfinite(hi)) return single(std::isfinite(lo) ? lo : hi);
  if (!(hi > lo)) return single(lo);
  // A width below the doubles' resolution at lo (or that overflows) has no 1-2-5 steps: the tick
  // index k = lo / step would pass 2^53, where k + 1 == k. One tick at the centre instead.
  const double width = hi - lo;
  if (!std::isfinite(width) || width <= kRelativeResolution * std::max(std::abs(lo), std::abs(hi)))
    return single(std::isfinite(width) ? lo + 0.5 * width : 0.5 * lo + 0.5 * hi);
  target = std::max(target, 1);
  const double raw = width / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / magnitude;
  const double step = (norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0) * magnitude;
  const double first = std::ceil(lo / step - 1e-9);
  const double last = std::floor(hi / step + 1e-9);
  // A subnormal width gives step 0 or NaN; at most ~2 * target steps fit into a normal one.
  const double count = last - first;
  if (!(step > 0.0) || !std::isfinite(step) || !(count >= 0.0) || count > 4.0 * target + 8.0)
    return single(lo + 0.5 * width);
  for (int i = 0; i <= static_cast<int>(count); ++i) {
    double v = (first + i) * step;
    if (std::abs(v) < step * 1e-9) v = 0.0;
    ticks.push_back({v, format_value(v, step)});
  }
  return ticks;
}

std::vector<Tick> log_ticks(double lo, double hi) {
  std::vector<Tick> ticks;
  // Decades of finite positive doubles only (an infinite or NaN end would overflow the int).
  if (!(lo > 0.0) || !std::isfinite(lo)) lo = std::numeric_limits<double>::denorm_min();
  if (!std::isfinite(hi)) hi = std::numeric_limits<double>::max();
  if (!(hi >= lo)) hi = lo;
  const int e0 = static_cast<int>(std::ceil(std::log10(lo) - 1e-9));
  const int e1 = static_cast<int>(std::floor(std::log10(hi) + 1e-9));
  const int decades = e1 - e0 + 1;
  if (decades < 2) {
    // Less than a decade shows: label 1..9 times the power of ten like a linear axis.
    const int d = static_cast<int>(std::floor(std::log10(lo) + 1e-9));
    std::vector<double> values;
    for (int e = d; e <= d + 1; ++e) {
      for (int m = 1; m <= 9; ++m) {
        const double v = m * std::pow(10.0, e);
        if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) values.push_back(v);
      }
    }
    const bool thin = values.size() > 7;
    for (double v : values) {
      const double m = v / std::pow(10.0, std::floor(std::log10(v) + 1e-9));
      const bool keep =
          !thin || std::abs(m - 1) < 1e-6 || std::abs(m - 2) < 1e-6 || std::abs(m - 5) < 1e-6;
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, "%g", v);
      ticks.push_back({v, keep ? buffer : "", keep});
    }
    return ticks;
  }
  const int every = std::max(1, (decades + 7) / 8);
  for (int e = e0; e <= e1; ++e) {
    if (((e % every) + every) % every != 0) continue;
    ticks.push_back({std::pow(10.0, e), "10", true, true, e});
  }
  if (every == 1 && decades <= 7) {
    for (int e = e0 - 1; e <= e1; ++e) {
      for (int m = 2; m <= 9; ++m) {
        const double v = m * std::pow(10.0, e);
        if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push_back({v, "", false});
      }
    }
  }
  return ticks;
}

namespace {

double font_size(cairo_t* cr) {
  cairo_matrix_t m;
  cairo_get_font_matrix(cr, &m);
  return m.yy;
}

}  // namespace

double tick_label_width(cairo_t* cr, const Tick& tick) {
  if (!tick.power_of_ten) return text_width(cr, tick.label);
  const double size = font_size(cr);
  double w = text_width(cr, "10");
  cairo_set_font_size(cr, 0.7 * size);
  w += text_width(cr, exponent_text(tick.exponent));
  cairo_set_font_size(cr, size);
  return w;
}

void draw_tick_label(cairo_t* cr, double x, double y, const Tick& tick, double ax, double ay) {
  if (!tick.power_of_ten) {
    draw_text(cr, x, y, tick.label, ax, ay);
    return;
  }
  const double size = font_size(cr);
  const double w = tick_label_width(cr, tick);
  const double left = x - ax * w;
  const double base_width = draw_text(cr, left, y, "10", 0.0, ay);
  cairo_set_font_size(cr, 0.7 * size);
  // The exponent sits raised by about half the digit height.
  draw_text(cr, left + base_width, y - 0.45 * size, exponent_text(tick.exponent), 0.0, ay);
  cairo_set_font_size(cr, size);
}

}  // namespace mercator::render_detail
