//! \file plot.hpp
//! Line plots (solver convergence, thesis Figs. 1.19-1.23; energy traces) and histograms
//! (thesis Fig. 3.14) written as PNG, SVG or PDF.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace mercator {

//! One polyline of a plot.
struct PlotSeries {
  std::string name;        //!< legend entry; empty: not in the legend
  std::vector<double> xs;  //!< same length as ys
  std::vector<double> ys;
};

struct PlotOptions {
  std::filesystem::path path;  //!< .png, .svg or .pdf
  std::string title;
  std::string x_label;
  std::string y_label;
  bool log_x = false;  //!< logarithmic x axis; points with x <= 0 are skipped
  bool log_y = false;  //!< logarithmic y axis (residuals); points with y <= 0 are skipped
  std::vector<PlotSeries> series;
  int width_px = 900;   //!< 200 .. 16384
  int height_px = 600;  //!< 150 .. 16384
};

struct HistogramPlotOptions {
  std::filesystem::path path;  //!< .png, .svg or .pdf
  std::string title;
  std::string x_label;
  std::string y_label = "faces";
  std::vector<double> bin_edges;  //!< increasing, counts.size() + 1 of them
  std::vector<double> counts;     //!< bar heights, finite and >= 0
  bool log_x = false;             //!< logarithmic x axis; needs bin_edges > 0
  int width_px = 900;
  int height_px = 600;
};

//! What a plot function drew.
struct PlotResult {
  std::size_t points_drawn = 0;
  //! Points left out: non-finite coordinates, or <= 0 on a logarithmic axis. The line is broken
  //! there.
  std::size_t points_skipped = 0;
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;  //!< axis ranges used
  std::vector<std::string> warnings;
};

//! Draws the series as lines (with markers when a series has at most 40 points) over axes with
//! ticks and grid (powers of ten on a log axis), axis labels, title and a legend, and writes the
//! file atomically. A plot without drawable points still gets its axes (and a warning).
//! \throw InputError on an unknown extension, a series whose xs and ys differ in length, sizes
//!        out of range.
//! \throw IOError if the file cannot be written; the old file is then untouched.
[[nodiscard]] PlotResult plot_lines(const PlotOptions& options);

//! Draws a bar chart: bar i spans [bin_edges[i], bin_edges[i+1]] with height counts[i].
//! \throw InputError on an unknown extension, bin_edges.size() != counts.size() + 1, no bins,
//!        edges not strictly increasing or not finite (or <= 0 with log_x), counts negative or
//!        not finite.
//! \throw IOError if the file cannot be written; the old file is then untouched.
[[nodiscard]] PlotResult plot_histogram(const HistogramPlotOptions& options);

}  // namespace mercator
