// Internals of the packing of unwrap() (src/unwrap/pack.cpp), for its tests: chart footprints
// in texels, the texture's occupied cells and the bottom-left placement search.
#pragma once

#include "unwrap/detail/unwrap_detail.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace mercator::unwrap_detail {

//! Added to the score of a placement above the square (a packing with room above it, whose
//! height tells the next scale, still keeps charts inside where they fit).
constexpr double kOverflow = 1e9;
//! Gap sizes 1, 2, 3, 4, 6, 8, 12 .. 2048 cells (powers of two and 1.5 times them) tracked per
//! texture column: the finer sizes bound more placements from below before their runs are tested.
constexpr int kGapLevels = 22;
//! The cells of a gap of that level.
constexpr int gap_size(int level) {
  return level == 0 ? 1 : level % 2 == 1 ? 1 << ((level + 1) / 2) : 3 << (level / 2 - 1);
}
//! The highest level whose gap size is at most length (>= 1).
constexpr int gap_level(int length) {
  const int b = static_cast<int>(std::bit_width(unsigned(length))) - 1;
  const int level = b == 0 ? 0 : 2 * b - 1 + (length >= (3 << (b - 1)) ? 1 : 0);
  return std::min(kGapLevels - 1, level);
}
//! Column offsets are ruled out kWindow at a time first (from the least free gap over a window).
constexpr int kWindow = 8;

//! A chart turned and scaled to texel units: per column the runs of occupied cells (so that
//! other charts fit into its bays), and the grid origin.
struct Footprint {
  int width = 0, height = 0;
  Vec2 origin = Vec2::Zero();  //!< texel coordinates of cell (0, 0)'s corner (integers)
  std::vector<int> run_start;  //!< CSR: column i's runs are run_start[i] .. run_start[i + 1]
  std::vector<std::array<int, 2>> runs;  //!< lowest and highest cell of a run, ascending
  int top_max = 0;                       //!< highest occupied cell of all columns
  //! Occupied columns, lowest bottom first (they bound a placement's height early).
  std::vector<int> probe;
  //! Per probe column: column, bottom, and column * kGapLevels + the gap level its lowest run needs
  //! (the largest gap_size at most its length): its entry in Occupancy's per-column gap rows.
  std::vector<std::array<int, 3>> probe_bottom;
  //! Whether the occupied columns are probe_first .. probe_last, all of them (then the waste of a
  //! placement has a lower bound from the texture's ceilings), and the sum of their bottoms.
  bool probe_contiguous = false;
  int probe_first = 0, probe_last = -1;
  long bottom_sum = 0;
  double angle = 0.0;
  //! The turn's cosine and sine (a quarter turn of a footprint takes them exactly: -sin, cos).
  double cos = 1.0, sin = 0.0;
  [[nodiscard]] int bottom(int i) const { return runs[run_start[i]][0]; }
  [[nodiscard]] bool empty(int i) const { return run_start[i] == run_start[i + 1]; }
};

//! The cells whose square comes within `dilation` of the chart whose boundary segments are
//! given, turned by `angle` and scaled by `scale` (texels per chart unit).
[[nodiscard]] Footprint rasterize(const std::vector<std::array<Vec2, 2>>& boundary, double scale,
                                  double angle, double dilation);

//! fp turned a quarter turn counter-clockwise, cell (i, j) to (height - 1 - j, i): the footprint
//! that rasterize() gives at angle + pi / 2 (up to ties on cell borders), from fp's runs (rows
//! become columns) instead of the boundary.
[[nodiscard]] Footprint quarter_turn(const Footprint& fp);

//! fp turned a half turn, cell (i, j) to (width - 1 - i, height - 1 - j): quarter_turn twice
//! (the same cells, origin, angle, cosine and sine), from fp's columns and runs reversed.
[[nodiscard]] Footprint half_turn(const Footprint& fp);

struct Placement {
  int x = -1, y = -1;
  long top = std::numeric_limits<long>::max();
  double score = std::numeric_limits<double>::infinity();
};

