// Tests of the packing step of unwrap() (src/unwrap/pack.cpp, pack_charts in
// src/unwrap/detail/unwrap_detail.hpp) on hand-made charts: every chart lands as a rotated and
// uniformly scaled copy of itself (a similarity, never mirrored), at one texel density, inside
// the square with the padding, apart from every other chart by the padding (exact distances
// between triangles, computed here; also for finely jagged boundaries, which the packer
// simplifies), coverage is the uv area, equal squares pack at least as densely as a grid of
// their padded boxes, mixed shapes at least as densely as shelves of their padded minimum-area
// boxes, the layout is stretched to the padding, and runs are identical; the bounded placement
// search finds the placement that an exhaustive search of every offset (at its lowest free height)
// finds.
#include "unwrap/detail/pack_detail.hpp"
#include "unwrap/detail/unwrap_detail.hpp"

#include <mercator/error.hpp>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "uv_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

namespace mercator::unwrap_detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

double signed_area(const std::array<Vec2, 3>& t) {
  const Vec2 a = t[1] - t[0], b = t[2] - t[0];
  return 0.5 * (a.x() * b.y() - a.y() * b.x());
}

//! A chart from a polygon given as unit grid cells (x, y), two triangles per cell, turned by
//! `angle` and scaled by `size`, counter-clockwise.
FlatChart chart_from_cells(const std::vector<std::array<int, 2>>& cells, double size, double angle,
                           int& next_face) {
  FlatChart chart;
  const double c = std::cos(angle) * size, s = std::sin(angle) * size;
  auto at = [&](double x, double y) { return Vec2(c * x - s * y, s * x + c * y); };
  for (const auto& [x, y] : cells) {
    chart.uv.push_back({at(x, y), at(x + 1, y), at(x + 1, y + 1)});
    chart.uv.push_back({at(x, y), at(x + 1, y + 1), at(x, y + 1)});
    chart.faces.push_back(next_face++);
    chart.faces.push_back(next_face++);
  }
  for (const auto& t : chart.uv) chart.area += signed_area(t);
  chart.ok = true;
  return chart;
}

using unwrap_test::triangle_distance;

bool inside(const Vec2& p, const std::array<Vec2, 3>& t) {
  for (int k = 0; k < 3; ++k)
    if (signed_area({t[k], t[(k + 1) % 3], p}) < 0) return false;
  return true;
}

//! Checks everything pack_charts promises; returns the uv area found.
double expect_valid_packing(const std::vector<FlatChart>& charts, int resolution, double padding,
                            const PackResult& r, const std::vector<std::array<Vec2, 3>>& uv) {
  const double gap = padding / resolution;
  const double scale = std::sqrt(r.texel_density);  // uv length per chart length
  double total = 0;
  for (std::size_t c = 0; c < charts.size(); ++c) {
    SCOPED_TRACE(c);
    double area = 0;
    for (std::size_t i = 0; i < charts[c].faces.size(); ++i) {
      const auto& t = uv[charts[c].faces[i]];
      const auto& o = charts[c].uv[i];
      for (const Vec2& p : t) {
        EXPECT_GE(std::min(p.x(), p.y()), gap * (1 - 1e-9));
        EXPECT_LE(std::max(p.x(), p.y()), 1 - gap * (1 - 1e-9));
      }
      // A similarity: every edge scaled by the same factor, orientation kept.
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR((t[(k + 1) % 3] - t[k]).norm(), scale * (o[(k + 1) % 3] - o[k]).norm(),
                    1e-9 * scale);
      EXPECT_GT(signed_area(t), 0);
      area += signed_area(t);
    }
    EXPECT_NEAR(area / charts[c].area, r.texel_density, 1e-9 * r.texel_density);
    // The chart turned rigidly as a whole: the first edge of every face turned by the same angle.
    const Vec2 e0 = charts[c].uv[0][1] - charts[c].uv[0][0];
    const Vec2 f0 = uv[charts[c].faces[0]][1] - uv[charts[c].faces[0]][0];
    const double turn = std::atan2(f0.y(), f0.x()) - std::atan2(e0.y(), e0.x());
    for (std::size_t i = 0; i < charts[c].faces.size(); ++i) {
      const Vec2 e = charts[c].uv[i][1] - charts[c].uv[i][0];
      const Vec2 f = uv[charts[c].faces[i]][1] - uv[charts[c].faces[i]][0];
      const double d =
          std::remainder(std::atan2(f.y(), f.x()) - std::atan2(e.y(), e.x()) - turn, 2 * kPi);
      EXPECT_NEAR(d, 0.0, 1e-9);
    }
    total += area;
  }
  // Charts apart by the padding (and so never overlapping: a vertex of one inside the other
  // would be at distance 0 from it).
  for (std::size_t a = 0; a < charts.size(); ++a)
    for (std::size_t b = a + 1; b < charts.size(); ++b)
      for (int f : charts[a].faces)
        for (int g : charts[b].faces) {
          EXPECT_GE(triangle_distance(uv[f], uv[g]), gap * (1 - 1e-9)) << a << " " << b;
          EXPECT_FALSE(inside(uv[f][0], uv[g]) || inside(uv[g][0], uv[f])) << a << " " << b;
        }
  EXPECT_NEAR(r.coverage, total, 1e-9);
  return total;
}

