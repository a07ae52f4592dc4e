// `hoi-preprocess inspect`: a map's header and stats as JSON.
#include <iostream>
#include <memory>
#include <string>

#include "core/map/map_file.h"
#include "preprocess/cli/command.h"

namespace hoi::pre::cli {

Command add_inspect_command(CLI::App& app) {
  auto map_path = std::make_shared<std::string>();
  auto* ins = app.add_subcommand("inspect", "Print a map's header and stats as JSON");
  ins->add_option("--map", *map_path, ".hoimap file")->required();
  return {ins, [map_path] {
            auto data = map::read_map_file(*map_path);
            if (!data.ok()) return fail(data.status());
            std::cout << map::map_summary_json(*data) << "\n";
            return 0;
          }};
}

}  // namespace hoi::pre::cli
