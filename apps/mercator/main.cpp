// mercator: command-line entry point. Dispatches to the subcommands (one file each).
#include "../program/allocator_tuning.hpp"
#include "cli_common.hpp"
#include "commands.hpp"

#include <iostream>

namespace {

constexpr const char* kDescription =
    "mercator " MERCATOR_VERSION
    " - parameterize triangle meshes (K. Hormann, Theory and Applications of Parameterizing "
    "Triangulations)";

}  // namespace

int main(int argc, char** argv) {
  using namespace mercator::cli;
  mercator::program::keep_freed_memory_for_reuse();
  CLI::App app{kDescription, "mercator"};
  app.set_version_flag("--version", std::string("mercator ") + MERCATOR_VERSION);
  app.require_subcommand(0, 1);
  app.footer(
      "Run `mercator help SUBCOMMAND` for the options of one subcommand. Exit codes: "
      "0 success, 1 the algorithm failed, 2 bad usage or input, 3 I/O error.");

  std::vector<Command> commands = {add_info_command(app),     add_param_command(app),
                                   add_metrics_command(app),  add_subdivide_command(app),
                                   add_atlas_command(app),    add_triangulate_command(app),
                                   add_optimize_command(app), add_remesh_command(app),
                                   add_fit_command(app),      add_unwrap_command(app)};

  std::string help_topic;
  CLI::App* help = app.add_subcommand("help", "Show the help of a subcommand");
  help->add_option("SUBCOMMAND", help_topic, "subcommand name");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "mercator: error: " << e.what() << "; see `mercator --help`\n";
    return kBadInput;
  }

  if (*help) {
    if (help_topic.empty()) {
      std::cout << app.help();
      return kSuccess;
    }
    for (const Command& c : commands) {
      if (c.app->get_name() == help_topic) {
        std::cout << c.app->help();
        return kSuccess;
      }
    }
    std::cerr << "mercator: error: unknown subcommand '" << help_topic
              << "'; see `mercator --help`\n";
    return kBadInput;
  }
  for (const Command& c : commands)
    if (*c.app) return run_guarded(c.run);

  std::cerr << app.help();
  std::cerr << "mercator: error: no subcommand given\n";
  return kBadInput;
}
