#include <mercator/error.hpp>
#include <mercator/render/texture.hpp>

#include "render/drawing.hpp"

#include <string>

namespace mercator {

void write_checkerboard_texture(const std::filesystem::path& path, const CheckerOptions& options) {
  using namespace render_detail;
  output_format(path);
  const int n = options.size_px;
  if (n < 8 || n > 16384) {
    throw InputError("write_checkerboard_texture: size_px " + std::to_string(n) +
                     " is out of range; use 8 .. 16384");
  }
  if (options.squares < 1 || options.squares > n) {
    throw InputError("write_checkerboard_texture: squares " + std::to_string(options.squares) +
                     " is out of range; use 1 .. size_px (" + std::to_string(n) + ")");
  }
  Canvas canvas(path, n, n);
  cairo_t* cr = canvas.cr();
  cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
  const long s = options.squares;
  auto edge = [&](long k) { return static_cast<double>(k * n / s); };  // whole pixels
  set_color(cr, options.color_a);
  cairo_paint(cr);
  for (long i = 0; i < s; ++i) {
    for (long j = (i + 1) % 2; j < s; j += 2) {
      cairo_rectangle(cr, edge(j), edge(i), edge(j + 1) - edge(j), edge(i + 1) - edge(i));
    }
  }
  set_color(cr, options.color_b);
  cairo_fill(cr);
  canvas.save();
}

}  // namespace mercator