TEST(PackCharts, EqualSquaresPackLikeAGrid) {
  // 16 equal squares, no padding: the footprint of a square of side L texels (cells within
  // sqrt(1/2) of it) is at most L + 3 cells wide, so a 4 x 4 grid of them fits 64 texels at
  // L = 13 (coverage 16 * 13^2 / 64^2 = 0.66); bottom-left fill must do at least that well.
  std::vector<FlatChart> charts;
  int faces = 0;
  for (int i = 0; i < 16; ++i) charts.push_back(chart_from_cells({{0, 0}}, 1.0, 0.3 * i, faces));
  std::vector<std::array<Vec2, 3>> uv(faces);
  const PackResult r = pack_charts(charts, 64, 0.0, uv);
  expect_valid_packing(charts, 64, 0.0, r, uv);
  EXPECT_GE(r.coverage, 16 * 13.0 * 13.0 / (64.0 * 64.0));
}

TEST(PackCharts, ConcaveAndThinChartsKeepThePadding) {
  // L shapes, U shapes, rings of cells and needles at odd angles and sizes, padding 3 texels.
  std::vector<FlatChart> charts;
  int faces = 0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0, 2 * kPi), size(0.5, 2.0);
  const std::vector<std::vector<std::array<int, 2>>> shapes = {
      {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {0, 2}},                  // L
      {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {2, 1}, {0, 2}, {2, 2}},  // U
      {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}, {5, 0}, {6, 0}},  // needle
      {{0, 0}, {1, 1}, {2, 2}},                                  // cells touching at corners
  };
  for (int i = 0; i < 24; ++i)
    charts.push_back(chart_from_cells(shapes[i % shapes.size()], size(rng), angle(rng), faces));
  std::vector<std::array<Vec2, 3>> uv(faces);
  const PackResult r = pack_charts(charts, 256, 3.0, uv);
  ASSERT_EQ(r.rotation.size(), charts.size());
  expect_valid_packing(charts, 256, 3.0, r, uv);
  EXPECT_GT(r.coverage, 0.2);
}

