// Tests of include/mercator/spline/surface_output.hpp: the JSON round trip, the OBJ tessellation
// (positions on the surface, colours of the colormap, face count) and curvature statistics of
// exactly represented plane / parabolic-cylinder / paraboloid / cubic height fields against the
// analytic curvature of a graph z = f(x, y).
#include <mercator/error.hpp>
#include <mercator/render/colormap.hpp>
#include <mercator/spline/bspline.hpp>
#include <mercator/spline/surface_output.hpp>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "test_data.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace mercator {
namespace {

namespace fs = std::filesystem;

//! A height polynomial z = sum coefficient[a][b] u^a v^b (a, b <= 3) and its derivatives.
struct Height {
  std::array<std::array<double, 4>, 4> coefficient{};
  [[nodiscard]] double derivative(double u, double v, int du, int dv) const {
    auto term = [](double x, int power, int d) {  // d/dx^d of x^power
      double factor = 1.0;
      for (int k = 0; k < d; ++k) factor *= power - k;
      return power < d ? 0.0 : factor * std::pow(x, power - d);
    };
    double sum = 0.0;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) sum += coefficient[a][b] * term(u, a, du) * term(v, b, dv);
    return sum;
  }
};

//! The blossom of x^power at (x1, x2, x3): e_power(x1, x2, x3) / binomial(3, power).
double blossom(int power, double x1, double x2, double x3) {
  switch (power) {
    case 0:
      return 1.0;
    case 1:
      return (x1 + x2 + x3) / 3.0;
    case 2:
      return (x1 * x2 + x1 * x3 + x2 * x3) / 3.0;
    default:
      return x1 * x2 * x3;
  }
}

//! The graph (u, v, h(u, v)) over [u0, u1] x [v0, v1] as a 6 x 7 bicubic B-spline, exactly: each
//! control point is the blossom of the polynomial at the three knots after it.
BSplineSurface graph_surface(const Height& h, double u0, double u1, double v0, double v1) {
  auto s = make_uniform_bspline(6, 7, u0, u1, v0, v1);
  for (int i = 0; i < s.size_u; ++i)
    for (int j = 0; j < s.size_v; ++j) {
      const double* t = &s.knots_u[i + 1];
      const double* r = &s.knots_v[j + 1];
      double z = 0.0;
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b)
          z += h.coefficient[a][b] * blossom(a, t[0], t[1], t[2]) * blossom(b, r[0], r[1], r[2]);
      s.control_points[i * s.size_v + j] =
          Vec3(blossom(1, t[0], t[1], t[2]), blossom(1, r[0], r[1], r[2]), z);
    }
  return s;
}

//! K and H of the graph z = h(x, y) with the upward normal (do Carmo 3.3, Ex. 5).
std::pair<double, double> graph_curvature(const Height& h, double x, double y) {
  const double fx = h.derivative(x, y, 1, 0), fy = h.derivative(x, y, 0, 1);
  const double fxx = h.derivative(x, y, 2, 0), fxy = h.derivative(x, y, 1, 1),
               fyy = h.derivative(x, y, 0, 2);
  const double w = 1.0 + fx * fx + fy * fy;
  return {(fxx * fyy - fxy * fxy) / (w * w),
          ((1 + fy * fy) * fxx - 2 * fx * fy * fxy + (1 + fx * fx) * fyy) / (2 * std::pow(w, 1.5))};
}

//! The statistics of the analytic curvature on the same grid curvature_stats samples.
CurvatureStats analytic_stats(const Height& h, double u0, double u1, double v0, double v1,
                              int samples) {
  CurvatureStats st{1e300, -1e300, 0.0, 1e300, -1e300, 0.0};
  for (int a = 0; a < samples; ++a)
    for (int b = 0; b < samples; ++b) {
      const double u = a == samples - 1 ? u1 : u0 + (u1 - u0) * a / (samples - 1);
      const double v = b == samples - 1 ? v1 : v0 + (v1 - v0) * b / (samples - 1);
      const auto [k, m] = graph_curvature(h, u, v);
      st.gaussian_min = std::min(st.gaussian_min, k);
      st.gaussian_max = std::max(st.gaussian_max, k);
      st.gaussian_mean += k / (samples * samples);
      st.mean_min = std::min(st.mean_min, m);
      st.mean_max = std::max(st.mean_max, m);
      st.mean_mean += m / (samples * samples);
    }
  return st;
}

void expect_stats_near(const CurvatureStats& got, const CurvatureStats& want, double tolerance) {
  EXPECT_NEAR(got.gaussian_min, want.gaussian_min, tolerance);
  EXPECT_NEAR(got.gaussian_max, want.gaussian_max, tolerance);
  EXPECT_NEAR(got.gaussian_mean, want.gaussian_mean, tolerance);
  EXPECT_NEAR(got.mean_min, want.mean_min, tolerance);
  EXPECT_NEAR(got.mean_max, want.mean_max, tolerance);
  EXPECT_NEAR(got.mean_mean, want.mean_mean, tolerance);
}