//! Occupied cells of the texture: one bit per cell, column by column.
class Occupancy {
 public:
  Occupancy(int width, int height)
      : width_(width),
        words_((height + 64) / 64),
        bits_(std::size_t(width) * words_, 0),
        gap_free_(std::size_t(kGapLevels) * width, 0),
        ceiling_(width, 0),
        ceiling_sum_(width + 1, 0),
        window_min_(std::size_t(kGapLevels) * width, 0) {}
  [[nodiscard]] int width() const { return width_; }
  //! Column x's row of kGapLevels entries: per level the lowest cell that starts a free gap of at
  //! least gap_size(level) cells (level 0: the lowest free cell). Rows are contiguous, so column
  //! x + i's entry of a level is gap_row(x)[i * kGapLevels + level].
  [[nodiscard]] const int* gap_row(int x) const {
    return gap_free_.data() + std::size_t(x) * kGapLevels;
  }
  //! One above the highest occupied cell of column x (0 when it has none).
  [[nodiscard]] int ceiling(int x) const { return ceiling_[x]; }
  [[nodiscard]] const int* ceiling_row() const { return ceiling_.data(); }
  //! The sum of the ceilings of columns x0 .. x1 - 1 (as of the last sum_ceilings()).
  [[nodiscard]] long ceiling_sum(int x0, int x1) const {
    return ceiling_sum_[x1] - ceiling_sum_[x0];
  }
  //! Per column x and level the least gap_row entry of columns x .. x + kWindow - 1 (as of the
  //! last summarize()), laid out as gap_row: a lower bound for the kWindow offsets of a block.
  [[nodiscard]] const int* window_row(int x) const {
    return window_min_.data() + std::size_t(x) * kGapLevels;
  }
  //! Brings ceiling_sum and window_min up to date after columns x0 .. x1 - 1 changed.
  void summarize(int x0, int x1) {
    for (int x = x0; x < width_; ++x) ceiling_sum_[x + 1] = ceiling_sum_[x] + ceiling_[x];
    for (int x = std::max(0, x0 - kWindow + 1); x < x1; ++x) {
      int* out = window_min_.data() + std::size_t(x) * kGapLevels;
      std::copy_n(gap_row(x), kGapLevels, out);
      for (int k = x + 1; k < std::min(width_, x + kWindow); ++k) {
        const int* gap = gap_row(k);
        for (int level = 0; level < kGapLevels; ++level)
          out[level] = std::min(out[level], gap[level]);
      }
    }
  }
  //! The last cell of the first occupied run that meets [lo, hi] in column x, or -1.
  [[nodiscard]] int conflict(int x, int lo, int hi) const {
    const std::uint64_t* col = &bits_[std::size_t(x) * words_];
    for (int w = lo >> 6; w <= (hi >> 6); ++w) {
      std::uint64_t word = col[w];
      if (w == (lo >> 6)) word &= ~std::uint64_t(0) << (lo & 63);
      if (w == (hi >> 6) && (hi & 63) != 63) word &= (std::uint64_t(1) << ((hi & 63) + 1)) - 1;
      if (word == 0) continue;
      const int first = w * 64 + std::countr_zero(word);
      // The run goes on to the next free cell.
      int v = first >> 6;
      std::uint64_t free = ~col[v] & (~std::uint64_t(0) << (first & 63));
      while (free == 0 && ++v < words_) free = ~col[v];
      return free == 0 ? words_ * 64 - 1 : v * 64 + std::countr_zero(free) - 1;
    }
    return -1;
  }
  //! Free cells right below cell y of column x, down to the next occupied cell or the floor.
  [[nodiscard]] int free_below(int x, int y) const {
    if (y <= 0) return 0;
    const std::uint64_t* col = &bits_[std::size_t(x) * words_];
    int w = (y - 1) >> 6;
    std::uint64_t word =
        col[w] &
        (((y - 1) & 63) == 63 ? ~std::uint64_t(0) : (std::uint64_t(1) << (((y - 1) & 63) + 1)) - 1);
    while (word == 0 && w > 0) word = col[--w];
    if (word == 0) return y;
    return y - 1 - (w * 64 + 63 - std::countl_zero(word));
  }
  //! Marks cells lo .. hi of column x occupied; refresh(x) after a column's last fill.
  void fill(int x, int lo, int hi) {
    std::uint64_t* col = &bits_[std::size_t(x) * words_];
    for (int w = lo >> 6; w <= (hi >> 6); ++w) {  // the run's bits of each word at once
      std::uint64_t word = ~std::uint64_t(0);
      if (w == (lo >> 6)) word &= ~std::uint64_t(0) << (lo & 63);
      if (w == (hi >> 6) && (hi & 63) != 63) word &= (std::uint64_t(1) << ((hi & 63) + 1)) - 1;
      col[w] |= word;
    }
    ceiling_[x] = std::max(ceiling_[x], hi + 1);
  }
  //! Column x's gap levels, from its free gaps bottom up (the one above the ceiling is endless).
  void refresh(int x) {
    const std::uint64_t* col = &bits_[std::size_t(x) * words_];
    const int cells = words_ * 64;
    auto next = [&](int from, bool occupied) {  // first cell at or above `from` in that state
      for (int w = from >> 6; w < words_; ++w) {
        std::uint64_t word = occupied ? col[w] : ~col[w];
        if (w == (from >> 6)) word &= ~std::uint64_t(0) << (from & 63);
        if (word != 0) return w * 64 + std::countr_zero(word);
      }
      return cells;
    };
    int level = 0;
    for (int pos = 0; level < kGapLevels;) {
      const int a = next(pos, false);
      const int b = a >= ceiling_[x] ? std::numeric_limits<int>::max() : next(a, true);
      while (level < kGapLevels &&
             (b == std::numeric_limits<int>::max() || gap_size(level) <= b - a))
        gap_free_[std::size_t(x) * kGapLevels + level++] = a;
      pos = b;
    }
  }

