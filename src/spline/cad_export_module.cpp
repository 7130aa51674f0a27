// The C entry points of libmercator_cad.so, the CAD export module the `mercator` binary loads on
// its first STEP / IGES output (spline/detail/cad_module_abi.hpp). Only these two symbols are
// exported (cad_export_module.map).
#include "spline/detail/cad_module_abi.hpp"

#include <mercator/error.hpp>
#include <mercator/spline/cad_export.hpp>

#include <cstring>
#include <exception>
#include <new>
#include <string>

namespace {

using mercator::spline_detail::CadFormat;
using mercator::spline_detail::CadStatus;

int fail(CadStatus status, const char* what, char* message, std::size_t capacity) {
  if (capacity > 0) {
    std::strncpy(message, what, capacity - 1);
    message[capacity - 1] = '\0';
  }
  return static_cast<int>(status);
}

}  // namespace

extern "C" const char* mercator_cad_version() {
  static const std::string identity = mercator::spline_detail::cad_module_identity();
  return identity.c_str();
}

extern "C" int mercator_cad_write(CadFormat format, const char* path,
                                  const mercator::BSplineSurface* surface,
                                  const mercator::CadExportOptions* options, char* message,
                                  std::size_t capacity) {
  try {
    if (format == CadFormat::step)
      mercator::write_step(path, *surface, *options);
    else
      mercator::write_iges(path, *surface, *options);
    return static_cast<int>(CadStatus::ok);
  } catch (const mercator::InputError& e) {
    return fail(CadStatus::input_error, e.what(), message, capacity);
  } catch (const mercator::IOError& e) {
    return fail(CadStatus::io_error, e.what(), message, capacity);
  } catch (const std::bad_alloc&) {
    return fail(CadStatus::other_error, "out of memory", message, capacity);
  } catch (const std::exception& e) {
    return fail(CadStatus::other_error, e.what(), message, capacity);
  } catch (...) {
    return fail(CadStatus::other_error, "unknown exception in the CAD export module", message,
                capacity);
  }
}
