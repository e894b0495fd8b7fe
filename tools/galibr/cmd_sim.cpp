// `galibr sim`: the simulator (the project's truth machine). See tools/galibr/lib/sim_run.hpp.
#include "core/sim/presets.hpp"
#include "tools/galibr/command.hpp"
#include "tools/galibr/lib/sim_run.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace {

int run(const galibr::tools::SimOptions& options) {
  const auto summary = galibr::tools::run_sim(options, std::cerr);
  std::printf("sim: %s seed %llu -> %s: %d scans, %d kitti images, %d recording frames in %.1f s\n",
              options.preset.c_str(), static_cast<unsigned long long>(options.seed), options.out.string().c_str(),
              summary.scans, summary.images, summary.frames, summary.seconds);
  return 0;
}

std::string preset_help() {
  std::string names;
  for (const auto& n : galibr::sim::preset_names()) names += (names.empty() ? "" : ", ") + n;
  return "world + rig + motion preset: " + names;
}

const bool registered = galibr::tools::register_command(
    {"sim", "simulate a LiDAR + camera sequence with ground truth (KITTI layout, recording, truth.yaml)",
     [](CLI::App& app) {
       auto opt = std::make_shared<galibr::tools::SimOptions>();
       auto out = std::make_shared<std::string>();
       app.add_option("--preset", opt->preset, preset_help())->capture_default_str();
       app.add_option("--seed", opt->seed, "random seed (world, motion, extrinsic, noise)")->capture_default_str();
       app.add_option("--out", *out, "output folder")->required();
       app.add_option("--frames", opt->frames, "LiDAR scans (0 = preset default)")->capture_default_str();
       app.add_option("--threads", opt->threads, "worker threads (output does not depend on it)")->capture_default_str();
       app.add_flag("!--no-kitti", opt->kitti, "skip the KITTI layout");
       app.add_flag("!--no-recording", opt->recording, "skip the Ouster recording");
       return [opt, out] {
         opt->out = *out;
         return run(*opt);
       };
     }});

}  // namespace
