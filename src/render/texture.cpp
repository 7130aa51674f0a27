#include <mercator/error.hpp>
#include <mercator/render/texture.hpp>

#include "render/drawing.hpp"
#include "render/png_writer.hpp"

#include <mercator/core/atomic_file.hpp>

#include <string>
#include <vector>

namespace mercator {
namespace {

//! The PNG without cairo: one bit per pixel, the rows of the two kinds of square rows copied.
void write_checker_png(const std::filesystem::path& path, const CheckerOptions& options) {
  using namespace render_detail;
  const int n = options.size_px;
  const long s = options.squares;
  std::vector<int> cell(n);  // the square of each pixel column (row)
  for (long k = 0; k < s; ++k)
    for (long p = k * n / s; p < (k + 1) * n / s; ++p) cell[p] = static_cast<int>(k);
  const std::size_t row = (std::size_t(n) + 7) / 8;
  std::vector<std::uint8_t> rows[2] = {std::vector<std::uint8_t>(row, 0),
                                       std::vector<std::uint8_t>(row, 0)};
  for (int x = 0; x < n; ++x) rows[1 - cell[x] % 2][x / 8] |= std::uint8_t(0x80 >> (x % 8));
  std::vector<std::uint8_t> bits;  // bit 1: colour b, on squares of odd row + column
  bits.reserve(row * n);
  for (int y = 0; y < n; ++y)
    bits.insert(bits.end(), rows[cell[y] % 2].begin(), rows[cell[y] % 2].end());
  auto rgb8 = [](const Rgb& c) {
    return Rgb8{cairo_channel(c.r), cairo_channel(c.g), cairo_channel(c.b)};
  };
  const std::string png =
      two_colour_png(n, n, bits, {rgb8(options.color_a), rgb8(options.color_b)});
  write_file_atomically(
      path,
      [&](std::ostream& out) { out.write(png.data(), static_cast<std::streamsize>(png.size())); },
      true);
}

}  // namespace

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
  if (check_output_path(path) == OutputFormat::png) return write_checker_png(path, options);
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
