// mercator remesh: placeholder until the command lands (thesis 3).
#include "cli_common.hpp"
#include "commands.hpp"

namespace mercator::cli {

Command add_remesh_command(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand("remesh", "Remesh with subdivision connectivity or a regular quad grid (thesis ch. 3) - not available yet");
  app->allow_extras();
  return {app, [] {
            throw ExitError{kAlgorithmFailed, "`mercator remesh` is not available yet"};
            return kAlgorithmFailed;
          }};
}

}  // namespace mercator::cli
