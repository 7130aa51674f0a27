//! \file cad_export.hpp
//! STEP (AP214, B_SPLINE_SURFACE_WITH_KNOTS) and IGES (entity 128) export of a bicubic B-spline
//! surface through OpenCASCADE, optionally trimmed to a loop in parameter space.
#pragma once

#include <mercator/spline/bspline.hpp>

#include <filesystem>
#include <vector>

namespace mercator {

struct CadExportOptions {
  std::vector<Vec2> trim_loop{};  //!< parameter-space loop; empty: untrimmed
};

//! Writes the surface as one face (untrimmed: the whole domain; trimmed: bounded by trim_loop)
//! to a STEP AP214 file, atomically (a temporary file renamed over `path`).
//! \throw InputError on a malformed surface (sizes, knots, non-finite values) or a trim loop that
//!        is not a simple polygon of >= 3 distinct points inside the domain.
//! \throw IOError if the file cannot be written.
void write_step(const std::filesystem::path& path, const BSplineSurface& s,
                const CadExportOptions& o = {});

//! Like write_step, as an IGES 5.3 file (rational B-spline surface, entity 128; trimmed:
//! a trimmed surface entity 144 through OpenCASCADE's BRep mode).
void write_iges(const std::filesystem::path& path, const BSplineSurface& s,
                const CadExportOptions& o = {});

}  // namespace mercator
