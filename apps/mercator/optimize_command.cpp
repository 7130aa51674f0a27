// mercator optimize: placeholder until the command lands (thesis 2.3).
#include "cli_common.hpp"
#include "commands.hpp"

namespace mercator::cli {

Command add_optimize_command(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand("optimize", "Optimize a triangulation by edge swaps (thesis 2.3) - not available yet");
  app->allow_extras();
  return {app, [] {
            throw ExitError{kAlgorithmFailed, "`mercator optimize` is not available yet"};
            return kAlgorithmFailed;
          }};
}

}  // namespace mercator::cli
