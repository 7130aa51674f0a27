// mercator triangulate: placeholder until the command lands (thesis 2.2).
#include "cli_common.hpp"
#include "commands.hpp"

namespace mercator::cli {

Command add_triangulate_command(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand("triangulate", "Triangulate a point cloud (thesis 2.2) - not available yet");
  app->allow_extras();
  return {app, [] {
            throw ExitError{kAlgorithmFailed, "`mercator triangulate` is not available yet"};
            return kAlgorithmFailed;
          }};
}

}  // namespace mercator::cli
