//! \file histogram.hpp
//! Histograms of per-face quantities, and the two of thesis Fig. 3.14 / 3.15 / 3.19: relative
//! triangle size and shape deformation.
#pragma once

#include <mercator/core/surface_mesh.hpp>
#include <mercator/metrics/distortion.hpp>

#include <cstddef>
#include <optional>
#include <vector>

namespace mercator {

struct HistogramOptions {
  int bins = 20;              //!< number of bins, >= 1
  std::optional<double> min;  //!< lower edge; default the smallest finite value (> 0 if log)
  std::optional<double> max;  //!< upper edge; default the largest finite value
  //! Bins of equal width in log10(value); values <= 0 count as `below`.
  bool log_scale = false;
};

//! Bin i counts the values v with edges[i] <= v < edges[i+1]; the last bin also holds v == max.
//! A bound not given comes from the data; if the range is then empty (all values equal, or all on
//! the wrong side of the given bound) the bounds not given move to v - 0.5 / v + 0.5 (log: v/2,
//! 2v). With no usable value at all the default range is [0, 1] (log: [1, 10]).
struct Histogram {
  std::vector<double> edges;        //!< bins + 1 increasing edges; edges[0] = min, back() = max
  std::vector<std::size_t> counts;  //!< bins
  std::size_t below = 0;            //!< finite values < min (and <= 0 on a log scale)
  std::size_t above = 0;            //!< finite values > max
  std::size_t non_finite = 0;       //!< NaN and +-inf
  bool log_scale = false;

  //! sum of counts + below + above + non_finite == number of values.
  [[nodiscard]] std::size_t total() const;
  //! The bin a value falls in, or -1 when it is below, above or not finite.
  [[nodiscard]] int bin_of(double value) const;
};

//! \throw InputError if bins < 1, both bounds given and min >= max, a bound is not finite, or
//!        log_scale with a bound <= 0.
[[nodiscard]] Histogram histogram(const std::vector<double>& values,
                                  const HistogramOptions& options = {});

//! Relative triangle size of a mesh (thesis Fig. 3.14 left): area(T) / mean face area, per face.
[[nodiscard]] std::vector<double> relative_triangle_sizes(const SurfaceMesh& mesh);

//! Shape deformation of a mesh's triangles (thesis Fig. 3.14 right, after Fig. 3.13): E_2
//! (eq. 1.21) of the linear map from an equilateral triangle onto T, = (a^2 + b^2 + c^2) / (2
//! sqrt(3) area(T)) with a, b, c the side lengths of T; 2 for an equilateral triangle, +inf for a
//! degenerate one.
[[nodiscard]] std::vector<double> triangle_shape_deformation(const SurfaceMesh& mesh);

//! The pair of histograms the thesis shows side by side.
struct QualityHistograms {
  Histogram relative_size;      //!< log scale, range symmetric about 1: [1/R, R] (R = 2 if all 1)
  Histogram shape_deformation;  //!< linear, range [2, max] (max = 3 if all 2)
};

//! Fig. 3.14 for a mesh (e.g. a remesh): relative_triangle_sizes, triangle_shape_deformation.
[[nodiscard]] QualityHistograms mesh_quality_histograms(const SurfaceMesh& mesh, int bins = 20);

//! The same two for a parameterization: per_face_area_ratio (uv area share / 3D area share) and
//! per_face_mips (E_2 of the 3D -> uv map). Flipped faces fall `below` / `non_finite`.
//! \throw InputError if the metrics were measured without per-face arrays.
[[nodiscard]] QualityHistograms distortion_histograms(const DistortionMetrics& metrics,
                                                      int bins = 20);

}  // namespace mercator
