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

namespace mercator::spline_detail {

enum class CadFormat : int { step = 0, iges = 1 };

//! What the entry returns: success or the kind of the exception write_step / write_iges threw.
enum class CadStatus : int { ok = 0, input_error = 1, io_error = 2, other_error = 3 };

//! `const char* mercator_cad_version()`: the MERCATOR_VERSION the module was built with.
inline constexpr const char* kCadModuleVersion = "mercator_cad_version";
//! `int mercator_cad_write(format, path, surface, options, message, capacity)`: write_step or
//! write_iges; on failure copies the exception's message (truncated, NUL-terminated) to message.
inline constexpr const char* kCadModuleWrite = "mercator_cad_write";

using CadModuleVersion = const char* (*)();
using CadModuleWrite = int (*)(CadFormat format, const char* path, const BSplineSurface* surface,
                               const CadExportOptions* options, char* message,
                               std::size_t capacity);

}  // namespace mercator::spline_detail
