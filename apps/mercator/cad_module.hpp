// STEP / IGES outputs through the CAD export module libmercator_cad.so (the OpenCASCADE code),
// which the binary loads on its first CAD output from MERCATOR_CAD_MODULE, a path relative to
// the binary's folder that holds in the build tree and in the install tree: no other command
// maps OpenCASCADE's libraries (ALGORITHMS.md, "Surface outputs").
#pragma once

#include <mercator/spline/bspline.hpp>
#include <mercator/spline/cad_export.hpp>

#include <filesystem>

namespace mercator::cli {

//! Loads the module (once per process; RTLD_LOCAL: its symbols stay its own).
//! \throw ExitError{kBadInput} naming the module's path and the fix if it is missing, cannot be
//!        loaded or belongs to another version of mercator.
void load_cad_module();

//! write_step (step) or write_iges through the module, loading it first if needed; the
//! InputError / IOError it throws come back as the same exceptions.
void write_cad_file(const std::filesystem::path& path, const BSplineSurface& s,
                    const CadExportOptions& o, bool step);

}  // namespace mercator::cli
