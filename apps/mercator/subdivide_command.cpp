// mercator subdivide MESH -o OUT --levels N: Loop subdivision (large test and benchmark meshes).
#include "cli_common.hpp"
#include "commands.hpp"
#include "outputs.hpp"

#include <mercator/error.hpp>
#include <mercator/remesh/subdivision.hpp>

#include <cstdio>
#include <memory>

namespace mercator::cli {
namespace {

struct SubdivideArgs {
  std::string mesh;
  std::string output;
  int levels = 1;
};

int run_subdivide(const SubdivideArgs& a) {
  check_output_extension(a.output, {".off", ".obj", ".ply", ".stl"}, "output mesh");
  ReadMeshResult read = load_mesh(a.mesh);
  const SubdivisionStats s = loop_subdivide(read.mesh, {.levels = a.levels});
  try {
    write_mesh(a.output, read.mesh);
  } catch (const IOError& e) {
    throw ExitError{kIOFailure, e.what()};
  }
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
  return {app, [a] { return run_subdivide(*a); }};
}

}  // namespace mercator::cli
