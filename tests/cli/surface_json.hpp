// The BSplineSurface of a `mercator fit -o S.json` file, read independently of the library.
#pragma once

#include <mercator/spline/bspline.hpp>

#include <nlohmann/json.hpp>

#include <vector>

namespace mercator::testing {

inline BSplineSurface surface_from_json(const nlohmann::json& j) {
  const int m = j["grid"][0], n = j["grid"][1];
  const std::vector<double> ku = j["knots_u"], kv = j["knots_v"];
  BSplineSurface s = make_uniform_bspline(m, n, ku.at(3), ku.at(m), kv.at(3), kv.at(n));
  for (int i = 0; i < m * n; ++i)
    s.control_points[i] =
        Vec3(j["control_points"][i][0], j["control_points"][i][1], j["control_points"][i][2]);
  return s;
}

}  // namespace mercator::testing