//! Coverage of the charts packed as their minimum-area boxes (turn sampled every 0.1 degree),
//! each widened by the padding, in shelves (tallest first, left to right, a new shelf when a box
//! does not fit the row) into the square less the padding, at the largest scale that fits
//! (bisection): charts at least the padding apart and from the border, as pack_charts keeps them.
double box_shelf_coverage(const std::vector<FlatChart>& charts, int resolution, double padding) {
  std::vector<std::array<double, 2>> boxes;  // height, width in chart units
  double area = 0;
  for (const FlatChart& chart : charts) {
    double best = std::numeric_limits<double>::infinity(), w = 0, h = 0;
    for (int k = 0; k < 1800; ++k) {
      const double t = kPi * k / 1800, c = std::cos(t), s = std::sin(t);
      double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
      for (const auto& tri : chart.uv)
        for (const Vec2& p : tri) {
          const double x = c * p.x() - s * p.y(), y = s * p.x() + c * p.y();
          x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        }
      if ((x1 - x0) * (y1 - y0) < best)
        best = (x1 - x0) * (y1 - y0), w = std::max(x1 - x0, y1 - y0),
        h = std::min(x1 - x0, y1 - y0);
    }
    boxes.push_back({h, w});
    area += chart.area;
  }
  std::sort(boxes.rbegin(), boxes.rend());
  const double side = resolution - padding;
  auto fits = [&](double scale) {
    double x = 0, y = 0, row = 0;
    for (const auto& [h, w] : boxes) {
      const double bw = w * scale + padding, bh = h * scale + padding;
      if (bw > side) return false;
      if (x + bw > side) y += row, x = 0, row = 0;
      x += bw, row = std::max(row, bh);
    }
    return y + row <= side;
  };
  double lo = 0, hi = 2 * resolution / std::sqrt(area);
  for (int i = 0; i < 60; ++i) (fits(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
  return area * lo * lo / (double(resolution) * resolution);
}

TEST(PackCharts, MixedShapesPackAtLeastAsDenselyAsShelvesOfTheirBoxes) {
  // Rectangles, L shapes, U shapes, needles and right triangles of random sizes and turns.
  std::vector<FlatChart> charts;
  int faces = 0;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(0, 2 * kPi), size(0.3, 1.5);
  const std::vector<std::vector<std::array<int, 2>>> shapes = {
      {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {1, 1}, {2, 1}},          // rectangle
      {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {0, 2}},                  // L
      {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {2, 1}, {0, 2}, {2, 2}},  // U
      {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {4, 0}},                  // needle
      {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {1, 1}, {0, 2}},          // staircase triangle
  };
  for (int i = 0; i < 20; ++i)
    charts.push_back(chart_from_cells(shapes[i % shapes.size()], size(rng), angle(rng), faces));
  std::vector<std::array<Vec2, 3>> uv(faces);
  const PackResult r = pack_charts(charts, 512, 2.0, uv);
  expect_valid_packing(charts, 512, 2.0, r, uv);
  const double boxes = box_shelf_coverage(charts, 512, 2.0);
  EXPECT_GT(boxes, 0.3);  // the reference itself packs
  EXPECT_GE(r.coverage, boxes);
}

//! A fan of n triangles around the origin whose rim alternates between radius 1 and 1 - wobble
//! (a finely jagged boundary that the packer simplifies to chords).
FlatChart gear(int n, double wobble, double size, int& next_face) {
  FlatChart chart;
  auto rim = [&](int k) {
    const double r = size * (k % 2 == 0 ? 1.0 : 1.0 - wobble), t = 2 * kPi * k / n;
    return Vec2(r * std::cos(t), r * std::sin(t));
  };
  for (int k = 0; k < n; ++k) {
    chart.uv.push_back({Vec2::Zero(), rim(k), rim((k + 1) % n)});
    chart.faces.push_back(next_face++);
    chart.area += signed_area(chart.uv.back());
  }
  chart.ok = true;
  return chart;
}

TEST(PackCharts, FinelyJaggedChartsKeepThePadding) {
  // Rims of 400 segments about a quarter of a texel long with wobbles of 0.03, 0.1 and 0.17
  // texels, below and above the simplification tolerance (0.1 texel), padding 1 and 4 texels.
  for (double padding : {1.0, 4.0}) {
    SCOPED_TRACE(padding);
    std::vector<FlatChart> charts;
    int faces = 0;
    for (int i = 0; i < 3; ++i)
      charts.push_back(gear(400, 0.002 * (2 * i + 1), 1.0 + 0.2 * i, faces));
    std::vector<std::array<Vec2, 3>> uv(faces);
    const PackResult r = pack_charts(charts, 64, padding, uv);
    expect_valid_packing(charts, 64, padding, r, uv);
  }
}

TEST(PackCharts, TheLayoutIsStretchedToThePadding) {
  // After the packing, the whole layout is scaled up until it meets the padding: its lower
  // corner lies at the padding and it reaches the far padding along one axis.
  std::vector<FlatChart> charts;
  int faces = 0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(0, 2 * kPi), size(0.5, 2.0);
  for (int i = 0; i < 12; ++i)
    charts.push_back(chart_from_cells({{0, 0}, {1, 0}, {1, 1}}, size(rng), angle(rng), faces));
  for (double padding : {0.0, 2.0, 5.0}) {
    SCOPED_TRACE(padding);
    std::vector<std::array<Vec2, 3>> uv(faces);
    const PackResult r = pack_charts(charts, 200, padding, uv);
    expect_valid_packing(charts, 200, padding, r, uv);
    Vec2 lo(1, 1), hi(0, 0);
    for (const auto& t : uv)
      for (const Vec2& p : t) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const double gap = padding / 200;
    EXPECT_NEAR(lo.x(), gap, 1e-9);
    EXPECT_NEAR(lo.y(), gap, 1e-9);
    EXPECT_NEAR(std::max(hi.x(), hi.y()), 1 - gap, 1e-9);
  }
}

TEST(PackCharts, RunsAreIdenticalOnAnyNumberOfThreads) {
  std::vector<FlatChart> charts;
  int faces = 0;
  for (int i = 0; i < 10; ++i)
    charts.push_back(chart_from_cells({{0, 0}, {1, 0}, {1, 1}}, 1.0 + 0.1 * i, 0.7 * i, faces));
  std::vector<std::array<Vec2, 3>> a(faces);
  const PackResult ra = pack_charts(charts, 128, 2.0, a);
  // The same again, and on one and on at most four threads (the packings run in parallel).
  for (int threads : {0, 1, 4}) {
    SCOPED_TRACE(threads);
    std::optional<tbb::global_control> limit;
    if (threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, threads);
    std::vector<std::array<Vec2, 3>> b(faces);
    const PackResult rb = pack_charts(charts, 128, 2.0, b);
    EXPECT_EQ(ra.texel_density, rb.texel_density);
    EXPECT_EQ(ra.rotation, rb.rotation);
    for (int f = 0; f < faces; ++f)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(a[f][k], b[f][k]) << f;
  }
}

//! A star-shaped polygon with n corners at radii in [0.4, 1] (bays between its spikes), as
//! counter-clockwise boundary segments.
std::vector<std::array<Vec2, 2>> random_star(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> radius(0.4, 1.0), jitter(0.0, 0.8);
  std::vector<Vec2> p;
  for (int k = 0; k < n; ++k) {
    const double t = 2 * kPi * (k + jitter(rng)) / n, r = radius(rng);
    p.emplace_back(r * std::cos(t), r * std::sin(t));
  }
  std::vector<std::array<Vec2, 2>> segments;
  for (int k = 0; k < n; ++k) segments.push_back({p[k], p[(k + 1) % n]});
  return segments;
}

//! The placement of fp that every offset tried cell by cell at its lowest free height gives (the
//! same score as lowest_at's, lowest score then leftmost), in a texture given as occupied cells.
Placement exhaustive_placement(const std::vector<std::vector<bool>>& occupied, const Footprint& fp,
                               int height, int fit_height, double waste_weight) {
  const int width = static_cast<int>(occupied.size());
  auto fits = [&](int x, int y) {
    for (int i = 0; i < fp.width; ++i)
      for (int r = fp.run_start[i]; r < fp.run_start[i + 1]; ++r)
        for (int j = y + fp.runs[r][0]; j <= y + fp.runs[r][1]; ++j)
          if (occupied[x + i][j]) return false;
    return true;
  };
  Placement best;
  for (int x = 0; x + fp.width <= width; ++x)
    for (int y = 0; y + fp.top_max + 1 <= height; ++y) {
      if (!fits(x, y)) continue;
      const long top = y + fp.top_max + 1;
      long waste = 0, columns = 0;
      for (int i = 0; i < fp.width; ++i) {
        if (fp.empty(i)) continue;
        ++columns;
        for (int j = y + fp.bottom(i) - 1; j >= 0 && !occupied[x + i][j]; --j) ++waste;
      }
      double score = double(top);
      if (waste_weight > 0) score += waste_weight * double(waste) / double(columns);
      if (top > fit_height) score += kOverflow;
      if (score < best.score) best = {x, y, top, score};
      break;  // the lowest height at this offset
    }
  return best;
}

TEST(PackCharts, BoundedPlacementSearchEqualsExhaustiveSearch) {
  // Stars of 5-11 corners at random turns and sizes placed one after the other into a 96 x 160
  // texture (with the overflow penalty above 120) until it is crowded, with and without the
  // waste score: the lower bounds, hints and early exits of place_lowest may only skip
  // placements that cannot win, so it must find the exhaustive search's placement every time.
  constexpr int kWidth = 96, kHeight = 160, kFit = 120;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(0, 2 * kPi), size(5.0, 16.0);
  std::uniform_int_distribution<int> corners(5, 11);
  Texture texture(kWidth, kHeight, 1);
  std::vector<std::vector<bool>> occupied(kWidth, std::vector<bool>(kHeight, false));
  int placed = 0, overflowing = 0;
  for (int chart = 0; chart < 60; ++chart) {
    SCOPED_TRACE(chart);
    const Footprint fp = rasterize(random_star(rng, corners(rng)), size(rng), angle(rng), 1.0);
    Placement chosen;
    for (double waste_weight : {1.0, 0.0}) {
      const Placement want = exhaustive_placement(occupied, fp, kHeight, kFit, waste_weight);
      double bound = std::numeric_limits<double>::infinity();
      const Placement got = place_lowest(texture.fine, fp, kHeight, kFit, waste_weight, bound,
                                         all_offsets(kWidth - fp.width));
      EXPECT_EQ(got.x, want.x) << waste_weight;
      EXPECT_EQ(got.y, want.y) << waste_weight;
      if (want.x >= 0) {
        EXPECT_NEAR(got.score, want.score, 1e-9 * want.score) << waste_weight;
      }
      if (chart % 2 == static_cast<int>(waste_weight)) chosen = want;
    }
    if (chosen.x < 0) continue;
    ++placed;
    overflowing += chosen.top > kFit;
    texture.fill(fp, chosen);
    for (int i = 0; i < fp.width; ++i)
      for (int r = fp.run_start[i]; r < fp.run_start[i + 1]; ++r)
        for (int j = chosen.y + fp.runs[r][0]; j <= chosen.y + fp.runs[r][1]; ++j)
          occupied[chosen.x + i][j] = true;
  }
  EXPECT_GT(placed, 20);      // the texture gets crowded ...
  EXPECT_GT(overflowing, 0);  // ... up into the overflow
}

TEST(PackCharts, InAnEmptyTextureTheLeftmostOffsetWins) {
  // The first chart of a packing is placed at offset 0 only: every offset scores the same in an
  // empty texture, so the exhaustive search's placement (lowest score, then leftmost) is there.
  constexpr int kWidth = 96, kHeight = 160, kFit = 120;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(0, 2 * kPi), size(5.0, 30.0);
  std::uniform_int_distribution<int> corners(5, 11);
  const Texture texture(kWidth, kHeight, 1);
  const std::vector<std::vector<bool>> occupied(kWidth, std::vector<bool>(kHeight, false));
  for (int chart = 0; chart < 20; ++chart) {
    SCOPED_TRACE(chart);
    const Footprint fp = rasterize(random_star(rng, corners(rng)), size(rng), angle(rng), 1.0);
    for (double waste_weight : {1.0, 0.0}) {
      const Placement want = exhaustive_placement(occupied, fp, kHeight, kFit, waste_weight);
      double bound = std::numeric_limits<double>::infinity();
      const Placement got = place_lowest(texture.fine, fp, kHeight, kFit, waste_weight, bound, {0});
      EXPECT_EQ(want.x, 0) << waste_weight;
      EXPECT_EQ(want.y, 0) << waste_weight;
      EXPECT_EQ(got.x, want.x) << waste_weight;
      EXPECT_EQ(got.y, want.y) << waste_weight;
      EXPECT_NEAR(got.score, want.score, 1e-9 * want.score) << waste_weight;
    }
  }
}

TEST(PackCharts, GapLevelsTrackTheLowestFreeGapOfEachSize) {
  // gap_level(L) is the largest level whose size is at most L, and after random fills every
  // column's gap_row entry of each level is the lowest cell that starts gap_size(level) free cells
  // (those above the ceiling endless), counted here cell by cell.
  for (int length = 1; length <= 5000; ++length) {
    const int level = gap_level(length);
    EXPECT_LE(gap_size(level), length) << length;
    if (level + 1 < kGapLevels) {
      EXPECT_GT(gap_size(level + 1), length) << length;
    }
  }
  constexpr int kWidth = 5, kHeight = 300;
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> column(0, kWidth - 1), cell(0, kHeight - 1), run(0, 40);
  Occupancy occupancy(kWidth, kHeight);
  std::vector<std::vector<bool>> occupied(kWidth, std::vector<bool>(kHeight, false));
  for (int fill = 0; fill < 60; ++fill) {
    const int x = column(rng), lo = cell(rng), hi = std::min(kHeight - 1, lo + run(rng));
    occupancy.fill(x, lo, hi);
    occupancy.refresh(x);
    for (int j = lo; j <= hi; ++j) occupied[x][j] = true;
    for (int level = 0; level < kGapLevels; ++level) {
      int want = 0;  // the lowest cell that starts gap_size(level) free cells
      for (;; ++want) {
        int end = want;  // the first occupied cell at or above want
        while (end < kHeight && !occupied[x][end]) ++end;
        if (end == kHeight || end - want >= gap_size(level)) break;
      }
      EXPECT_EQ(occupancy.gap_row(x)[level], want) << fill << " " << level;
    }
  }
}

TEST(PackCharts, QuarterTurnOfAFootprintIsTheFootprintOfTheTurnedChart) {
  // Stars (bays, spikes) at random turns, sizes and dilations: the footprint turned by its runs
  // must be the one rasterized from the boundary at the angle a quarter turn on (same grid,
  // same cells), four quarter turns give back the footprint, and a half turn equals two.
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> angle(0, 2 * kPi), size(3.0, 40.0), dilation(0.0, 3.0);
  std::uniform_int_distribution<int> corners(5, 13);
  for (int k = 0; k < 40; ++k) {
    SCOPED_TRACE(k);
    const auto star = random_star(rng, corners(rng));
    const double a = angle(rng), s = size(rng), d = dilation(rng);
    const Footprint fp = rasterize(star, s, a, d);
    const Footprint turned = quarter_turn(fp);
    const Footprint want = rasterize(star, s, a + kPi / 2, d);
    EXPECT_NEAR(turned.cos, want.cos, 1e-15);
    EXPECT_NEAR(turned.sin, want.sin, 1e-15);
    EXPECT_EQ(turned.width, want.width);
    EXPECT_EQ(turned.height, want.height);
    EXPECT_EQ(turned.origin, want.origin);
    EXPECT_EQ(turned.run_start, want.run_start);
    EXPECT_EQ(turned.runs, want.runs);
    EXPECT_EQ(turned.top_max, want.top_max);
    EXPECT_EQ(turned.probe, want.probe);
    EXPECT_EQ(turned.bottom_sum, want.bottom_sum);
    const Footprint back = quarter_turn(quarter_turn(quarter_turn(turned)));
    EXPECT_EQ(back.origin, fp.origin);
    EXPECT_EQ(back.runs, fp.runs);
    EXPECT_EQ(back.run_start, fp.run_start);
    // A half turn is two quarter turns in every field the packing reads.
    for (const Footprint* from : {&fp, &turned}) {
      const Footprint half = half_turn(*from), twice = quarter_turn(quarter_turn(*from));
      EXPECT_EQ(half.angle, twice.angle);
      EXPECT_EQ(half.cos, twice.cos);
      EXPECT_EQ(half.sin, twice.sin);
      EXPECT_EQ(half.width, twice.width);
      EXPECT_EQ(half.height, twice.height);
      EXPECT_EQ(half.origin, twice.origin);
      EXPECT_EQ(half.run_start, twice.run_start);
      EXPECT_EQ(half.runs, twice.runs);
      EXPECT_EQ(half.top_max, twice.top_max);
      EXPECT_EQ(half.probe, twice.probe);
      EXPECT_EQ(half.probe_bottom, twice.probe_bottom);
      EXPECT_EQ(half.probe_contiguous, twice.probe_contiguous);
      EXPECT_EQ(half.probe_first, twice.probe_first);
      EXPECT_EQ(half.probe_last, twice.probe_last);
      EXPECT_EQ(half.bottom_sum, twice.bottom_sum);
    }
  }
}

TEST(PackCharts, NoRoomForThePaddingThrows) {
  int faces = 0;
  const std::vector<FlatChart> charts = {chart_from_cells({{0, 0}}, 1.0, 0.0, faces)};
  std::vector<std::array<Vec2, 3>> uv(faces);
  EXPECT_THROW((void)pack_charts(charts, 16, 14.0, uv), InputError);
}

}  // namespace
}  // namespace mercator::unwrap_detail
