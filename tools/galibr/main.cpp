// `galibr`: the command line of Galibr onboard. Subcommands live in cmd_*.cpp (see command.hpp).
#include "tools/galibr/command.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <exception>
#include <iostream>
#include <map>

int main(int argc, char** argv) {
  // One thread, as galibrd's calibration thread runs the same pipeline: OpenCV's worker pool would
  // otherwise split the image pyramids and LK tracking over every core (same results, but figures
  // quoted "on one core" would not be, and the offline run would not match the daemon's timing).
  cv::setNumThreads(0);
  CLI::App app{"galibr: targetless LiDAR-camera extrinsic calibration via ground-plane initialisation"};
  app.require_subcommand(1);
  auto commands = galibr::tools::registered_commands();
  std::sort(commands.begin(), commands.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<CLI::App*, galibr::tools::CommandRun> runs;
  for (const auto& command : commands) {
    CLI::App* sub = app.add_subcommand(command.name, command.help);
    runs[sub] = command.setup(*sub);
  }
  CLI11_PARSE(app, argc, argv);
  try {
    for (auto& [sub, run] : runs) {
      if (sub->parsed()) return run();
    }
  } catch (const std::exception& e) {
    std::cerr << "galibr: error: " << e.what() << "\n";
    return 2;
  }
  return 1;
}
