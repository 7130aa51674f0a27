// mercator subdivide MESH -o OUT --levels N: Loop subdivision (large test and benchmark meshes).
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/error.hpp>
#include <mercator/remesh/subdivision.hpp>

#include <cmath>
#include <cstdio>
#include <memory>

namespace mercator::cli {
namespace {

struct SubdivideArgs {
  std::string mesh;
  std::string output;
  int levels = 1;
  bool force = false;
};

// Measured (hand.off, 2390 faces, levels 4 and 5: 107 MB and 334 MB peak resident for 0.61M and
// 2.45M faces; 52 and 54 bytes per face in OFF and PLY ascii), with a margin.
constexpr double kBytesPerFaceInMemory = 150.0;
constexpr double kBytesPerFaceInFile = 60.0;      // OFF / OBJ / PLY ascii
constexpr double kBytesPerFaceInStlFile = 250.0;  // ascii STL: a facet of five lines per face
constexpr double kLargeFile = 1e9;                // say the size before writing more than this

std::string gigabytes(double bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f GB", bytes / 1e9);
  return text;
}

//! Refuses (exit 2, with the estimate) an output that does not fit into half the memory or the
//! free space of the output folder, unless --force.
void check_size(const SubdivideArgs& a, std::size_t faces) {
  const double out_faces = static_cast<double>(faces) * std::pow(4.0, a.levels);
  const double memory = out_faces * kBytesPerFaceInMemory;
  const double file = out_faces * (lower_extension(a.output) == ".stl" ? kBytesPerFaceInStlFile
                                                                       : kBytesPerFaceInFile);
  const double physical = physical_memory_bytes();
  std::error_code ec;
  const std::filesystem::path folder = std::filesystem::path(a.output).parent_path();
  const auto space = std::filesystem::space(folder.empty() ? "." : folder, ec);
  const double free_disk = ec ? 1e300 : static_cast<double>(space.available);
  std::string what;
  if (memory > 0.5 * physical)
    what =
        "about " + gigabytes(memory) + " of memory (this machine has " + gigabytes(physical) + ")";
  else if (file > free_disk)
    what = "a file of about " + gigabytes(file) + " (the folder has " + gigabytes(free_disk) +
           " free)";
  if (what.empty() || a.force) {
    if (file > kLargeFile || memory > kLargeFile)
      warn("--levels " + std::to_string(a.levels) + ": about " + gigabytes(memory) +
           " of memory and a file of about " + gigabytes(file));
    return;
  }
  char count[32];
  std::snprintf(count, sizeof count, "%.3g", out_faces);
  throw ExitError{kBadInput, "--levels " + std::to_string(a.levels) + " makes " + count +
                                 " faces from " + std::to_string(faces) + ": " + what +
                                 "; use fewer --levels, or --force to run anyway"};
}

int run_subdivide(const SubdivideArgs& a) {
  OutputSet files;
  files.add_input(a.mesh, "MESH");
  files.add(a.output, "-o", {".off", ".obj", ".ply", ".stl"}, "output mesh");
  if (a.levels < 0 || a.levels > 8)
    throw ExitError{kBadInput,
                    "--levels " + std::to_string(a.levels) + " is out of range; use 0 .. 8"};
  ReadMeshResult read = load_mesh(a.mesh);
  check_size(a, read.mesh.number_of_faces());
  SubdivisionStats s;
  try {
    s = loop_subdivide(read.mesh, {.levels = a.levels});
  } catch (const InputError& e) {
    throw ExitError{kBadInput, a.mesh + ": " + e.what()};
  }
  files.commit([&] { write_mesh(a.output, read.mesh); });
  std::printf("%s: %zu vertices, %zu faces (from %zu, %zu) in %.2f s\n", a.output.c_str(),
              s.vertices_after, s.faces_after, s.vertices_before, s.faces_before, s.seconds);
  return kSuccess;
}

}  // namespace

Command add_subdivide_command(CLI::App& parent) {
  auto a = std::make_shared<SubdivideArgs>();
  CLI::App* app = parent.add_subcommand("subdivide", "Loop subdivision: 4^N times the faces");
  app->add_option("MESH", a->mesh, "triangle mesh")->required();
  app->add_option("-o,--output", a->output, "refined mesh (.off .obj .ply .stl)")->required();
  app->add_option("--levels", a->levels, "number of 1-to-4 refinements (0..8)")
      ->capture_default_str();
  app->add_flag("--force", a->force,
                "run even when the estimated memory or file size does not fit (refused without)");
  return {app, [a] { return run_subdivide(*a); }};
}

}  // namespace mercator::cli
