// Tests of include/mercator/spline/cad_export.hpp: STEP and IGES round trips through
// OpenCASCADE's own readers (the surface evaluates like ours to 1e-9, degree 3, the same poles,
// not periodic), the entity types in the files, trimmed faces valid by BRepCheck and classifying
// points inside / outside the loop, silence, atomic writes and every documented throw.
#include <mercator/error.hpp>
#include <mercator/spline/bspline.hpp>
#include <mercator/spline/cad_export.hpp>

#include <gtest/gtest.h>

#include "spline/detail/cad_export_readback.hpp"
#include "test_data.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace mercator {
namespace {

namespace fs = std::filesystem;
using spline_detail::read_cad_back;

//! A 7 x 5 surface over [0.5, 2.5] x [-1, 3] with seeded random control points over a wavy sheet.
BSplineSurface random_surface(unsigned seed) {
  auto s = make_uniform_bspline(7, 5, 0.5, 2.5, -1.0, 3.0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-0.3, 0.3);
  for (int i = 0; i < s.size_u; ++i)
    for (int j = 0; j < s.size_v; ++j)
      s.control_points[i * s.size_v + j] = Vec3(i + noise(rng), 2.0 * j + noise(rng), noise(rng));
  return s;
}

std::vector<Vec2> random_parameters(const BSplineSurface& s, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(s.u_min(), s.u_max()), v(s.v_min(), s.v_max());
  std::vector<Vec2> uv;
  for (int k = 0; k < count; ++k) uv.emplace_back(u(rng), v(rng));
  uv.emplace_back(s.u_min(), s.v_min());  // the corners too
  uv.emplace_back(s.u_max(), s.v_max());
  return uv;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

//! Files in folder whose name starts with '.' (the writers' temporaries).
int hidden_files(const fs::path& folder) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(folder))
    count += entry.path().filename().string().starts_with(".");
  return count;
}

using Writer = void (*)(const fs::path&, const BSplineSurface&, const CadExportOptions&);
struct Format {
  const char* name;
  const char* extension;
  Writer write;
};

class CadRoundTrip : public ::testing::TestWithParam<Format> {};

TEST_P(CadRoundTrip, OpenCascadeReadsBackTheSameSurface) {
  const auto dir = testing::scratch_dir(std::string("cad-roundtrip-") + GetParam().name);
  const auto s = random_surface(1);
  const fs::path file = dir / (std::string("surface") + GetParam().extension);
  GetParam().write(file, s, {});
  const auto uv = random_parameters(s, 200, 2);
  const auto back = read_cad_back(file, uv);
  EXPECT_EQ(back.faces, 1);
  EXPECT_TRUE(back.valid);
  ASSERT_TRUE(back.bspline);
  EXPECT_EQ(back.poles_u, s.size_u);
  EXPECT_EQ(back.poles_v, s.size_v);
  EXPECT_EQ(back.degree_u, 3);
  EXPECT_EQ(back.degree_v, 3);
  EXPECT_FALSE(back.periodic);
  for (std::size_t k = 0; k < uv.size(); ++k) {
    EXPECT_LT((back.points[k] - evaluate(s, uv[k].x(), uv[k].y())).norm(), 1e-9) << k;
    EXPECT_EQ(back.inside[k] || k >= uv.size() - 2, true) << k;  // corners are ON the boundary
  }
  EXPECT_EQ(hidden_files(dir), 0);
  fs::remove_all(dir);
}

TEST_P(CadRoundTrip, LargeCoordinatesKeepTheirDigits) {
  // coordinates near 5000: 9 significant digits (IGES's default) would move them by ~5e-6
  const auto dir = testing::scratch_dir(std::string("cad-digits-") + GetParam().name);
  auto s = random_surface(9);
  for (Vec3& c : s.control_points) c = 1000.0 * c + Vec3(5000.0, -5000.0, 5000.0);
  const fs::path file = dir / (std::string("big") + GetParam().extension);
  GetParam().write(file, s, {});
  const auto uv = random_parameters(s, 50, 10);
  const auto back = read_cad_back(file, uv);
  for (std::size_t k = 0; k < uv.size(); ++k)
    EXPECT_LT((back.points[k] - evaluate(s, uv[k].x(), uv[k].y())).norm(), 1e-9) << k;
  fs::remove_all(dir);
}

