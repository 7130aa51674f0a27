#include <mercator/render/colormap.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "render/render_test_util.hpp"

namespace mercator {
namespace {

using testing::Pixel;
using testing::to_pixel;

void expect_pixel(const Rgb& c, int r, int g, int b) {
  const Pixel p = to_pixel(c);
  EXPECT_EQ(p.r, r);
  EXPECT_EQ(p.g, g);
  EXPECT_EQ(p.b, b);
}

TEST(Colormap, ViridisHitsThePublishedSamples) {
  expect_pixel(colormap_color(Colormap::viridis, 0.0), 0x44, 0x01, 0x54);
  expect_pixel(colormap_color(Colormap::viridis, 0.5), 0x21, 0x90, 0x8c);
  expect_pixel(colormap_color(Colormap::viridis, 1.0), 0xfd, 0xe7, 0x25);
}

TEST(Colormap, ViridisLightnessGrowsMonotonically) {
  // Sequential map: the green channel (the main carrier of lightness in viridis) never decreases.
  double previous = -1.0;
  for (int i = 0; i <= 1000; ++i) {
    const Rgb c = colormap_color(Colormap::viridis, i / 1000.0);
    EXPECT_GE(c.g, previous);
    previous = c.g;
  }
}

TEST(Colormap, DivergingIsBlueGreyRed) {
  const Rgb low = colormap_color(Colormap::diverging, 0.0);
  const Rgb mid = colormap_color(Colormap::diverging, 0.5);
  const Rgb high = colormap_color(Colormap::diverging, 1.0);
  EXPECT_GT(low.b, low.r + 0.3);
  EXPECT_GT(high.r, high.b + 0.3);
  EXPECT_NEAR(mid.r, mid.g, 1e-12);
  EXPECT_NEAR(mid.g, mid.b, 1e-12);
}

TEST(Colormap, ClampsOutOfRangeAndNan) {
  for (Colormap map : {Colormap::viridis, Colormap::diverging}) {
    const Pixel lo = to_pixel(colormap_color(map, 0.0));
    const Pixel hi = to_pixel(colormap_color(map, 1.0));
    EXPECT_EQ(testing::distance(to_pixel(colormap_color(map, -3.0)), lo), 0);
    EXPECT_EQ(testing::distance(to_pixel(colormap_color(map, 7.0)), hi), 0);
    EXPECT_EQ(testing::distance(to_pixel(colormap_color(map, std::nan(""))), lo), 0);
    EXPECT_EQ(testing::distance(
                  to_pixel(colormap_color(map, std::numeric_limits<double>::infinity())), hi),
              0);
  }
}

}  // namespace
}  // namespace mercator
