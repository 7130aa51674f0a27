// The CAD export module through the real binary: `fit -o .step / .igs` loads libmercator_cad.so
// and writes files that OpenCASCADE's readers give back as the surface of the same fit written
// as JSON; no other command maps OpenCASCADE or the module (checked with the dynamic loader's own
// trace, LD_DEBUG=files); a binary without the module beside it exits 2 before any work.
#include "cli/cli_runner.hpp"
#include "cli/surface_json.hpp"

#include "spline/detail/cad_export_readback.hpp"

#include <mercator/spline/bspline.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <system_error>
#include <vector>

namespace mercator::testing {
namespace {

namespace fs = std::filesystem;

//! The 8 x 8 least-squares fit of nefertiti (a disc of 299 vertices) written to out.
std::vector<std::string> fit_nefertiti(const fs::path& out, bool trim = false) {
  std::vector<std::string> args = {
      "fit", mesh_path("nefertiti.off").string(), "-o", out.string(), "--grid", "8x8", "--norm",
      "l2"};
  if (trim) args.push_back("--trim");
  return args;
}

//! Runs `binary args...` from the source folder; with `mapped`, the dynamic loader traces every
//! shared object it maps (at start-up and by dlopen) to stderr and their file names go there.
CliRun run_binary(const fs::path& binary, const std::vector<std::string>& args,
                  std::set<std::string>* mapped = nullptr) {
  std::vector<std::string> words = {"env"};
  if (mapped) words.push_back("LD_DEBUG=files");
  words.push_back(binary.string());
  words.insert(words.end(), args.begin(), args.end());
  const CliRun run = run_command(words);
  for (const std::string& line : run.err_lines()) {
    const std::size_t at = line.find("file=");
    if (mapped == nullptr || at == std::string::npos) continue;
    const std::size_t end = line.find(" [", at);
    mapped->insert(fs::path(line.substr(at + 5, end - at - 5)).filename().string());
  }
  return run;
}

bool maps_prefix(const std::set<std::string>& mapped, const std::string& prefix) {
  return std::any_of(mapped.begin(), mapped.end(),
                     [&](const std::string& name) { return name.starts_with(prefix); });
}

std::vector<std::string> occt_or_module(const std::set<std::string>& mapped) {
  std::vector<std::string> found;
  for (const std::string& name : mapped)
    if (name.starts_with("libTK") || name.starts_with("libmercator_cad")) found.push_back(name);
  return found;
}

TEST(CliCadModule, StepAndIgesReadBackAsTheFittedSurface) {
  const fs::path dir = scratch_dir("cad-module-roundtrip");
  ASSERT_EQ(run_cli(fit_nefertiti(dir / "s.json")).exit_code, 0);
  const BSplineSurface s = surface_from_json(nlohmann::json::parse(slurp(dir / "s.json")));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(s.u_min(), s.u_max()), v(s.v_min(), s.v_max());
  std::vector<Vec2> uv;
  for (int k = 0; k < 100; ++k) uv.emplace_back(u(rng), v(rng));
  for (const char* name : {"s.step", "s.igs"}) {
    const CliRun r = run_cli(fit_nefertiti(dir / name));
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    const auto back = spline_detail::read_cad_back(dir / name, uv);
    EXPECT_EQ(back.faces, 1) << name;
    EXPECT_TRUE(back.valid) << name;
    ASSERT_TRUE(back.bspline) << name;
    EXPECT_EQ(back.poles_u, s.size_u) << name;
    EXPECT_EQ(back.poles_v, s.size_v) << name;
    for (std::size_t k = 0; k < uv.size(); ++k)
      EXPECT_LT((back.points[k] - evaluate(s, uv[k].x(), uv[k].y())).norm(), 1e-9) << name << k;
  }
  const CliRun trimmed = run_cli(fit_nefertiti(dir / "t.step", true));
  ASSERT_EQ(trimmed.exit_code, 0) << trimmed.err;
  const auto back = spline_detail::read_cad_back(dir / "t.step", uv);
  EXPECT_EQ(back.faces, 1);
  EXPECT_TRUE(back.valid);
  int inside = 0;
  for (int in : back.inside) inside += in;
  EXPECT_GT(inside, 0);  // the trimmed face holds part of the domain, not all of it
  EXPECT_LT(inside, static_cast<int>(uv.size()));
  fs::remove_all(dir);
}

TEST(CliCadModule, OnlyCadOutputsMapOpenCascade) {
  const fs::path dir = scratch_dir("cad-module-maps");
  const std::string nefertiti = mesh_path("nefertiti.off").string();
  const std::vector<std::vector<std::string>> commands = {
      {"--version"},
      {"triangulate", nefertiti, "-o", (dir / "t.ply").string()},
      {"unwrap", nefertiti, "-o", (dir / "u.obj").string()},
      fit_nefertiti(dir / "s.json")};
  for (const auto& args : commands) {
    std::set<std::string> mapped;
    const CliRun r = run_binary(cli_path(), args, &mapped);
    EXPECT_EQ(r.exit_code, 0) << args[0];
    EXPECT_TRUE(maps_prefix(mapped, "libtbb.so")) << args[0] << ": the trace read nothing";
    EXPECT_EQ(occt_or_module(mapped), std::vector<std::string>{}) << args[0];
  }
  std::set<std::string> mapped;  // and a STEP output does load them
  EXPECT_EQ(run_binary(cli_path(), fit_nefertiti(dir / "s.step"), &mapped).exit_code, 0);
  EXPECT_TRUE(mapped.contains("libmercator_cad.so"));
  EXPECT_TRUE(maps_prefix(mapped, "libTKSTEP.so"));
  fs::remove_all(dir);
}

TEST(CliCadModule, WithoutTheModuleCadOutputsExitTwoAndWriteNothing) {
  const fs::path dir = scratch_dir("cad-module-missing");
  fs::create_directories(dir / "bin");
  const fs::path binary = dir / "bin" / "mercator";  // no ../lib/mercator beside it
  std::error_code linked;
  fs::create_hard_link(cli_path(), binary, linked);
  if (linked) fs::copy_file(cli_path(), binary);
  for (const char* name : {"s.step", "s.igs"}) {
    const CliRun r = run_binary(binary, fit_nefertiti(dir / name));
    EXPECT_EQ(r.exit_code, 2) << name;
    ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
    EXPECT_NE(r.err.find("libmercator_cad.so"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("cmake --install"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / name));
  }
  EXPECT_EQ(run_binary(binary, fit_nefertiti(dir / "s.json")).exit_code,
            0);  // needs no module
  EXPECT_TRUE(fs::exists(dir / "s.json"));
  // a file where the module should be that is no shared library: refused the same way
  fs::create_directories(dir / "lib" / "mercator");
  std::ofstream(dir / "lib" / "mercator" / "libmercator_cad.so") << "not a shared library\n";
  const CliRun r = run_binary(binary, fit_nefertiti(dir / "t.step"));
  EXPECT_EQ(r.exit_code, 2);
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find("cannot be loaded"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "t.step"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mercator::testing
