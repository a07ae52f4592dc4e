#pragma once
/// \file
/// One subcommand of `hoi-preprocess`: each `add_*_command` registers its options on the
/// parent CLI11 app and returns the command with the function that runs it once parsing is
/// done. main.cpp runs the one that was parsed and exits with its code.
///
/// Exit codes shared by every subcommand: 0 success; 2 invalid argument or a file not found
/// (fail()); 1 any other failure. `pair` adds 3 (see pair_command.cpp).

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "core/common/status.h"

namespace hoi::pre::cli {

struct Command {
  CLI::App* app = nullptr;   ///< the subcommand; app->parsed() says whether it was chosen
  std::function<int()> run;  ///< runs it; returns the process exit code
};

/// Prints "hoi-preprocess: <status>" on stderr; returns 2 for kInvalidArgument and kNotFound,
/// else 1.
int fail(const Status& status);

/// The exit code fail() would return for `status`, without printing.
int exit_code_of(const Status& status);

/// Writes `text` to `path` (created or truncated).
Status write_text(const std::string& path, const std::string& text);

// In the order `hoi-preprocess --help` lists them.
Command add_build_map_command(CLI::App& app);
Command add_query_command(CLI::App& app);
Command add_inspect_command(CLI::App& app);
Command add_template_command(CLI::App& app);
Command add_import_command(CLI::App& app);
Command add_clean_command(CLI::App& app);
Command add_correspond_command(CLI::App& app);
Command add_pair_command(CLI::App& app);
Command add_distance_command(CLI::App& app);

}  // namespace hoi::pre::cli
