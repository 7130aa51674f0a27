#include "render/png_writer.hpp"

#include <gtest/gtest.h>

#include "render/render_test_util.hpp"
#include "test_data.hpp"

#include <random>

namespace mercator {
namespace {

namespace fs = std::filesystem;
using render_detail::Rgb8;

// Writes the PNG of the image to path and counts the pixels that cairo (libpng + zlib) decodes
// from it with another colour than their bit's (all of them when the size is wrong).
int wrong_pixels(const fs::path& path, int width, int height, const std::vector<std::uint8_t>& bits,
                 const std::array<Rgb8, 2>& colours) {
  const std::size_t row = (std::size_t(width) + 7) / 8;
  testing::write_all(path, render_detail::two_colour_png(width, height, bits, colours));
  const testing::PngImage image(path);
  if (image.width() != width || image.height() != height) return width * height;
  int wrong = 0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Rgb8& want = colours[(bits[y * row + x / 8] >> (7 - x % 8)) & 1];
      const testing::Pixel p = image.at(x, y);
      wrong += p.r != want[0] || p.g != want[1] || p.b != want[2];
    }
  return wrong;
}

// Every pixel that cairo (libpng + zlib) decodes from the PNG has the colour of its bit, for
// widths across byte borders, random images (literals, short matches) and repeated rows.
TEST(TwoColourPng, CairoDecodesEveryPixel) {
  const fs::path dir = testing::scratch_dir("render-png-writer");
  const std::array<Rgb8, 2> colours = {Rgb8{12, 200, 7}, Rgb8{255, 0, 128}};
  std::mt19937 random(5);
  struct Case {
    int width, height;
    bool repeat_rows;
  };
  for (const Case& c : {Case{1, 1, false}, Case{7, 3, false}, Case{8, 5, false}, Case{9, 40, true},
                        Case{300, 129, false}, Case{1000, 70, true}}) {
    const std::size_t row = (std::size_t(c.width) + 7) / 8;
    std::vector<std::uint8_t> bits(row * c.height);
    for (std::size_t i = 0; i < bits.size(); ++i)
      bits[i] = c.repeat_rows && i >= row
                    ? bits[i - row] ^ std::uint8_t(i / row % 3 == 0 ? 0xff : 0)
                    : static_cast<std::uint8_t>(random() % 4 == 0 ? random() : 0);
    const fs::path path = dir / (std::to_string(c.width) + "-wide.png");
    EXPECT_EQ(wrong_pixels(path, c.width, c.height, bits, colours), 0)
        << c.width << " x " << c.height;
  }
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

// Rows of random bytes that copy earlier rows far back: 1024 bytes a row with its filter byte, so
// row y - k is k * 1024 bytes back (9216 to 32768, the whole deflate window). In the second image
// each row repeats the row 32 above shifted by one byte, 32769 bytes back: just out of the window.
// Both decode to their pixels.
TEST(TwoColourPng, CairoDecodesDistancesUpToTheWindow) {
  const fs::path dir = testing::scratch_dir("render-png-writer-window");
  const std::array<Rgb8, 2> colours = {Rgb8{12, 200, 7}, Rgb8{255, 0, 128}};
  const int width = 1023 * 8, height = 48;
  const std::size_t row = 1023;
  std::mt19937 random(7);
  std::vector<std::uint8_t> far(row * height), beyond(row * height);
  for (std::size_t y = 0; y < std::size_t(height); ++y)
    for (std::size_t x = 0; x < row; ++x) {
      const std::size_t back = std::array<std::size_t, 4>{9, 13, 20, 32}[y % 4];
      const auto fresh = static_cast<std::uint8_t>(random());
      far[y * row + x] = y >= 32 ? far[(y - back) * row + x] : fresh;
      beyond[y * row + x] = y >= 32 && x > 0 ? beyond[(y - 32) * row + x - 1] : fresh;
    }
  EXPECT_EQ(wrong_pixels(dir / "far.png", width, height, far, colours), 0);
  EXPECT_EQ(wrong_pixels(dir / "beyond.png", width, height, beyond, colours), 0);
  if (!HasFailure()) fs::remove_all(dir);
}

// A 1024 x 1024 image of 16 x 16 squares repeats every row of a square: it compresses to the
// first rows of the squares and a few bits per repeated row.
TEST(TwoColourPng, RepeatedRowsCostLittle) {
  const int n = 1024;
  std::vector<std::uint8_t> bits(n * n / 8);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; x += 8) bits[y * n / 8 + x / 8] = (x / 64 + y / 64) % 2 == 1 ? 0xff : 0;
  EXPECT_LT(render_detail::two_colour_png(n, n, bits, {Rgb8{0, 0, 0}, Rgb8{1, 1, 1}}).size(),
            4000u);
}

// The channel is the one cairo paints: a 1 x 1 RGB24 surface filled with the colour.
TEST(TwoColourPng, ChannelsAsCairoPaintsThem) {
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1);
  cairo_t* cr = cairo_create(surface);
  int wrong = 0;
  for (int k = -10; k <= 1010; ++k) {
    const double v = k / 1000.0;
    cairo_set_source_rgb(cr, v, 0.0, 1.0 - v);
    cairo_paint(cr);
    cairo_surface_flush(surface);
    const std::uint32_t pixel =
        *reinterpret_cast<const std::uint32_t*>(cairo_image_surface_get_data(surface));
    wrong += ((pixel >> 16) & 0xff) != render_detail::cairo_channel(v);
    wrong += (pixel & 0xff) != render_detail::cairo_channel(1.0 - v);
  }
  cairo_destroy(cr);
  cairo_surface_destroy(surface);
  EXPECT_EQ(wrong, 0);
}

}  // namespace
}  // namespace mercator
