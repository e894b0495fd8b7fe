#pragma once
// Subcommand registry for the `galibr` command line. Each tools/galibr/cmd_<name>.cpp defines one
// subcommand and registers it with a file-scope
//   static const bool registered = galibr::tools::register_command({"name", "help", setup});
// `setup` adds options to the CLI11 subcommand and returns the function that runs it (exit code).
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace galibr::tools {

using CommandRun = std::function<int()>;

struct Command {
  std::string name;
  std::string help;
  std::function<CommandRun(CLI::App&)> setup;
};

bool register_command(Command command);
const std::vector<Command>& registered_commands();

}  // namespace galibr::tools
