//! \file texture.hpp
//! A checkerboard texture image to map with a parameterization (OBJ `vt` + material).
#pragma once

#include <mercator/render/colormap.hpp>

#include <filesystem>

namespace mercator {

struct CheckerOptions {
  int size_px = 1024;             //!< width = height, 8 .. 16384
  int squares = 16;               //!< squares per side, 1 .. size_px
  Rgb color_a{0.95, 0.95, 0.95};  //!< the square at the top-left corner (u = 0, v = 1)
  Rgb color_b{0.20, 0.35, 0.60};
};

//! Writes a size_px x size_px checkerboard of squares x squares cells alternating color_a and
//! color_b. Square boundaries lie on whole pixels: cell k spans pixel columns (rows)
//! [k * size_px / squares, (k + 1) * size_px / squares) with integer division, so every pixel is
//! exactly one of the two colours. Format from the extension (.png, .svg, .pdf); atomic write.
//! \throw InputError on an unknown extension or sizes out of range.
//! \throw IOError if the file cannot be written; the old file is then untouched.
void write_checkerboard_texture(const std::filesystem::path& path,
                                const CheckerOptions& options = {});

}  // namespace mercator