TEST(CurvatureStats, TiltedPlaneIsFlat) {
  Height plane;
  plane.coefficient[0][0] = 1.0;
  plane.coefficient[1][0] = 0.5;
  plane.coefficient[0][1] = -2.0;
  const auto st = curvature_stats(graph_surface(plane, 0, 1, 0, 1), 50);
  expect_stats_near(st, {0, 0, 0, 0, 0, 0}, 1e-12);
}

TEST(CurvatureStats, ParabolicCylinderHasZeroGaussianCurvature) {
  Height cylinder;  // z = u^2 / 2: K = 0, H = 1 / (2 (1 + u^2)^1.5), 1/2 on the axis u = 0
  cylinder.coefficient[2][0] = 0.5;
  const auto st = curvature_stats(graph_surface(cylinder, -1, 1, 0, 3), 101);
  expect_stats_near(st, analytic_stats(cylinder, -1, 1, 0, 3, 101), 1e-10);
  EXPECT_NEAR(st.gaussian_min, 0.0, 1e-12);
  EXPECT_NEAR(st.gaussian_max, 0.0, 1e-12);
  EXPECT_NEAR(st.mean_max, 0.5, 1e-12);
  EXPECT_NEAR(st.mean_min, 0.5 / std::pow(2.0, 1.5), 1e-12);
}

TEST(CurvatureStats, ParaboloidApexIsSphereLike) {
  // z = (u^2 + v^2) / (2R) osculates the sphere of radius R at the apex: K = 1/R^2, H = 1/R.
  const double radius = 4.0;
  Height paraboloid;
  paraboloid.coefficient[2][0] = paraboloid.coefficient[0][2] = 0.5 / radius;
  const auto st = curvature_stats(graph_surface(paraboloid, -1, 1, -1, 1), 201);
  expect_stats_near(st, analytic_stats(paraboloid, -1, 1, -1, 1, 201), 1e-10);
  EXPECT_NEAR(st.gaussian_max, 1.0 / (radius * radius), 1e-12);  // the apex is a grid point
  EXPECT_NEAR(st.mean_max, 1.0 / radius, 1e-12);
}

TEST(CurvatureStats, CubicHeightFieldMatchesTheAnalyticCurvature) {
  Height cubic;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coefficient(-0.5, 0.5);
  for (auto& row : cubic.coefficient)
    for (double& c : row) c = coefficient(rng);
  const auto st = curvature_stats(graph_surface(cubic, -1, 0.5, 0.25, 1.5), 64);
  expect_stats_near(st, analytic_stats(cubic, -1, 0.5, 0.25, 1.5, 64), 1e-9);
  EXPECT_LT(st.gaussian_min, st.gaussian_max);
}

TEST(CurvatureStats, Throws) {
  Height plane;
  auto s = graph_surface(plane, 0, 1, 0, 1);
  EXPECT_THROW((void)curvature_stats(s, 1), InputError);
  for (Vec3& c : s.control_points) c = Vec3(1, 2, 3);  // every point degenerate
  EXPECT_THROW((void)curvature_stats(s, 10), InputError);
  s.control_points.pop_back();
  EXPECT_THROW((void)curvature_stats(s, 10), InputError);
}

