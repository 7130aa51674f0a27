#include <mercator/render/colormap.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace mercator {
namespace {

struct Byte3 {
  int r, g, b;
};

// matplotlib's viridis sampled at t = 0, 0.1, ..., 1 (the published hex values).
constexpr std::array<Byte3, 11> kViridis{{{0x44, 0x01, 0x54},
                                          {0x48, 0x25, 0x76},
                                          {0x41, 0x44, 0x87},
                                          {0x35, 0x60, 0x8d},
                                          {0x2a, 0x78, 0x8e},
                                          {0x21, 0x90, 0x8c},
                                          {0x22, 0xa8, 0x84},
                                          {0x43, 0xbf, 0x71},
                                          {0x7a, 0xd1, 0x51},
                                          {0xbb, 0xdf, 0x27},
                                          {0xfd, 0xe7, 0x25}}};

// Blue - grey - red, in the spirit of Moreland's cool-warm map.
constexpr std::array<Byte3, 5> kDiverging{{{0x3b, 0x4c, 0xc0},
                                           {0x8d, 0xb0, 0xfe},
                                           {0xdd, 0xdd, 0xdd},
                                           {0xf4, 0x9a, 0x7b},
                                           {0xb4, 0x04, 0x26}}};

template <std::size_t N>
Rgb interpolate(const std::array<Byte3, N>& table, double t) {
  const double x = t * static_cast<double>(N - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(x), N - 2);
  const double f = x - static_cast<double>(i);
  const Byte3& a = table[i];
  const Byte3& b = table[i + 1];
  return {((1 - f) * a.r + f * b.r) / 255.0, ((1 - f) * a.g + f * b.g) / 255.0,
          ((1 - f) * a.b + f * b.b) / 255.0};
}

}  // namespace

Rgb colormap_color(Colormap map, double t) {
  t = std::isnan(t) ? 0.0 : std::clamp(t, 0.0, 1.0);
  switch (map) {
    case Colormap::diverging:
      return interpolate(kDiverging, t);
    case Colormap::viridis:
    default:
      return interpolate(kViridis, t);
  }
}

}  // namespace mercator
