// Loads libmercator_cad.so from MERCATOR_CAD_MODULE (../lib/mercator relative to the binary's
// folder) and writes STEP / IGES through its C entry point.
#include "cad_module.hpp"

#include "cli_common.hpp"

#include "spline/detail/cad_module_abi.hpp"

#include <mercator/error.hpp>

#include <dlfcn.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>

namespace mercator::cli {
namespace {

using spline_detail::CadFormat;
using spline_detail::CadModuleVersion;
using spline_detail::CadModuleWrite;
using spline_detail::CadStatus;

ExitError unusable(const std::filesystem::path& module, const std::string& why) {
  return ExitError{kBadInput, "cannot write STEP / IGES: the CAD export module " + module.string() +
                                  " " + why +
                                  "; install mercator whole (`cmake --install`) so that the module "
                                  "lies there, or write the surface as .json or .obj"};
}

std::filesystem::path module_path() {
  std::error_code error;
  const std::filesystem::path binary = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error)
    throw unusable(MERCATOR_CAD_MODULE,
                   "cannot be found: the binary's folder is unknown (/proc/self/exe: " +
                       error.message() + ")");
  return (binary.parent_path() / MERCATOR_CAD_MODULE).lexically_normal();
}

CadModuleWrite open_module() {
  const std::filesystem::path path = module_path();
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    throw unusable(path, std::string("cannot be loaded (") + (why ? why : "dlopen failed") + ")");
  }
  const auto version =
      reinterpret_cast<CadModuleVersion>(dlsym(handle, spline_detail::kCadModuleVersion));
  const auto write =
      reinterpret_cast<CadModuleWrite>(dlsym(handle, spline_detail::kCadModuleWrite));
  if (version == nullptr || write == nullptr || version() != spline_detail::cad_module_identity()) {
    dlclose(handle);
    throw unusable(
        path, "is not the one of this mercator (" + spline_detail::cad_module_identity() + ")");
  }
  return write;  // the module stays loaded until the process ends
}

CadModuleWrite cad_module() {
  static const CadModuleWrite write = open_module();  // retried on the next call if it threw
  return write;
}

}  // namespace

void load_cad_module() {
  cad_module();
}

void write_cad_file(const std::filesystem::path& path, const BSplineSurface& s,
                    const CadExportOptions& o, bool step) {
  char message[4096] = {};
  const auto status = static_cast<CadStatus>(cad_module()(
      step ? CadFormat::step : CadFormat::iges, path.c_str(), &s, &o, message, sizeof message));
  switch (status) {
    case CadStatus::ok:
      return;
    case CadStatus::input_error:
      throw InputError(message);
    case CadStatus::io_error:
      throw IOError(message);
    default:
      throw std::runtime_error(message);
  }
}

}  // namespace mercator::cli
