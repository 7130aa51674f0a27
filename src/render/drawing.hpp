// Private helpers of the render module: output surfaces written atomically, text, axis ticks.
#pragma once

#include <mercator/render/colormap.hpp>

#include <cairo.h>

#include <filesystem>
#include <string>
#include <vector>

namespace mercator::render_detail {

enum class OutputFormat { png, svg, pdf };

//! The format named by the file extension (case-insensitive).
//! \throw InputError for anything but .png, .svg, .pdf.
OutputFormat output_format(const std::filesystem::path& path);

//! Checks the extension (InputError) and that the target folder exists (IOError) before any
//! rendering work is done.
OutputFormat check_output_path(const std::filesystem::path& path);

//! A cairo surface of the file's format whose bytes go to memory; save() writes them atomically.
class Canvas {
 public:
  Canvas(const std::filesystem::path& path, int width, int height);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  [[nodiscard]] cairo_t* cr() const { return cr_; }
  [[nodiscard]] OutputFormat format() const { return format_; }
  [[nodiscard]] bool is_raster() const { return format_ == OutputFormat::png; }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }

  //! Finishes the surface and writes the file (temporary file + rename).
  //! \throw IOError if cairo failed or the file cannot be written.
  void save();

 private:
  std::filesystem::path path_;
  OutputFormat format_;
  int width_;
  int height_;
  std::string bytes_;
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

void set_color(cairo_t* cr, const Rgb& c, double alpha = 1.0);

//! Sans-serif font of the given pixel size.
void set_font(cairo_t* cr, double size, bool bold = false);

//! Draws text with its anchor at (x, y): ax = 0 left, 0.5 centre, 1 right edge; ay = 0 top of
//! the font's ascent, 0.5 middle, 1 bottom of the descent. Returns the text width.
double draw_text(cairo_t* cr, double x, double y, const std::string& text, double ax, double ay);

//! Same, rotated 90 degrees counter-clockwise (reading bottom to top), anchored at its centre.
void draw_text_vertical(cairo_t* cr, double x, double y, const std::string& text);

[[nodiscard]] double text_width(cairo_t* cr, const std::string& text);

//! One axis tick. A label with power_of_ten set is drawn as 10 with a superscript exponent.
struct Tick {
  double value = 0.0;
  std::string label;  //!< empty for minor ticks
  bool major = true;
  bool power_of_ten = false;
  int exponent = 0;
};

//! Ranges narrower than this times their magnitude are drawn as one value (a double has ~16
//! digits: finer 1-2-5 steps cannot be told apart, and counting them would not terminate).
inline constexpr double kRelativeResolution = 1e-12;

//! Ticks at 1, 2 or 5 times a power of ten inside [lo, hi], about `target` of them (at most
//! 4 target + 9). A range too narrow for steps (see kRelativeResolution), a subnormal or
//! overflowing width gives one tick at its centre; NaN or infinite ends are skipped.
[[nodiscard]] std::vector<Tick> linear_ticks(double lo, double hi, int target);

//! Major ticks at powers of ten inside [lo, hi] (every k-th decade when there are many), minor
//! ticks at 2..9 times them when few decades show. lo > 0; a non-positive or non-finite end is
//! clamped to the finite positive doubles.
[[nodiscard]] std::vector<Tick> log_ticks(double lo, double hi);

//! Width and drawing of a tick label (handles the power-of-ten form).
[[nodiscard]] double tick_label_width(cairo_t* cr, const Tick& tick);
void draw_tick_label(cairo_t* cr, double x, double y, const Tick& tick, double ax, double ay);

}  // namespace mercator::render_detail
