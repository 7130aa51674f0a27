// The subcommands, one file each.
#pragma once

#include "cli_common.hpp"

namespace mercator::cli {

Command add_info_command(CLI::App& parent);
Command add_param_command(CLI::App& parent);
Command add_metrics_command(CLI::App& parent);
Command add_subdivide_command(CLI::App& parent);
Command add_atlas_command(CLI::App& parent);

}  // namespace mercator::cli
