// galibrd: the onboard daemon. Until the onboard runtime lands it loads and validates its config.
#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"galibrd: onboard LiDAR-camera calibration daemon"};
  std::string config_path;
  app.add_option("--config", config_path, "rig configuration YAML")->required()->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  try {
    YAML::Node config = YAML::LoadFile(config_path);
    std::cout << "galibrd: loaded config " << config_path << " (" << config.size() << " top-level keys)\n";
  } catch (const std::exception& e) {
    std::cerr << "galibrd: error: cannot load config " << config_path << ": " << e.what() << "\n";
    return 2;
  }
  return 0;
}
