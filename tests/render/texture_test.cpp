#include <mercator/error.hpp>
#include <mercator/render/texture.hpp>

#include <gtest/gtest.h>

#include "render/render_test_util.hpp"
#include "test_data.hpp"

namespace mercator {
namespace {

namespace fs = std::filesystem;
using testing::PngImage;

// Cell k spans [k * size / squares, (k + 1) * size / squares) in integer arithmetic.
int cell_of(int pixel, int size, int squares) {
  int k = 0;
  while ((k + 1) * size / squares <= pixel) ++k;
  return k;
}

TEST(Checkerboard, ColoursAlternateExactlyAtSquareBoundaries) {
  const fs::path dir = testing::scratch_dir("render-checker");
  const fs::path path = dir / "checker.png";
  CheckerOptions options;
  options.size_px = 100;  // not a multiple of squares: boundaries at 12, 25, 37, 50, ...
  options.squares = 8;
  options.color_a = {51 / 255.0, 102 / 255.0, 153 / 255.0};
  options.color_b = {1.0, 204 / 255.0, 0.0};
  write_checkerboard_texture(path, options);
  const PngImage image(path);
  ASSERT_EQ(image.width(), 100);
  ASSERT_EQ(image.height(), 100);
  const testing::Pixel a{51, 102, 153}, b{255, 204, 0};
  int mismatches = 0;
  for (int y = 0; y < 100; ++y) {
    for (int x = 0; x < 100; ++x) {
      const bool even = (cell_of(x, 100, 8) + cell_of(y, 100, 8)) % 2 == 0;
      if (testing::distance(image.at(x, y), even ? a : b) != 0) ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0);
  // The first boundary: columns 11 and 12 differ, 12 and 24 agree.
  EXPECT_EQ(testing::distance(image.at(11, 0), a), 0);
  EXPECT_EQ(testing::distance(image.at(12, 0), b), 0);
  EXPECT_EQ(testing::distance(image.at(24, 0), b), 0);
  EXPECT_EQ(testing::distance(image.at(25, 0), a), 0);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(Checkerboard, DefaultIsSixteenSquaresOf1024) {
  const fs::path dir = testing::scratch_dir("render-checker-default");
  write_checkerboard_texture(dir / "t.png");
  const PngImage image(dir / "t.png");
  ASSERT_EQ(image.width(), 1024);
  // 64-pixel cells: pixel 63 and 64 differ, 0 and 128 agree.
  EXPECT_GT(testing::distance(image.at(63, 5), image.at(64, 5)), 50);
  EXPECT_EQ(testing::distance(image.at(0, 5), image.at(128, 5)), 0);
  EXPECT_EQ(testing::distance(image.at(0, 0), image.at(64, 64)), 0);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(Checkerboard, RejectsBadOptionsAndWritesNothing) {
  const fs::path dir = testing::scratch_dir("render-checker-bad");
  CheckerOptions options;
  options.squares = 0;
  EXPECT_THROW(write_checkerboard_texture(dir / "a.png", options), InputError);
  options.squares = 2000;
  EXPECT_THROW(write_checkerboard_texture(dir / "a.png", options), InputError);
  options = {};
  options.size_px = 4;
  EXPECT_THROW(write_checkerboard_texture(dir / "a.png", options), InputError);
  EXPECT_THROW(write_checkerboard_texture(dir / "a.bmp"), InputError);
  EXPECT_THROW(write_checkerboard_texture(dir / "missing" / "a.png"), IOError);
  EXPECT_TRUE(fs::is_empty(dir));
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

}  // namespace
}  // namespace mercator
