// Private helper of the render module: PNG files of two-colour images (the checkerboard
// texture) without cairo's RGB24 surface: one bit per pixel, compressed by zlib.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace mercator::render_detail {

using Rgb8 = std::array<std::uint8_t, 3>;

//! The bytes of a PNG of a width x height image of two colours: one bit per pixel, rows top
//! to bottom, (width + 7) / 8 bytes per row, the leftmost pixel in a byte's highest bit; bit 0
//! is colours[0]. The rows are compressed by zlib.
[[nodiscard]] std::string two_colour_png(int width, int height,
                                         const std::vector<std::uint8_t>& bits,
                                         const std::array<Rgb8, 2>& colours);

//! The 8-bit channel that cairo's RGB24 surfaces give a colour channel in [0, 1] (via 16 bits).
[[nodiscard]] std::uint8_t cairo_channel(double value);

}  // namespace mercator::render_detail