BSplineSurface random_surface(unsigned seed) {
  auto s = make_uniform_bspline(5, 8, -0.25, 1.75, 2.0, 3.0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  for (Vec3& c : s.control_points) c = Vec3(noise(rng), noise(rng), noise(rng)) * 1e3;
  return s;
}

TEST(WriteSurfaceJson, RoundTripsEveryNumberExactly) {
  const auto dir = testing::scratch_dir("surface-json");
  const auto s = random_surface(1);
  write_surface_json(dir / "s.json", s);
  std::ifstream in(dir / "s.json");
  const auto json = nlohmann::json::parse(in);
  EXPECT_EQ(json.at("degree").get<int>(), 3);
  EXPECT_EQ(json.at("grid").get<std::vector<int>>(), (std::vector<int>{s.size_u, s.size_v}));
  EXPECT_EQ(json.at("knots_u").get<std::vector<double>>(), s.knots_u);
  EXPECT_EQ(json.at("knots_v").get<std::vector<double>>(), s.knots_v);
  const auto& points = json.at("control_points");
  ASSERT_EQ(points.size(), s.control_points.size());
  for (int i = 0; i < s.size_u; ++i)
    for (int j = 0; j < s.size_v; ++j) {
      const auto xyz = points.at(i * s.size_v + j).get<std::vector<double>>();  // u outer
      ASSERT_EQ(xyz.size(), 3u);
      EXPECT_EQ(Vec3(xyz[0], xyz[1], xyz[2]), s.control(i, j));
    }
  fs::remove_all(dir);
}

TEST(WriteSurfaceJson, MalformedSurfaceThrowsAndWritesNothing) {
  const auto dir = testing::scratch_dir("surface-json-bad");
  auto s = random_surface(2);
  s.knots_u.pop_back();
  EXPECT_THROW(write_surface_json(dir / "s.json", s), InputError);
  EXPECT_THROW(write_surface_json(dir / "missing" / "s.json", random_surface(2)), IOError);
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

struct Obj {
  std::vector<Vec3> positions, colours, normals;
  std::vector<std::array<int, 3>> faces;
};

Obj read_obj(const fs::path& path) {
  std::ifstream in(path);
  Obj obj;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string tag;
    fields >> tag;
    if (tag == "v") {
      Vec3 p, c;
      fields >> p.x() >> p.y() >> p.z() >> c.x() >> c.y() >> c.z();
      obj.positions.push_back(p);
      obj.colours.push_back(c);
    } else if (tag == "vn") {
      Vec3 n;
      fields >> n.x() >> n.y() >> n.z();
      obj.normals.push_back(n);
    } else if (tag == "f") {
      std::array<int, 3> f{};
      for (int& v : f) {
        std::string corner;
        fields >> corner;
        v = std::stoi(corner.substr(0, corner.find('/')));
      }
      obj.faces.push_back(f);
    }
  }
  return obj;
}

TEST(WriteTessellationObj, VerticesLieOnTheSurfaceWithColoursOfTheMap) {
  const auto dir = testing::scratch_dir("surface-obj");
  const auto s = random_surface(3);
  const int resolution = 12;
  write_tessellation_obj(dir / "s.obj", s, resolution, CurvatureColour::mean);
  const Obj obj = read_obj(dir / "s.obj");
  ASSERT_EQ(obj.positions.size(), 169u);
  ASSERT_EQ(obj.normals.size(), 169u);
  ASSERT_EQ(obj.faces.size(), 2u * resolution * resolution);
  for (int a = 0; a <= resolution; ++a)
    for (int b = 0; b <= resolution; ++b) {
      const double u = s.u_min() + (s.u_max() - s.u_min()) * a / resolution;
      const double v = s.v_min() + (s.v_max() - s.v_min()) * b / resolution;
      const auto p = evaluate_derivatives(s, u, v);
      const std::size_t k = a * (resolution + 1) + b;
      EXPECT_LT((obj.positions[k] - p.f).norm(), 1e-6 * 1e3) << k;  // 10 significant digits
      EXPECT_GT(obj.normals[k].dot(p.f_u.cross(p.f_v).normalized()), 1.0 - 1e-8) << k;
    }
  bool blue = false, red = false;
  for (const Vec3& c : obj.colours) {
    EXPECT_TRUE((c.array() >= 0.0).all() && (c.array() <= 1.0).all());
    blue |= c.z() > c.x() + 0.2;
    red |= c.x() > c.z() + 0.2;
  }
  EXPECT_TRUE(blue && red);  // a random surface bends both ways
  for (const auto& f : obj.faces)
    for (int v : f) EXPECT_TRUE(v >= 1 && v <= 169);
  fs::remove_all(dir);
}

TEST(WriteTessellationObj, AFlatSurfaceIsTheCentreColour) {
  const auto dir = testing::scratch_dir("surface-obj-flat");
  Height plane;
  plane.coefficient[1][1] = 0.0;
  plane.coefficient[1][0] = 0.3;
  write_tessellation_obj(dir / "p.obj", graph_surface(plane, 0, 1, 0, 1), 5,
                         CurvatureColour::gaussian);
  const Rgb grey = colormap_color(Colormap::diverging, 0.5);
  for (const Vec3& c : read_obj(dir / "p.obj").colours)
    EXPECT_LT((c - Vec3(grey.r, grey.g, grey.b)).norm(), 1e-9);
  fs::remove_all(dir);
}

TEST(WriteTessellationObj, Throws) {
  const auto dir = testing::scratch_dir("surface-obj-bad");
  EXPECT_THROW(write_tessellation_obj(dir / "s.obj", random_surface(4), 0, CurvatureColour::mean),
               InputError);
  auto s = random_surface(4);
  s.size_v = 2;
  EXPECT_THROW(write_tessellation_obj(dir / "s.obj", s, 4, CurvatureColour::mean), InputError);
  EXPECT_THROW(
      write_tessellation_obj(dir / "no" / "s.obj", random_surface(4), 4, CurvatureColour::mean),
      IOError);
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mercator
