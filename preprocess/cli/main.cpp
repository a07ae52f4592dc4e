// hoi-preprocess: the offline stage. Licence: AGPL-3.0-or-later as a whole, since it links
// TetGen (see README "Licences"). One file per subcommand (command.h); this one dispatches.
#include <CLI/CLI.hpp>
#include <vector>

#include "preprocess/cli/command.h"

int main(int argc, char** argv) {
  namespace cli = hoi::pre::cli;
  CLI::App app{"hoi-preprocess: object meshes -> .hoimap spatial maps (Kim et al. 2016)"};
  app.require_subcommand(1);
  const std::vector<cli::Command> commands = {
      cli::add_build_map_command(app),  cli::add_query_command(app),
      cli::add_inspect_command(app),    cli::add_template_command(app),
      cli::add_import_command(app),     cli::add_clean_command(app),
      cli::add_correspond_command(app), cli::add_pair_command(app),
      cli::add_distance_command(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  for (const cli::Command& c : commands) {
    if (c.app->parsed()) return c.run();
  }
  return 0;
}
