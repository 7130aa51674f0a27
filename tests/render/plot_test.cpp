#include <mercator/error.hpp>
#include <mercator/render/plot.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <limits>
#include <map>

#include "render/render_test_util.hpp"
#include "test_data.hpp"

namespace mercator {
namespace {

namespace fs = std::filesystem;
using testing::Pixel;
using testing::PngImage;

const Pixel kFirstSeries{31, 119, 180};  // the first palette colour, #1f77b4
const Pixel kBarColour{77, 120, 168};    // the histogram bars (0.30, 0.47, 0.66)

// Mean row of the pixels of colour c in each column that has some (column -> row).
std::map<int, double> colour_rows(const PngImage& image, const Pixel& c) {
  std::map<int, double> rows;
  for (int x = 0; x < image.width(); ++x) {
    double sum = 0.0;
    int n = 0;
    for (int y = 0; y < image.height(); ++y) {
      if (testing::distance(image.at(x, y), c) <= 2) {
        sum += y;
        ++n;
      }
    }
    if (n > 0) rows[x] = sum / n;
  }
  return rows;
}

TEST(PlotLines, GeometricSequenceIsAStraightLineOnALogAxis) {
  const fs::path dir = testing::scratch_dir("render-plot-log");
  PlotOptions options;
  options.path = dir / "conv.png";
  options.log_y = true;
  PlotSeries s;
  for (int k = 0; k <= 60; ++k) {  // e(k)/e(0) = 0.8^k, more than 40 points: no markers
    s.xs.push_back(k);
    s.ys.push_back(std::pow(0.8, k));
  }
  options.series = {s};
  const PlotResult result = plot_lines(options);
  EXPECT_EQ(result.points_drawn, 61u);
  EXPECT_EQ(result.points_skipped, 0u);
  // Whole decades around the data: 0.8^60 = 1.5e-6.
  EXPECT_DOUBLE_EQ(result.y_max, 1.0);
  EXPECT_NEAR(result.y_min, 1e-6, 1e-18);
  const PngImage image(options.path);
  const auto rows = colour_rows(image, kFirstSeries);
  ASSERT_GT(rows.size(), 200u);
  // Straight: every column's row lies on the chord through the ends (skipping the round caps).
  const auto first = std::next(rows.begin(), 5), last = std::prev(rows.end(), 6);
  double worst = 0.0;
  for (auto it = first; it != std::next(last); ++it) {
    const double t = static_cast<double>(it->first - first->first) / (last->first - first->first);
    worst = std::max(worst,
                     std::abs(it->second - (first->second + t * (last->second - first->second))));
  }
  EXPECT_LT(worst, 2.0);
  EXPECT_LT(first->second, last->second);  // decreasing values go down the picture
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(PlotLines, LinearAxisMapsLinearly) {
  const fs::path dir = testing::scratch_dir("render-plot-lin");
  PlotOptions options;
  options.path = dir / "line.png";
  PlotSeries s;
  for (int k = 0; k <= 100; ++k) {
    s.xs.push_back(k);
    s.ys.push_back(0.5 * k * k);  // a parabola: the mid column is 1/4 of the way up
  }
  options.series = {s};
  (void)plot_lines(options);
  const PngImage image(options.path);
  const auto rows = colour_rows(image, kFirstSeries);
  ASSERT_GT(rows.size(), 200u);
  const double x0 = rows.begin()->first, x1 = rows.rbegin()->first;
  const double y0 = rows.begin()->second, y1 = rows.rbegin()->second;
  const int xm = static_cast<int>(std::lround(0.5 * (x0 + x1)));
  ASSERT_TRUE(rows.contains(xm));
  EXPECT_NEAR((rows.at(xm) - y0) / (y1 - y0), 0.25, 0.02);
  if (!HasFailure()) fs::remove_all(dir);
}

// A constant-to-rounding series and one spanning every decade of the doubles: the axes get a
// bounded number of ticks (a child process with an alarm, so a tick loop that never ends fails).
TEST(PlotLines, DegenerateRangesPlotInBoundedTime) {
  const fs::path dir = testing::scratch_dir("render-plot-degenerate");
  PlotSeries flat, wide;
  double y = 2.0;
  for (int k = 0; k < 10; ++k, y = std::nextafter(y, 3.0)) {
    flat.xs.push_back(k);
    flat.ys.push_back(y);
  }
  wide.xs = {1.0, 2.0, 3.0};
  wide.ys = {std::numeric_limits<double>::denorm_min(), 1.0, std::numeric_limits<double>::max()};
  PlotOptions linear;
  linear.path = dir / "flat.png";
  linear.series = {flat};
  PlotOptions log = linear;
  log.path = dir / "wide.png";
  log.series = {wide};
  log.log_y = true;
  for (const PlotOptions* options : {&linear, &log}) {
    EXPECT_EXIT(
        {
          alarm(10);
          (void)plot_lines(*options);
          std::exit(0);
        },
        ::testing::ExitedWithCode(0), "")
        << options->path;
    EXPECT_GT(fs::file_size(options->path), 100u);
  }
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(PlotLines, LogAxisSkipsNonPositiveAndNonFiniteValues) {
  const fs::path dir = testing::scratch_dir("render-plot-skip");
  PlotOptions options;
  options.path = dir / "skip.png";
  options.title = "residual";
  options.log_y = true;
  options.series = {{"GS", {0, 1, 2, 3, 4, 5}, {1.0, 0.1, 0.0, -1.0, 0.001, std::nan("")}},
                    {"zero", {0, 1}, {0.0, 0.0}}};
  PlotResult result;
  ASSERT_NO_THROW(result = plot_lines(options));
  EXPECT_EQ(result.points_drawn, 3u);
  EXPECT_EQ(result.points_skipped, 5u);
  EXPECT_FALSE(result.warnings.empty());
  EXPECT_DOUBLE_EQ(result.y_min, 1e-3);
  EXPECT_DOUBLE_EQ(result.y_max, 1.0);
  EXPECT_EQ(PngImage(options.path).width(), options.width_px);
  // Nothing drawable at all: still a picture with axes.
  options.series = {{"none", {0, 1, 2}, {0.0, -2.0, std::numeric_limits<double>::infinity()}}};
  options.path = dir / "empty.png";
  ASSERT_NO_THROW(result = plot_lines(options));
  EXPECT_EQ(result.points_drawn, 0u);
  EXPECT_TRUE(fs::exists(options.path));
  options.series.clear();
  options.path = dir / "no-series.svg";
  ASSERT_NO_THROW(result = plot_lines(options));
  EXPECT_TRUE(testing::read_all(options.path).find("<svg") != std::string::npos);
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(PlotLines, SvgAndPdfHaveTheirMagic) {
  const fs::path dir = testing::scratch_dir("render-plot-vector");
  PlotOptions options;
  options.title = "energy";
  options.x_label = "iteration";
  options.y_label = "E_M";
  options.series = {{"MIPS", {0, 1, 2, 3}, {10, 6, 5, 4.5}}};
  options.path = dir / "p.svg";
  (void)plot_lines(options);
  options.path = dir / "p.pdf";
  (void)plot_lines(options);
  const std::string svg = testing::read_all(dir / "p.svg");
  EXPECT_TRUE(svg.starts_with("<?xml") || svg.starts_with("<svg"));
  EXPECT_TRUE(testing::read_all(dir / "p.pdf").starts_with("%PDF"));
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(PlotLines, RejectsBadInputAndWritesNothing) {
  const fs::path dir = testing::scratch_dir("render-plot-bad");
  PlotOptions options;
  options.path = dir / "bad.png";
  options.series = {{"a", {0, 1, 2}, {1, 2}}};
  EXPECT_THROW((void)plot_lines(options), InputError);
  options.series.clear();
  options.path = dir / "bad.gif";
  EXPECT_THROW((void)plot_lines(options), InputError);
  options.path = dir / "bad.png";
  options.width_px = 10;
  EXPECT_THROW((void)plot_lines(options), InputError);
  options.width_px = 900;
  options.path = dir / "missing" / "bad.png";
  EXPECT_THROW((void)plot_lines(options), IOError);
  EXPECT_TRUE(fs::is_empty(dir));
  if (!HasFailure()) fs::remove_all(dir);
}

// Columns of bar colour grouped by their height in pixels (height -> columns).
std::map<int, std::vector<int>> bar_columns(const PngImage& image) {
  std::map<int, std::vector<int>> groups;
  for (int x = 0; x < image.width(); ++x) {
    int n = 0;
    for (int y = 0; y < image.height(); ++y) {
      if (testing::distance(image.at(x, y), kBarColour) <= 2) ++n;
    }
    if (n > 0) groups[n].push_back(x);
  }
  return groups;
}

// The heights shared by at least min_columns columns, lowest first.
std::vector<std::pair<int, std::vector<int>>> plateaus(const PngImage& image,
                                                       std::size_t min_columns) {
  std::vector<std::pair<int, std::vector<int>>> out;
  for (auto& [h, cols] : bar_columns(image)) {
    if (cols.size() >= min_columns) out.emplace_back(h, cols);
  }
  return out;
}

double mean(const std::vector<int>& v) {
  double s = 0.0;
  for (int x : v) s += x;
  return s / static_cast<double>(v.size());
}

TEST(PlotHistogram, BarHeightsAreProportionalToCounts) {
  const fs::path dir = testing::scratch_dir("render-hist");
  HistogramPlotOptions options;
  options.path = dir / "hist.png";
  options.title = "relative triangle size";
  options.x_label = "size";
  options.bin_edges = {0.0, 1.0, 2.0, 3.0};
  options.counts = {10, 20, 40};
  const PlotResult result = plot_histogram(options);
  EXPECT_EQ(result.points_drawn, 3u);
  EXPECT_DOUBLE_EQ(result.x_min, 0.0);
  EXPECT_DOUBLE_EQ(result.x_max, 3.0);
  const PngImage image(options.path);
  const auto bars = plateaus(image, 50);
  ASSERT_EQ(bars.size(), 3u);
  EXPECT_NEAR(static_cast<double>(bars[1].first) / bars[0].first, 2.0, 0.05);
  EXPECT_NEAR(static_cast<double>(bars[2].first) / bars[0].first, 4.0, 0.1);
  // Left to right in bin order, equal widths on a linear axis.
  EXPECT_LT(mean(bars[0].second), mean(bars[1].second));
  EXPECT_LT(mean(bars[1].second), mean(bars[2].second));
  EXPECT_NEAR(bars[0].second.size(), bars[2].second.size(), 3.0);
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(PlotHistogram, DecadeBinsHaveEqualWidthOnALogAxis) {
  const fs::path dir = testing::scratch_dir("render-hist-log");
  HistogramPlotOptions options;
  options.path = dir / "hist.png";
  options.log_x = true;
  options.bin_edges = {0.1, 1.0, 10.0, 100.0};
  options.counts = {1, 2, 3};
  (void)plot_histogram(options);
  const PngImage image(options.path);
  const auto bars = plateaus(image, 50);
  ASSERT_EQ(bars.size(), 3u);
  EXPECT_NEAR(bars[0].second.size(), bars[1].second.size(), 3.0);
  EXPECT_NEAR(bars[1].second.size(), bars[2].second.size(), 3.0);
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(PlotHistogram, RejectsBadBins) {
  const fs::path dir = testing::scratch_dir("render-hist-bad");
  HistogramPlotOptions options;
  options.path = dir / "h.png";
  options.bin_edges = {0, 1, 2};
  options.counts = {1, 2, 3};
  EXPECT_THROW((void)plot_histogram(options), InputError);
  options.counts = {};
  options.bin_edges = {};
  EXPECT_THROW((void)plot_histogram(options), InputError);
  options.bin_edges = {0, 2, 1};
  options.counts = {1, 1};
  EXPECT_THROW((void)plot_histogram(options), InputError);
  options.bin_edges = {0, 1, 2};
  options.log_x = true;
  EXPECT_THROW((void)plot_histogram(options), InputError);
  options.log_x = false;
  options.counts = {1, -1};
  EXPECT_THROW((void)plot_histogram(options), InputError);
  options.counts = {1, std::nan("")};
  EXPECT_THROW((void)plot_histogram(options), InputError);
  options.counts = {1, 1};
  options.path = dir / "h.txt";
  EXPECT_THROW((void)plot_histogram(options), InputError);
  EXPECT_TRUE(fs::is_empty(dir));
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace mercator
