//! \file surface_output.hpp
//! Plain outputs of a B-spline surface: its JSON description, a tessellated OBJ coloured by
//! curvature, and curvature statistics on a parameter grid.
#pragma once

#include <mercator/spline/bspline.hpp>

#include <filesystem>

namespace mercator {

enum class CurvatureColour { gaussian, mean };

//! Writes {"degree": 3, "grid": [M, N], "knots_u": [...], "knots_v": [...],
//! "control_points": [[x, y, z], ...]} (u index outer) atomically.
//! \throw InputError on a malformed surface. \throw IOError if the file cannot be written.
void write_surface_json(const std::filesystem::path& path, const BSplineSurface& s);

//! Writes a (resolution+1)^2-vertex triangulation of the domain mapped by F, each vertex as
//! `v x y z r g b` coloured by the chosen curvature through the diverging colormap (symmetric
//! around 0), with `vn` normals and `f` faces, atomically.
//! \throw InputError on a malformed surface or resolution < 1. \throw IOError on write failure.
void write_tessellation_obj(const std::filesystem::path& path, const BSplineSurface& s,
                            int resolution, CurvatureColour colour);

struct CurvatureStats {
  double gaussian_min, gaussian_max, gaussian_mean, mean_min, mean_max, mean_mean;
};

//! Gaussian K and mean H curvature (H = (k1 + k2) / 2, sign by the normal F_u x F_v) at
//! samples_per_direction^2 points of a uniform grid over the domain (edges included); the mean is
//! the plain average over the grid points. Points with a degenerate normal are skipped.
//! \throw InputError on a malformed surface or samples_per_direction < 2.
[[nodiscard]] CurvatureStats curvature_stats(const BSplineSurface& s,
                                             int samples_per_direction = 1000);

}  // namespace mercator
