#include <mercator/core/flat_mesh.hpp>
#include <mercator/error.hpp>
#include <mercator/render/uv_layout.hpp>

#include <gtest/gtest.h>

#include <unistd.h>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <limits>

#include "render/drawing.hpp"
#include "render/render_test_util.hpp"
#include "test_data.hpp"

namespace mercator {
namespace {

namespace fs = std::filesystem;
using testing::make_grid;
using testing::Pixel;
using testing::PngImage;
using testing::to_pixel;

bool dark(const Pixel& p) {
  return std::max({p.r, p.g, p.b}) < 100;
}

// Centre of the run of dark pixels number `which` (0, 1, ...) along a line of the image.
template <class At>
double dark_run_center(int n, At at, int which) {
  int run = -1;
  for (int i = 0; i < n; ++i) {
    if (!dark(at(i))) continue;
    int j = i;
    while (j + 1 < n && dark(at(j + 1))) ++j;
    if (++run == which) return 0.5 * (i + j);
    i = j;
  }
  return -1.0;
}

// The picture box of uv [0,1]^2, found from the dark boundary line on the middle row/column.
struct Box {
  double left, right, top, bottom;
  [[nodiscard]] int px(double u) const {
    return static_cast<int>(std::lround(left + u * (right - left)));
  }
  [[nodiscard]] int py(double v) const {
    return static_cast<int>(std::lround(bottom - v * (bottom - top)));
  }
};
Box find_box(const PngImage& image) {
  const int mid_y = image.height() / 2;
  Box box{};
  box.left = dark_run_center(
      image.width(), [&](int x) { return image.at(x, mid_y); }, 0);
  box.right = dark_run_center(
      image.width(), [&](int x) { return image.at(x, mid_y); }, 1);
  const int mid_x = static_cast<int>(0.5 * (box.left + box.right));
  box.top = dark_run_center(
      image.height(), [&](int y) { return image.at(mid_x, y); }, 0);
  box.bottom = dark_run_center(
      image.height(), [&](int y) { return image.at(mid_x, y); }, 1);
  return box;
}

// The parameter t whose colour is nearest to p, and that distance.
std::pair<double, int> nearest_t(const Pixel& p, Colormap map) {
  std::pair<double, int> best{0.0, 1000};
  for (int i = 0; i <= 1000; ++i) {
    const int d = testing::distance(p, to_pixel(colormap_color(map, i / 1000.0)));
    if (d < best.second) best = {i / 1000.0, d};
  }
  return best;
}

LayoutOptions two_triangle_options(const fs::path& path) {
  LayoutOptions options;
  options.path = path;
  options.per_face_values = {1.0, 3.0};
  options.value_range = std::make_pair(0.0, 4.0);  // t = 0.25 and 0.75
  options.draw_edges = false;
  return options;
}

TEST(UvLayout, FacesHaveTheirColormapColourAndOutsideIsBackground) {
  const fs::path dir = testing::scratch_dir("render-layout");
  const auto grid = make_grid(1);  // face 0 below the diagonal, face 1 above
  const LayoutOptions options = two_triangle_options(dir / "layout.png");
  const LayoutResult result = draw_uv_layout(grid.mesh, grid.uv, options);
  EXPECT_EQ(result.value_min, 0.0);
  EXPECT_EQ(result.value_max, 4.0);
  EXPECT_EQ(result.boundary_edges, 4u);
  const PngImage image(options.path);
  ASSERT_EQ(image.width(), 1024);
  ASSERT_EQ(image.height(), 1024);
  const Box box = find_box(image);
  ASSERT_GT(box.left, 0.0);
  ASSERT_GT(box.top, 0.0);
  // Fitted with margins, aspect ratio kept.
  EXPECT_GT(box.left, 0.02 * 1024);
  EXPECT_GT(box.top, 0.02 * 1024);
  EXPECT_LT(box.bottom, 0.98 * 1024);
  EXPECT_NEAR(box.right - box.left, box.bottom - box.top, 2.0);
  EXPECT_GT(box.right - box.left, 0.6 * 1024);

  const Pixel face0 = image.at(box.px(2.0 / 3), box.py(1.0 / 3));
  const Pixel face1 = image.at(box.px(1.0 / 3), box.py(2.0 / 3));
  EXPECT_LE(testing::distance(face0, to_pixel(colormap_color(Colormap::viridis, 0.25))), 3);
  EXPECT_LE(testing::distance(face1, to_pixel(colormap_color(Colormap::viridis, 0.75))), 3);
  // Near the corners of each face, still inside.
  EXPECT_LE(testing::distance(image.at(box.px(0.95), box.py(0.05)),
                              to_pixel(colormap_color(Colormap::viridis, 0.25))),
            3);
  EXPECT_LE(testing::distance(image.at(box.px(0.05), box.py(0.95)),
                              to_pixel(colormap_color(Colormap::viridis, 0.75))),
            3);
  // Outside the layout: white background on every side.
  EXPECT_TRUE(testing::is_white(image.at(box.px(-0.02), box.py(0.5))));
  EXPECT_TRUE(testing::is_white(image.at(box.px(1.02), box.py(0.5))));
  EXPECT_TRUE(testing::is_white(image.at(box.px(0.5), box.py(1.02))));
  EXPECT_TRUE(testing::is_white(image.at(box.px(0.5), box.py(-0.02))));
  EXPECT_TRUE(testing::is_white(image.at(3, 3)));
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

// Per-corner UVs (corner k = k-th vertex of FlatMesh::triangles) taken from one UV per vertex.
std::vector<std::array<Vec2, 3>> corners_from_vertices(const SurfaceMesh& mesh,
                                                       const std::vector<Vec2>& uv) {
  const FlatMesh flat = flatten(mesh);
  std::vector<std::array<Vec2, 3>> corner_uv(mesh.number_of_faces());
  for (std::size_t f = 0; f < corner_uv.size(); ++f) {
    for (int k = 0; k < 3; ++k) corner_uv[f][k] = uv[flat.triangles[3 * f + k]];
  }
  return corner_uv;
}

TEST(UvLayout, PerCornerUvsWithoutSeamsDrawTheSamePictureAsPerVertexUvs) {
  const fs::path dir = testing::scratch_dir("render-layout-corners");
  const auto grid = make_grid(3);
  LayoutOptions options;
  options.per_face_values.resize(grid.mesh.number_of_faces());
  for (std::size_t f = 0; f < options.per_face_values.size(); ++f) {
    options.per_face_values[f] = static_cast<double>(f);
  }
  options.title = "corners";
  options.path = dir / "vertex.png";
  const LayoutResult by_vertex = draw_uv_layout(grid.mesh, grid.uv, options);
  options.path = dir / "corner.png";
  const LayoutResult by_corner =
      draw_uv_layout(grid.mesh, corners_from_vertices(grid.mesh, grid.uv), options);
  EXPECT_EQ(by_vertex.boundary_edges, 12u);
  EXPECT_EQ(by_corner.boundary_edges, 12u);  // no seam inside
  EXPECT_EQ(by_corner.edges_drawn, by_vertex.edges_drawn);
  const PngImage a(dir / "vertex.png"), b(dir / "corner.png");
  ASSERT_EQ(a.width(), b.width());
  int differing = 0;
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x) differing += testing::distance(a.at(x, y), b.at(x, y)) > 3;
  }
  // The thin edges and boundary are the same segments; only antialiasing at joins may differ.
  EXPECT_LT(differing, a.width() * a.height() / 2000);
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(UvLayout, SeamBetweenTwoChartsIsDrawnOnBothSidesWithBackgroundBetween) {
  const fs::path dir = testing::scratch_dir("render-layout-seam");
  const auto grid = make_grid(1);  // face 0 below the diagonal, face 1 above
  auto corner_uv = corners_from_vertices(grid.mesh, grid.uv);
  for (Vec2& p : corner_uv[1]) p += Vec2(-0.5, 0.5);  // face 1 moved away across the diagonal
  LayoutOptions options;
  options.path = dir / "seam.png";
  options.draw_edges = false;
  const LayoutResult result = draw_uv_layout(grid.mesh, corner_uv, options);
  EXPECT_EQ(result.boundary_edges, 6u);  // 4 border edges + the diagonal on each side
  const PngImage image(options.path);
  // uv box [-0.5, 1] x [0, 1.5]: the point (0.25, 0.75) lies between the two triangles.
  const double scale_px = (image.width() - 2 * 0.035 * 1024) / 1.5;
  const auto px = [&](double u) {
    return static_cast<int>(0.5 * image.width() + (u - 0.25) * scale_px);
  };
  const auto py = [&](double v) {
    return static_cast<int>(0.5 * image.height() - (v - 0.75) * scale_px);
  };
  EXPECT_TRUE(testing::is_white(image.at(px(0.25), py(0.75))));
  EXPECT_FALSE(testing::is_white(image.at(px(2.0 / 3), py(1.0 / 3))));              // face 0
  EXPECT_FALSE(testing::is_white(image.at(px(1.0 / 3 - 0.5), py(2.0 / 3 + 0.5))));  // face 1
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(UvLayout, LongTitleShrinksToFitThePicture) {
  const fs::path dir = testing::scratch_dir("render-layout-title");
  const auto grid = make_grid(1);
  LayoutOptions options;
  options.path = dir / "title.png";
  options.size_px = 256;
  options.title = "a title much wider than a small picture can hold at its normal font size";
  (void)draw_uv_layout(grid.mesh, grid.uv, options);
  const PngImage image(options.path);
  // The title row: dark pixels, but none in the outer margin columns (nothing cut at the edges).
  const int row_top = static_cast<int>(0.035 * 256), row_bottom = row_top + 12;
  int inked = 0, at_edges = 0;
  for (int y = row_top; y < row_bottom; ++y) {
    for (int x = 0; x < image.width(); ++x) {
      if (testing::is_white(image.at(x, y))) continue;
      ++inked;
      at_edges += x < 4 || x >= image.width() - 4;
    }
  }
  EXPECT_GT(inked, 50);
  EXPECT_EQ(at_edges, 0);
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(UvLayout, ColourBarRunsFromLowAtTheBottomToHighAtTheTopRightOfTheLayout) {
  const fs::path dir = testing::scratch_dir("render-layout-bar");
  const auto grid = make_grid(1);
  const LayoutOptions options = two_triangle_options(dir / "layout.png");
  (void)draw_uv_layout(grid.mesh, grid.uv, options);
  const PngImage image(options.path);
  const Box box = find_box(image);
  const int mid = image.height() / 2;
  int bar_x = -1;
  for (int x = static_cast<int>(box.right) + 5; x < image.width() && bar_x < 0; ++x) {
    const auto [t, d] = nearest_t(image.at(x, mid), Colormap::viridis);
    if (d <= 3 && std::abs(t - 0.5) < 0.05) bar_x = x + 3;
  }
  ASSERT_GT(bar_x, box.right) << "no colour bar right of the layout";
  const auto [t_high, d_high] = nearest_t(image.at(bar_x, mid - 300), Colormap::viridis);
  const auto [t_low, d_low] = nearest_t(image.at(bar_x, mid + 300), Colormap::viridis);
  EXPECT_LE(d_high, 3);
  EXPECT_LE(d_low, 3);
  EXPECT_GT(t_high, 0.8);
  EXPECT_LT(t_low, 0.2);
  // Monotone from bottom to top along the bar's middle column.
  double previous = -1.0;
  for (int y = mid + 300; y >= mid - 300; y -= 10) {
    const double t = nearest_t(image.at(bar_x, y), Colormap::viridis).first;
    EXPECT_GE(t, previous - 0.01) << "at row " << y;
    previous = t;
  }
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

int saturated_pixels(const PngImage& image) {
  int count = 0;
  for (int y = 0; y < image.height(); y += 2) {
    for (int x = 0; x < image.width(); x += 2) {
      const Pixel p = image.at(x, y);
      if (std::max({p.r, p.g, p.b}) - std::min({p.r, p.g, p.b}) > 60) ++count;
    }
  }
  return count;
}

TEST(UvLayout, WithoutValuesThereIsNoColourBarAndTheLayoutIsCentred) {
  const fs::path dir = testing::scratch_dir("render-layout-plain");
  const auto grid = make_grid(3);
  LayoutOptions options;
  options.path = dir / "plain.png";
  options.size_px = 512;
  const LayoutResult result = draw_uv_layout(grid.mesh, grid.uv, options);
  EXPECT_EQ(result.boundary_edges, 12u);
  const PngImage image(options.path);
  EXPECT_EQ(saturated_pixels(image), 0);
  const Box box = find_box(image);
  EXPECT_NEAR(box.left, 512 - box.right, 2.0);
  EXPECT_NEAR(box.top, 512 - box.bottom, 2.0);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(UvLayout, FlippedFaceIsRed) {
  const fs::path dir = testing::scratch_dir("render-layout-flip");
  auto grid = make_grid(1);
  LayoutOptions options;
  options.path = dir / "reference.png";
  options.draw_edges = false;
  (void)draw_uv_layout(grid.mesh, grid.uv, options);
  const Box box = find_box(PngImage(options.path));  // same uv bounding box below
  // Vertices 0..3 sit at (0,0) (1,0) (0,1) (1,1); faces are (0,1,3) and (0,3,2). Moving vertex 2
  // to (1, 0.3) turns face 1 clockwise, over face 0.
  grid.uv[2] = Vec2(1.0, 0.3);
  options.path = dir / "flip.png";
  options.highlight_faces = {1};
  (void)draw_uv_layout(grid.mesh, grid.uv, options);
  const PngImage image(options.path);
  const Pixel red{255, 0, 0};
  EXPECT_LE(testing::distance(image.at(box.px(2.0 / 3), box.py(1.3 / 3)), red), 2);
  // Face 0 outside the flipped one keeps the neutral colour; the area left of both is empty.
  const Pixel face0 = image.at(box.px(0.8), box.py(0.1));
  EXPECT_GT(testing::distance(face0, red), 100);
  EXPECT_FALSE(testing::is_white(face0));
  EXPECT_TRUE(testing::is_white(image.at(box.px(0.2), box.py(0.8))));
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(UvLayout, DivergingMapColoursNegativeBlueAndPositiveRed) {
  const fs::path dir = testing::scratch_dir("render-layout-div");
  const auto grid = make_grid(1);
  LayoutOptions options = two_triangle_options(dir / "div.png");
  options.colormap = Colormap::diverging;
  options.per_face_values = {-1.0, 1.0};
  options.value_range = std::make_pair(-2.0, 2.0);
  (void)draw_uv_layout(grid.mesh, grid.uv, options);
  const PngImage image(options.path);
  const Box box = find_box(image);
  const Pixel face0 = image.at(box.px(2.0 / 3), box.py(1.0 / 3));
  const Pixel face1 = image.at(box.px(1.0 / 3), box.py(2.0 / 3));
  EXPECT_LE(testing::distance(face0, to_pixel(colormap_color(Colormap::diverging, 0.25))), 3);
  EXPECT_LE(testing::distance(face1, to_pixel(colormap_color(Colormap::diverging, 0.75))), 3);
  EXPECT_GT(face0.b, face0.r);
  EXPECT_GT(face1.r, face1.b);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(UvLayout, EdgesDarkenTheDiagonal) {
  const fs::path dir = testing::scratch_dir("render-layout-edges");
  const auto grid = make_grid(1);
  LayoutOptions options;
  options.path = dir / "no-edges.png";
  options.draw_edges = false;
  EXPECT_FALSE(draw_uv_layout(grid.mesh, grid.uv, options).edges_drawn);
  const Box box = find_box(PngImage(options.path));
  const Pixel plain = PngImage(options.path).at(box.px(0.5), box.py(0.5));
  options.path = dir / "edges.png";
  options.draw_edges.reset();  // auto: two big triangles get their edges
  EXPECT_TRUE(draw_uv_layout(grid.mesh, grid.uv, options).edges_drawn);
  const PngImage image(options.path);
  const Pixel on_edge = image.at(box.px(0.5), box.py(0.5));
  EXPECT_LT(on_edge.r + on_edge.g + on_edge.b, plain.r + plain.g + plain.b - 60);
  EXPECT_EQ(testing::distance(image.at(box.px(0.7), box.py(0.2)), plain), 0);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(UvLayout, AutoEdgesAreOffForDenseMeshes) {
  const fs::path dir = testing::scratch_dir("render-layout-dense");
  const auto grid = make_grid(std::getenv("MERCATOR_SANITIZED") ? 150 : 300);
  LayoutOptions options;
  options.path = dir / "dense.png";
  options.size_px = 256;  // edges are about a pixel long
  const LayoutResult result = draw_uv_layout(grid.mesh, grid.uv, options);
  EXPECT_FALSE(result.edges_drawn);
  EXPECT_EQ(result.boundary_edges,
            4u * static_cast<std::size_t>(grid.mesh.number_of_faces() > 100000 ? 300 : 150));
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(UvLayout, AutoRangeIsFirstToNinetyNinthPercentile) {
  const fs::path dir = testing::scratch_dir("render-layout-range");
  const auto grid = make_grid(10);  // 200 faces
  LayoutOptions options;
  options.path = dir / "range.png";
  options.size_px = 256;
  for (int f = 0; f < 200; ++f) options.per_face_values.push_back(f);
  LayoutResult result = draw_uv_layout(grid.mesh, grid.uv, options);
  // Linear interpolation between order statistics: position q * (n - 1).
  EXPECT_NEAR(result.value_min, 0.01 * 199, 1e-12);
  EXPECT_NEAR(result.value_max, 0.99 * 199, 1e-12);
  EXPECT_EQ(result.values_below, 2u);  // 0 and 1
  EXPECT_EQ(result.values_above, 2u);  // 198 and 199
  options.value_center = 0.0;
  result = draw_uv_layout(grid.mesh, grid.uv, options);
  EXPECT_NEAR(result.value_min, -0.99 * 199, 1e-12);
  EXPECT_NEAR(result.value_max, 0.99 * 199, 1e-12);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(UvLayout, ConstantValuesGetAWidenedRangeAndNanAndInfAreCounted) {
  const fs::path dir = testing::scratch_dir("render-layout-const");
  const auto grid = make_grid(2);  // 8 faces
  LayoutOptions options;
  options.path = dir / "const.png";
  options.size_px = 256;
  options.per_face_values.assign(8, 5.0);
  options.per_face_values[3] = std::nan("");
  options.per_face_values[6] = std::numeric_limits<double>::infinity();  // a flipped face's E_M
  const LayoutResult result = draw_uv_layout(grid.mesh, grid.uv, options);
  EXPECT_LT(result.value_min, 5.0);
  EXPECT_GT(result.value_max, 5.0);
  EXPECT_NEAR(result.value_min + result.value_max, 10.0, 1e-12);
  EXPECT_EQ(result.values_nan, 1u);
  EXPECT_EQ(result.values_above, 1u);
  EXPECT_EQ(result.values_below, 0u);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

// Values whose range is below a double's resolution, subnormal, overflowing or not finite
// (E_M = 2 up to rounding on an isometric map): the ticks are few, finite and inside the range.
// Each call runs in a child process with an alarm, so a tick loop that never ends fails the test
// instead of hanging it (it used to count k += 1 past 2^53 until memory ran out).
TEST(LinearTicks, AnyRangeGivesFewFiniteTicksInBoundedTime) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  constexpr double tiny = std::numeric_limits<double>::denorm_min();
  const double two_plus = std::nextafter(2.0, 3.0);
  const std::vector<std::pair<double, double>> ranges = {
      {2.0, 2.0 + 8.0 * (two_plus - 2.0)},  // k = lo / step > 2^53
      {2.0, two_plus},
      {1e15, 1e15 + 0.125},
      {0.0, tiny},
      {0.0, 1e-310},
      {-1e308, 1e308},  // width overflows
      {3.0, 3.0},
      {-inf, inf},
      {1.0, inf},
      {std::nan(""), 1.0},
      {0.0, 1.0}};
  for (const auto& [lo, hi] : ranges) {
    EXPECT_EXIT(
        {
          alarm(5);
          const std::vector<render_detail::Tick> ticks = render_detail::linear_ticks(lo, hi, 6);
          bool ok = ticks.size() <= 4 * 6 + 9;
          for (const render_detail::Tick& t : ticks)
            ok = ok && std::isfinite(t.value) && !t.label.empty() &&
                 (!(hi > lo) || (t.value >= lo - 1e-9 * std::abs(lo) && t.value <= hi));
          std::exit(ok ? 0 : 1);
        },
        ::testing::ExitedWithCode(0), "")
        << "[" << lo << ", " << hi << "]";
  }
  // An ordinary range keeps its 1-2-5 ticks.
  const auto ticks = render_detail::linear_ticks(0.0, 1.0, 5);
  ASSERT_EQ(ticks.size(), 6u);
  EXPECT_DOUBLE_EQ(ticks[1].value, 0.2);
  EXPECT_EQ(ticks[5].label, "1.0");
}

TEST(UvLayout, NearlyConstantValuesDrawWithAWidenedRange) {
  const fs::path dir = testing::scratch_dir("render-layout-near-const");
  const auto grid = make_grid(2);  // 8 faces
  LayoutOptions options;
  options.path = dir / "iso.png";
  options.size_px = 256;
  double v = 2.0;
  for (int f = 0; f < 8; ++f, v = std::nextafter(v, 3.0)) options.per_face_values.push_back(v);
  EXPECT_EXIT(
      {
        alarm(10);
        const LayoutResult r = draw_uv_layout(grid.mesh, grid.uv, options);
        std::exit(r.value_min < 2.0 && r.value_max > 2.0 ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "");
  const LayoutResult result = draw_uv_layout(grid.mesh, grid.uv, options);
  EXPECT_NEAR(result.value_min, 1.9, 1e-9);  // +-5 % around the values
  EXPECT_NEAR(result.value_max, 2.1, 1e-9);
  EXPECT_GT(fs::file_size(options.path), 100u);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(UvLayout, SvgAndPdfStartWithTheirMagic) {
  const fs::path dir = testing::scratch_dir("render-layout-vector");
  const auto grid = make_grid(4);
  LayoutOptions options;
  options.title = "grid";
  for (int f = 0; f < 32; ++f) options.per_face_values.push_back(f % 5);
  options.path = dir / "layout.svg";
  (void)draw_uv_layout(grid.mesh, grid.uv, options);
  options.path = dir / "layout.PDF";  // extensions are case-insensitive
  (void)draw_uv_layout(grid.mesh, grid.uv, options);
  const std::string svg = testing::read_all(dir / "layout.svg");
  const std::string pdf = testing::read_all(dir / "layout.PDF");
  ASSERT_GT(svg.size(), 100u);
  ASSERT_GT(pdf.size(), 100u);
  EXPECT_TRUE(svg.starts_with("<?xml") || svg.starts_with("<svg"));
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_TRUE(pdf.starts_with("%PDF"));
  EXPECT_NE(pdf.find("%%EOF"), std::string::npos);
  EXPECT_EQ(testing::folder_entries(dir).size(), 2u);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(UvLayout, UnknownExtensionThrowsInputErrorAndWritesNothing) {
  const fs::path dir = testing::scratch_dir("render-layout-ext");
  const auto grid = make_grid(1);
  for (const char* name : {"layout.jpg", "layout", "layout.png.tmp"}) {
    LayoutOptions options;
    options.path = dir / name;
    EXPECT_THROW((void)draw_uv_layout(grid.mesh, grid.uv, options), InputError) << name;
  }
  EXPECT_TRUE(fs::is_empty(dir));
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(UvLayout, MissingFolderThrowsIOErrorAndLeavesNothing) {
  const fs::path dir = testing::scratch_dir("render-layout-missing");
  const auto grid = make_grid(1);
  LayoutOptions options;
  options.path = dir / "no" / "such" / "layout.png";
  EXPECT_THROW((void)draw_uv_layout(grid.mesh, grid.uv, options), IOError);
  EXPECT_FALSE(fs::exists(dir / "no"));
  EXPECT_TRUE(fs::is_empty(dir));
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(UvLayout, FailedRenderLeavesTheOldFile) {
  const fs::path dir = testing::scratch_dir("render-layout-old");
  auto grid = make_grid(1);
  LayoutOptions options;
  options.path = dir / "layout.png";
  testing::write_all(options.path, "old picture");
  // Bad input found after the target was named: the old file stays as it was.
  grid.uv[2] = Vec2(std::nan(""), 0.0);
  EXPECT_THROW((void)draw_uv_layout(grid.mesh, grid.uv, options), InputError);
  EXPECT_EQ(testing::read_all(options.path), "old picture");
  // The rename itself fails (a folder is in the way): IOError, no temporary file left behind.
  grid = make_grid(1);
  fs::create_directory(dir / "busy.png");
  testing::write_all(dir / "busy.png" / "inside", "x");
  options.path = dir / "busy.png";
  EXPECT_THROW((void)draw_uv_layout(grid.mesh, grid.uv, options), IOError);
  EXPECT_EQ(testing::read_all(dir / "busy.png" / "inside"), "x");
  EXPECT_EQ(testing::folder_entries(dir).size(), 2u);  // layout.png and busy.png only
  // A successful render replaces the old file completely.
  options.path = dir / "layout.png";
  (void)draw_uv_layout(grid.mesh, grid.uv, options);
  EXPECT_TRUE(testing::read_all(options.path).starts_with("\x89PNG"));
  EXPECT_EQ(testing::folder_entries(dir).size(), 2u);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(UvLayout, UnwritableFolderThrowsIOErrorAndKeepsTheOldFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores folder permissions";
  const fs::path dir = testing::scratch_dir("render-layout-readonly");
  const auto grid = make_grid(1);
  LayoutOptions options;
  options.path = dir / "layout.png";
  testing::write_all(options.path, "old picture");
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_THROW((void)draw_uv_layout(grid.mesh, grid.uv, options), IOError);
  fs::permissions(dir, fs::perms::owner_all);
  EXPECT_EQ(testing::read_all(options.path), "old picture");
  EXPECT_EQ(testing::folder_entries(dir).size(), 1u);
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

TEST(UvLayout, RejectsBadInput) {
  const fs::path dir = testing::scratch_dir("render-layout-bad");
  auto grid = make_grid(1);
  LayoutOptions options;
  options.path = dir / "bad.png";
  auto draw = [&](const SurfaceMesh& m, const std::vector<Vec2>& uv) {
    return draw_uv_layout(m, uv, options);
  };
  std::vector<Vec2> short_uv(grid.uv.begin(), grid.uv.end() - 1);
  EXPECT_THROW((void)draw(grid.mesh, short_uv), InputError);
  options.per_face_values = {1.0};
  EXPECT_THROW((void)draw(grid.mesh, grid.uv), InputError);
  options.per_face_values = {1.0, 2.0};
  options.value_range = std::make_pair(2.0, 2.0);
  EXPECT_THROW((void)draw(grid.mesh, grid.uv), InputError);
  options.value_range = std::make_pair(0.0, std::numeric_limits<double>::infinity());
  EXPECT_THROW((void)draw(grid.mesh, grid.uv), InputError);
  options.value_range.reset();
  options.highlight_faces = {2};
  EXPECT_THROW((void)draw(grid.mesh, grid.uv), InputError);
  options.highlight_faces = {-1};
  EXPECT_THROW((void)draw(grid.mesh, grid.uv), InputError);
  options.highlight_faces.clear();
  options.size_px = 10;
  EXPECT_THROW((void)draw(grid.mesh, grid.uv), InputError);
  options.size_px = 512;
  // A quad face.
  SurfaceMesh quad;
  const Vertex a = quad.add_vertex(Point3(0, 0, 0)), b = quad.add_vertex(Point3(1, 0, 0)),
               c = quad.add_vertex(Point3(1, 1, 0)), d = quad.add_vertex(Point3(0, 1, 0));
  quad.add_face(a, b, c, d);
  options.per_face_values.clear();
  EXPECT_THROW((void)draw(quad, {{0, 0}, {1, 0}, {1, 1}, {0, 1}}), InputError);
  // No faces; removed elements.
  SurfaceMesh empty;
  EXPECT_THROW((void)draw(empty, {}), InputError);
  SurfaceMesh garbage = make_grid(1).mesh;
  garbage.remove_face(Face(0));
  EXPECT_THROW((void)draw(garbage, grid.uv), InputError);
  EXPECT_TRUE(fs::is_empty(dir));
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when a check failed
}

// Not a test: the timing the task asks for (run with --gtest_also_run_disabled_tests).
TEST(UvLayout, DISABLED_MillionFaceTiming) {
  const auto grid = make_grid(708);  // 1,002,528 faces
  LayoutOptions options;
  options.path = testing::scratch_dir("render-layout-1m") / "million.png";
  for (std::size_t f = 0; f < grid.mesh.number_of_faces(); ++f) {
    options.per_face_values.push_back(2.0 + std::sin(0.001 * static_cast<double>(f)));
  }
  options.title = "1M faces";
  const auto t0 = std::chrono::steady_clock::now();
  (void)draw_uv_layout(grid.mesh, grid.uv, options);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << grid.mesh.number_of_faces() << " faces: " << s << " s\n";
}

}  // namespace
}  // namespace mercator
