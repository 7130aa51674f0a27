// Reading a 1M-face mesh: mercator::read_mesh vs CGAL's read_polygon_mesh on the same file.
// Usage: bench_io [lion-head.off] [out-dir]   (makes lion-head Loop-subdivided 3x if missing)
#include "bench_util.hpp"

#include <mercator/io/mesh_io.hpp>
#include <mercator/remesh/subdivision.hpp>

#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <filesystem>
#include <iostream>

namespace fs = std::filesystem;
using namespace mercator;

int main(int argc, char** argv) {
  const fs::path source =
      argc > 1 ? fs::path(argv[1]) : fs::path("../shared/data/meshes/lion-head.off");
  const fs::path out_dir = argc > 2 ? fs::path(argv[2]) : fs::path("bench-out");
  fs::create_directories(out_dir);
  const fs::path big = out_dir / "lion-head-loop3.off";
  if (!fs::exists(big)) {
    ReadMeshResult r = read_mesh(source);
    const SubdivisionStats s = loop_subdivide(r.mesh, {.levels = 3});
    std::cerr << "made " << big << ": " << s.faces_after << " faces in " << s.seconds << " s\n";
    write_mesh(big, r.mesh);
  }
  constexpr int kRuns = 5;
  const bench::Sample ours = bench::median_of(kRuns, [&] {
    const auto t = std::chrono::steady_clock::now();
    ReadMeshResult r = read_mesh(big);
    return std::pair{bench::seconds_since(t), double(r.mesh.number_of_faces())};
  });
  const bench::Sample cgal = bench::median_of(kRuns, [&] {
    const auto t = std::chrono::steady_clock::now();
    SurfaceMesh mesh;
    if (!CGAL::IO::read_polygon_mesh(big.string(), mesh))
      throw std::runtime_error("CGAL read failed");
    return std::pair{bench::seconds_since(t), double(mesh.number_of_faces())};
  });
  std::cout << "| reader | faces | median s | peak MB |\n|---|---|---|---|\n";
  std::printf("| mercator read_mesh | %.0f | %.3f | %.0f |\n", ours.value, ours.seconds,
              ours.peak_rss_mb);
  std::printf("| CGAL read_polygon_mesh | %.0f | %.3f | %.0f |\n", cgal.value, cgal.seconds,
              cgal.peak_rss_mb);
  std::printf("\nspeed-up %.2fx, %d runs each, %s\n", cgal.seconds / ours.seconds, kRuns,
              bench::machine_description().c_str());
  return 0;
}