 private:
  int width_;
  int words_;
  std::vector<std::uint64_t> bits_;
  std::vector<int> gap_free_;  //!< width_ rows of kGapLevels
  std::vector<int> ceiling_;
  std::vector<long> ceiling_sum_;  //!< prefix sums of ceiling_
  std::vector<int> window_min_;    //!< width_ rows of kGapLevels
};

//! The highest y of a footprint top_max + 1 high whose placement can score below bound.
[[nodiscard]] long highest_y(double bound, int height, int fit_height, int top_max);

//! The lowest placement of fp at column offset x, where its runs meet no occupied cell (holes
//! under earlier charts included), and its score: the top plus waste_weight times the mean free
//! height left right under its columns, plus kOverflow when its top is above fit_height; none
//! (x = -1) when the score cannot be below score_bound. y_start: a lower bound of its y.
[[nodiscard]] Placement lowest_at(const Occupancy& occupied, const Footprint& fp, int x, int height,
                                  int fit_height, double waste_weight, double score_bound,
                                  int& hint, int y_start = 0);

//! The texture's occupied cells, and the same on the grid of blocks of g x g cells (a block is
//! occupied when one of its cells is).
struct Texture {
  Texture(int width, int height, int block)
      : fine(width, height),
        coarse(block > 1 ? (width + block - 1) / block : 1,
               block > 1 ? (height + block - 1) / block : 1),
        g(block) {}
  Occupancy fine, coarse;
  int g;
  bool empty = true;  //!< no chart placed yet: kept by fill only, write fine/coarse through it
  void fill(const Footprint& fp, const Placement& at) {
    empty = false;
    for (int i = 0; i < fp.width; ++i) {
      const int x = at.x + i;
      for (int r = fp.run_start[i]; r < fp.run_start[i + 1]; ++r) {
        const int y0 = at.y + fp.runs[r][0], y1 = at.y + fp.runs[r][1];
        fine.fill(x, y0, y1);
        if (g > 1) coarse.fill(x / g, y0 / g, y1 / g);
      }
      fine.refresh(x);
      if (g > 1 && (i == fp.width - 1 || (x + 1) % g == 0)) coarse.refresh(x / g);
    }
    fine.summarize(at.x, at.x + fp.width);
    if (g > 1) coarse.summarize(at.x / g, (at.x + fp.width - 1) / g + 1);
  }
};

//! Bottom-left fill of fp over the column offsets xs: the lowest score wins, then the
//! leftmost; placements whose score is not below `bound` are skipped (and bound lowered).
[[nodiscard]] Placement place_lowest(const Occupancy& occupied, const Footprint& fp, int height,
                                     int fit_height, double waste_weight, double& bound,
                                     const std::vector<int>& xs);

//! Column offsets 0 .. last, every 8th first (a low score found early bounds the rest).
[[nodiscard]] std::vector<int> all_offsets(int last);

}  // namespace mercator::unwrap_detail
