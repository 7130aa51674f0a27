//! \file cad_module_abi.hpp
//! The entry points of the CAD export module (libmercator_cad.so, src/spline/cad_export_module.cpp)
//! that the `mercator` binary looks up after dlopen (internal). The module is built from the same
//! sources as the binary, so the C++ types cross as they are; a module of another version is
//! refused (kCadModuleVersion), and exceptions do not cross: the entry catches them and returns
//! their kind and message.
#pragma once

#include <mercator/spline/bspline.hpp>
#include <mercator/spline/cad_export.hpp>

#include <cstddef>
#include <string>

namespace mercator::spline_detail {

enum class CadFormat : int { step = 0, iges = 1 };

//! What the entry returns: success or the kind of the exception write_step / write_iges threw.
enum class CadStatus : int { ok = 0, input_error = 1, io_error = 2, other_error = 3 };

//! `const char* mercator_cad_version()`: cad_module_identity() of the module's build.
inline constexpr const char* kCadModuleVersion = "mercator_cad_version";

//! Raised whenever the entry's signature or the types it takes change layout in a way their sizes
//! do not show (the version alone stays the same over many commits).
inline constexpr int kCadModuleAbi = 1;

//! The version, kCadModuleAbi and the sizes of the types that cross: a module left by an older
//! install whose types differ is refused instead of misread.
inline std::string cad_module_identity() {
  return std::string(MERCATOR_VERSION) + " abi " + std::to_string(kCadModuleAbi) + " " +
         std::to_string(sizeof(BSplineSurface)) + " " + std::to_string(sizeof(CadExportOptions));
}
//! `int mercator_cad_write(format, path, surface, options, message, capacity)`: write_step or
//! write_iges; on failure copies the exception's message (truncated, NUL-terminated) to message.
inline constexpr const char* kCadModuleWrite = "mercator_cad_write";

using CadModuleVersion = const char* (*)();
using CadModuleWrite = int (*)(CadFormat format, const char* path, const BSplineSurface* surface,
                               const CadExportOptions* options, char* message,
                               std::size_t capacity);

}  // namespace mercator::spline_detail
