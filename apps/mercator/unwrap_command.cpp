// mercator unwrap MESH -o OUT.obj: texture atlas that keeps the mesh (issue 22). Placeholder until
// the unwrapper lands: it refuses with exit 2 and writes nothing.
#include "cli_common.hpp"
#include "commands.hpp"

#include <memory>

namespace mercator::cli {

Command add_unwrap_command(CLI::App& parent) {
  auto mesh = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  CLI::App* app = parent.add_subcommand(
      "unwrap", "Texture atlas of any mesh that keeps its vertices and faces (not yet available)");
  app->add_option("MESH", *mesh, "triangle mesh")->required();
  app->add_option("-o,--output", *output, "OBJ with per-corner UVs")->required();
  return {app, []() -> int {
            throw ExitError{kBadInput, "unwrap is not available yet; use `mercator atlas`"};
          }};
}

}  // namespace mercator::cli
