// The subcommands, one file each.
#pragma once

#include "cli_common.hpp"

namespace mercator::cli {

Command add_info_command(CLI::App& parent);

}  // namespace mercator::cli