TEST_P(CadRoundTrip, TrimmedFaceIsValidAndBoundedByTheLoop) {
  const auto dir = testing::scratch_dir(std::string("cad-trim-") + GetParam().name);
  const auto s = random_surface(3);
  const Vec2 centre(1.5, 1.0);
  const double radius = 0.8;
  std::vector<Vec2> loop;
  for (int k = 0; k < 48; ++k) {
    const double angle = -2.0 * std::numbers::pi * k / 48;  // clockwise: the writer reverses it
    loop.push_back(centre + radius * Vec2(std::cos(angle), std::sin(angle)));
  }
  EXPECT_TRUE(spline_detail::exported_face_is_valid(s, loop));
  const fs::path file = dir / (std::string("trimmed") + GetParam().extension);
  GetParam().write(file, s, {loop});
  std::vector<Vec2> uv;
  std::vector<int> expected;
  for (int k = 0; k < 24; ++k) {
    const double angle = 2.0 * std::numbers::pi * (k + 0.5) / 24;
    const Vec2 direction(std::cos(angle), std::sin(angle));
    uv.push_back(centre + 0.9 * radius * direction);  // inside the 48-gon (its inradius ~0.998 r)
    expected.push_back(1);
    uv.push_back(centre + 1.1 * radius * direction);
    expected.push_back(0);
  }
  uv.push_back(centre);
  expected.push_back(1);
  const auto back = read_cad_back(file, uv);
  EXPECT_EQ(back.faces, 1);
  EXPECT_TRUE(back.valid);
  ASSERT_TRUE(back.bspline);
  EXPECT_EQ(back.poles_u, s.size_u);
  for (std::size_t k = 0; k < uv.size(); ++k) {
    EXPECT_EQ(back.inside[k], expected[k]) << uv[k].transpose();
    EXPECT_LT((back.points[k] - evaluate(s, uv[k].x(), uv[k].y())).norm(), 1e-9) << k;
  }
  fs::remove_all(dir);
}

TEST_P(CadRoundTrip, LoopTouchingTheDomainBoxIsValid) {
  // a fit's domain is the bounding box of its parameters, so the boundary's image touches it
  const auto dir = testing::scratch_dir(std::string("cad-touch-") + GetParam().name);
  const auto s = random_surface(11);
  const double u0 = s.u_min(), u1 = s.u_max(), v0 = s.v_min(), v1 = s.v_max();
  const double um = 0.5 * (u0 + u1), vm = 0.5 * (v0 + v1);
  const std::vector<Vec2> diamond = {{um, v0}, {u1, vm}, {um, v1}, {u0, vm}, {u0, v0 + 0.1}};
  EXPECT_TRUE(spline_detail::exported_face_is_valid(s, diamond));
  const fs::path file = dir / (std::string("touch") + GetParam().extension);
  GetParam().write(file, s, {diamond});
  const std::vector<Vec2> uv = {{um, vm}, {u1 - 0.05, v1 - 0.05}};
  const auto back = read_cad_back(file, uv);
  EXPECT_TRUE(back.valid);
  EXPECT_EQ(back.inside, (std::vector<int>{1, 0}));
  fs::remove_all(dir);
}

TEST_P(CadRoundTrip, WritesNothingToStandardOutput) {
  const auto dir = testing::scratch_dir(std::string("cad-quiet-") + GetParam().name);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  GetParam().write(dir / (std::string("a") + GetParam().extension), random_surface(4), {});
  GetParam().write(dir / (std::string("b") + GetParam().extension), random_surface(4),
                   {{{1.0, 0.0}, {2.0, 0.0}, {1.5, 2.0}}});
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  fs::remove_all(dir);
}

