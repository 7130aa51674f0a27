// Command-line names of the weights, boundary maps and corner rules (and their inverses).
#include <mercator/error.hpp>
#include <mercator/param/boundary.hpp>
#include <mercator/param/weights.hpp>

#include <algorithm>
#include <array>
#include <string>
#include <utility>

namespace mercator {
namespace {

template <typename E, std::size_t N>
E from_name(const std::array<std::pair<E, const char*>, N>& table, std::string name,
            const char* what) {
  std::replace(name.begin(), name.end(), '_', '-');
  for (const auto& [value, text] : table)
    if (name == text) return value;
  std::string valid;
  for (const auto& [value, text] : table) valid += (valid.empty() ? "" : ", ") + std::string(text);
  throw InputError("unknown " + std::string(what) + " '" + name + "'; valid names: " + valid);
}

template <typename E, std::size_t N>
std::string to_name(const std::array<std::pair<E, const char*>, N>& table, E value) {
  for (const auto& [v, text] : table)
    if (v == value) return text;
  return "unknown";
}

constexpr std::array<std::pair<Weights, const char*>, 6> kWeights{{
    {Weights::uniform, "uniform"},
    {Weights::centripetal, "centripetal"},
    {Weights::chord, "chord"},
    {Weights::harmonic, "harmonic"},
    {Weights::shape_preserving, "shape-preserving"},
    {Weights::mean_value, "mean-value"},
}};
constexpr std::array<std::pair<BoundaryMap, const char*>, 5> kBoundary{{
    {BoundaryMap::circle, "circle"},
    {BoundaryMap::circle_uniform, "circle-uniform"},
    {BoundaryMap::square, "square"},
    {BoundaryMap::rectangle, "rectangle"},
    {BoundaryMap::project, "project"},
}};
constexpr std::array<std::pair<CornerRule, const char*>, 2> kCorners{{
    {CornerRule::angle, "angle"},
    {CornerRule::distance, "distance"},
}};

}  // namespace

std::string to_string(Weights w) {
  return to_name(kWeights, w);
}
std::string to_string(BoundaryMap b) {
  return to_name(kBoundary, b);
}
std::string to_string(CornerRule r) {
  return to_name(kCorners, r);
}
Weights weights_from_string(const std::string& name) {
  return from_name(kWeights, name, "weights");
}
BoundaryMap boundary_map_from_string(const std::string& name) {
  return from_name(kBoundary, name, "boundary map");
}
CornerRule corner_rule_from_string(const std::string& name) {
  return from_name(kCorners, name, "corner rule");
}

bool is_symmetric(Weights w) {
  return w == Weights::uniform || w == Weights::centripetal || w == Weights::chord ||
         w == Weights::harmonic;
}

}  // namespace mercator
