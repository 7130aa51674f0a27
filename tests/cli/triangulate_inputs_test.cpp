// `mercator triangulate` on every input the issue names, through the real binary: a PWN cloud
// (oni.pwn, closed genus 0, normals ignored), a PLY cloud that must give exactly the triangulation
// of the same points read from XYZ, the --layout picture of a disc (and its refusal for a closed
// cloud), and the noisy (Gaussian, sigma = 0.2 x mean spacing) and 10x unevenly dense versions of
// kitten, which must still be closed genus-1 manifolds that use every point once. read_mesh builds
// a manifold SurfaceMesh or refuses the file, so a written mesh that reads back has no non-manifold
// edge.
#include "cli/cli_runner.hpp"

#include <mercator/core/topology.hpp>
#include <mercator/io/mesh_io.hpp>
#include <mercator/io/point_cloud_io.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <random>

namespace mercator::testing {
namespace {

namespace fs = std::filesystem;

// The written mesh: every input point exactly once (no vertex without a face), closed, one
// component, the genus of the surface sampled, and the report agreeing with the file.
void expect_closed_over_every_point(const fs::path& out, const fs::path& report, std::size_t points,
                                    int expected_genus) {
  const SurfaceMesh mesh = read_mesh(out).mesh;
  EXPECT_EQ(mesh.number_of_vertices(), points);
  for (const Vertex v : mesh.vertices()) EXPECT_FALSE(mesh.is_isolated(v));
  EXPECT_TRUE(boundary_loops(mesh).empty());
  EXPECT_EQ(connected_components(mesh), 1);
  EXPECT_EQ(genus(mesh), expected_genus);
  const auto j = nlohmann::json::parse(slurp(report));
  EXPECT_EQ(j["points_used"], points);
  EXPECT_EQ(j["genus"], expected_genus);
  EXPECT_EQ(j["non_manifold_vertices"], 0);
}

// The PWN reader through the binary: oni.pwn (genus 0) is a closed genus-0 manifold over every
// point. Its tetrahedron partition has ~4% long edges, so the advancing-front surface is tried,
// whose facets vary from run to run (CGAL breaks ties by heap address): one of them keeps a false
// handle 2.91 local spacings around, which kFalseHandleRatio must cut in every build.
TEST(CliTriangulateInputs, PwnCloudIsClosedGenusZeroOverEveryPoint) {
  const fs::path dir = scratch_dir("triangulate-pwn");
  const fs::path out = dir / "oni.off", report = dir / "r.json";
  const CliRun r = run_cli({"triangulate", points_path("oni.pwn").string(), "-o", out.string(),
                            "--report", report.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expect_closed_over_every_point(out, report,
                                 read_point_cloud(points_path("oni.pwn")).points.size(), 0);
  fs::remove_all(dir);
}

TEST(CliTriangulateInputs, PlyCloudGivesTheTriangulationOfTheSamePointsAsXyz) {
  const fs::path dir = scratch_dir("triangulate-ply");
  const fs::path ply = dir / "half.ply", from_xyz = dir / "a.off", from_ply = dir / "b.off";
  write_point_cloud(ply, read_point_cloud(points_path("half.xyz")));
  ASSERT_EQ(
      run_cli({"triangulate", points_path("half.xyz").string(), "-o", from_xyz.string()}).exit_code,
      0);
  const CliRun r = run_cli({"triangulate", ply.string(), "-o", from_ply.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(is_disc(read_mesh(from_ply).mesh));
  EXPECT_TRUE(slurp(from_xyz) == slurp(from_ply));  // not printed: 22 kB
  fs::remove_all(dir);
}

TEST(CliTriangulateInputs, LayoutIsAPngOfTheDiscAndRefusedForAClosedCloud) {
  const fs::path dir = scratch_dir("triangulate-layout");
  const fs::path disc = dir / "d.off", closed = dir / "c.off";
  const fs::path disc_png = dir / "d.png", closed_png = dir / "c.png";
  ASSERT_EQ(run_cli({"triangulate", points_path("half.xyz").string(), "-o", disc.string(),
                     "--layout", disc_png.string()})
                .exit_code,
            0);
  const std::string png = slurp(disc_png);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const CliRun r = run_cli({"triangulate", points_path("oni.pwn").string(), "-o", closed.string(),
                            "--layout", closed_png.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("--layout is drawn for the disc topology only"), std::string::npos);
  EXPECT_FALSE(fs::exists(closed_png));
  fs::remove_all(dir);
}

// Brute force, independent of the library's kd-tree (27M pairs for kitten's 5 210 points).
double mean_nearest_spacing(const std::vector<Point3>& p) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    double best = 1e300;
    for (std::size_t k = 0; k < p.size(); ++k)
      if (k != i) best = std::min(best, CGAL::squared_distance(p[i], p[k]));
    sum += std::sqrt(best);
  }
  return sum / static_cast<double>(p.size());
}

TEST(CliTriangulateInputs, NoisyAndUnevenKittensStayClosedManifoldsOverEveryPoint) {
  const fs::path dir = scratch_dir("triangulate-kitten-noise");
  const PointCloud kitten = read_point_cloud(points_path("kitten.xyz"));
  std::mt19937 rng(5);
  PointCloud noisy;
  std::normal_distribution<double> noise(0.0, 0.2 * mean_nearest_spacing(kitten.points));
  for (const Point3& p : kitten.points)
    noisy.points.emplace_back(p.x() + noise(rng), p.y() + noise(rng), p.z() + noise(rng));
  PointCloud uneven;  // 10x uneven density: every point below the median x, every 10th above it
  std::vector<double> xs;
  for (const Point3& p : kitten.points) xs.push_back(p.x());
  std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
  for (std::size_t i = 0; i < kitten.points.size(); ++i)
    if (kitten.points[i].x() < xs[xs.size() / 2] || i % 10 == 0)
      uneven.points.push_back(kitten.points[i]);
  for (const auto& [name, cloud] : {std::pair{"noisy", &noisy}, std::pair{"uneven", &uneven}}) {
    SCOPED_TRACE(name);
    const fs::path in = dir / (std::string(name) + ".xyz");
    const fs::path out = dir / (std::string(name) + ".off"), report = dir / "r.json";
    write_point_cloud(in, *cloud);
    const CliRun r =
        run_cli({"triangulate", in.string(), "-o", out.string(), "--report", report.string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expect_closed_over_every_point(out, report, cloud->points.size(), 1);  // kitten: genus 1
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mercator::testing
