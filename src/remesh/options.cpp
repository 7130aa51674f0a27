// Names of the remeshing choices (thesis ch. 3).
#include <mercator/error.hpp>
#include <mercator/remesh/options.hpp>

namespace mercator {

std::string to_string(RemeshWeights w) {
  return w == RemeshWeights::uniform ? "uniform" : "area";
}
std::string to_string(RemeshSpace s) {
  return s == RemeshSpace::planar ? "planar" : "spatial";
}
RemeshWeights remesh_weights_from_string(const std::string& name) {
  if (name == "uniform") return RemeshWeights::uniform;
  if (name == "area") return RemeshWeights::area;
  throw InputError("unknown remesh weights '" + name + "'; use uniform or area (thesis eq. 3.2)");
}
RemeshSpace remesh_space_from_string(const std::string& name) {
  if (name == "planar") return RemeshSpace::planar;
  if (name == "spatial") return RemeshSpace::spatial;
  throw InputError("unknown space '" + name + "'; use planar or spatial (thesis 3.2.1, 3.2.2)");
}

}  // namespace mercator