TEST_P(CadRoundTrip, BadInputThrowsAndWritesNothing) {
  const auto dir = testing::scratch_dir(std::string("cad-bad-") + GetParam().name);
  const fs::path file = dir / (std::string("x") + GetParam().extension);
  auto s = random_surface(5);
  auto wrong_count = s;
  wrong_count.control_points.pop_back();
  EXPECT_THROW(GetParam().write(file, wrong_count, {}), InputError);
  auto not_increasing = s;
  not_increasing.knots_u[4] = not_increasing.knots_u[3];
  EXPECT_THROW(GetParam().write(file, not_increasing, {}), InputError);
  auto not_finite = s;
  not_finite.control_points[3].z() = std::nan("");
  EXPECT_THROW(GetParam().write(file, not_finite, {}), InputError);
  auto too_small = make_uniform_bspline(4, 4, 0, 1, 0, 1);
  too_small.size_u = 3;
  EXPECT_THROW(GetParam().write(file, too_small, {}), InputError);
  const std::vector<Vec2> bow_tie = {{1.0, 0.0}, {2.0, 2.0}, {2.0, 0.0}, {1.0, 2.0}};
  EXPECT_THROW(GetParam().write(file, s, {bow_tie}), InputError);
  const std::vector<Vec2> outside = {{1.0, 0.0}, {3.0, 0.0}, {1.5, 2.0}};  // u_max is 2.5
  EXPECT_THROW(GetParam().write(file, s, {outside}), InputError);
  const std::vector<Vec2> two_points = {{1.0, 0.0}, {2.0, 0.0}, {2.0, 0.0}, {1.0, 0.0}};
  EXPECT_THROW(GetParam().write(file, s, {two_points}), InputError);
  const std::vector<Vec2> collinear = {{1.0, 0.0}, {1.5, 0.5}, {2.0, 1.0}};
  EXPECT_THROW(GetParam().write(file, s, {collinear}), InputError);
  EXPECT_THROW(GetParam().write(dir / "missing" / "x.step", s, {}), IOError);
  EXPECT_THROW(GetParam().write(dir, s, {}), IOError);  // a folder
  EXPECT_FALSE(fs::exists(file));
  EXPECT_EQ(hidden_files(dir), 0);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Formats, CadRoundTrip,
                         ::testing::Values(Format{"step", ".step", &write_step},
                                           Format{"iges", ".igs", &write_iges}),
                         [](const auto& test) { return std::string(test.param.name); });

TEST(WriteStep, IsAp214WithAKnotForm) {
  const auto dir = testing::scratch_dir("cad-step-text");
  write_step(dir / "s.step", random_surface(6));
  const std::string text = read_text(dir / "s.step");
  EXPECT_NE(text.find("AUTOMOTIVE_DESIGN"), std::string::npos);  // AP214's schema name
  EXPECT_NE(text.find("B_SPLINE_SURFACE_WITH_KNOTS"), std::string::npos);
  EXPECT_NE(text.find(".UNSPECIFIED."), std::string::npos);  // knot spec, not .PIECEWISE_BEZIER.
  fs::remove_all(dir);
}

//! Entity type numbers of an IGES file's directory section (columns 1-8, 'D' in column 73).
std::vector<int> iges_entity_types(const fs::path& path) {
  std::ifstream in(path);
  std::vector<int> types;
  std::string line;
  for (int row = 0; std::getline(in, line);)
    if (line.size() >= 73 && line[72] == 'D' && row++ % 2 == 0)
      types.push_back(std::stoi(line.substr(0, 8)));
  return types;
}

TEST(WriteIges, UntrimmedIsOneEntity128AndTrimmedA144Over128) {
  const auto dir = testing::scratch_dir("cad-iges-text");
  write_iges(dir / "plain.igs", random_surface(7));
  EXPECT_EQ(iges_entity_types(dir / "plain.igs"), std::vector<int>{128});
  write_iges(dir / "trimmed.igs", random_surface(7), {{{1.0, 0.0}, {2.0, 0.0}, {1.5, 2.0}}});
  const auto types = iges_entity_types(dir / "trimmed.igs");
  EXPECT_NE(std::find(types.begin(), types.end(), 144), types.end());
  EXPECT_NE(std::find(types.begin(), types.end(), 128), types.end());
  fs::remove_all(dir);
}

TEST(WriteStep, ReplacesAnExistingFileWhole) {
  const auto dir = testing::scratch_dir("cad-replace");
  { std::ofstream(dir / "s.step") << "old"; }
  write_step(dir / "s.step", random_surface(8));
  const auto back = read_cad_back(dir / "s.step", std::vector<Vec2>{{1.0, 1.0}});
  EXPECT_LT((back.points[0] - evaluate(random_surface(8), 1.0, 1.0)).norm(), 1e-9);
  auto broken = random_surface(8);
  broken.knots_v.pop_back();
  EXPECT_THROW(write_step(dir / "s.step", broken), InputError);
  EXPECT_TRUE(read_cad_back(dir / "s.step", std::vector<Vec2>{}).bspline);  // still the old one
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mercator
