// mercator fit: placeholder until the command lands (thesis 4).
#include "cli_common.hpp"
#include "commands.hpp"

namespace mercator::cli {

Command add_fit_command(CLI::App& parent) {
  CLI::App* app = parent.add_subcommand("fit", "Fit a bicubic B-spline surface (thesis ch. 4) - not available yet");
  app->allow_extras();
  return {app, [] {
            throw ExitError{kAlgorithmFailed, "`mercator fit` is not available yet"};
            return kAlgorithmFailed;
          }};
}

}  // namespace mercator::cli
