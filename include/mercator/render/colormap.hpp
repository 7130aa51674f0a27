//! \file colormap.hpp
//! Colour maps for per-face values in UV layout pictures.
#pragma once

namespace mercator {

//! An opaque colour, channels in [0, 1].
struct Rgb {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;
};

enum class Colormap {
  viridis,    //!< perceptually uniform dark violet -> blue -> green -> yellow (sequential data)
  diverging,  //!< blue -> light grey -> dark red, for values on both sides of a centre
};

//! The colour of map at parameter t in [0, 1] (clamped; NaN gives the colour at 0).
//! viridis: piecewise linear through 11 samples of matplotlib's viridis (#440154 at 0,
//! #21908c at 0.5, #fde725 at 1). diverging: blue #3b4cc0 at 0, grey #dddddd at 0.5,
//! red #b40426 at 1.
[[nodiscard]] Rgb colormap_color(Colormap map, double t);

}  // namespace mercator
