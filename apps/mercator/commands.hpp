// The subcommands, one file each.
#pragma once

#include "cli_common.hpp"

namespace mercator::cli {

Command add_info_command(CLI::App& parent);
Command add_param_command(CLI::App& parent);
Command add_metrics_command(CLI::App& parent);
Command add_subdivide_command(CLI::App& parent);
Command add_atlas_command(CLI::App& parent);
Command add_triangulate_command(CLI::App& parent);  // thesis 2.2
Command add_optimize_command(CLI::App& parent);     // thesis 2.3
Command add_remesh_command(CLI::App& parent);       // thesis ch. 3
Command add_fit_command(CLI::App& parent);          // thesis ch. 4
Command add_unwrap_command(CLI::App& parent);       // texture atlases (issue 22)

}  // namespace mercator::cli
