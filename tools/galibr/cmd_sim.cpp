// `galibr sim`: the simulator (the project's truth machine). See tools/galibr/lib/sim_run.hpp.
#include "core/sim/presets.hpp"
#include "tools/galibr/command.hpp"
#include "tools/galibr/lib/sim_run.hpp"

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace {
namespace sim = galibr::sim;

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
       app.add_option("--lidar-pitch", opt->lidar_pitch_deg,
                      "LiDAR mounted tilted nose-down by this many degrees on the body (the camera stays)")
           ->capture_default_str()->check(CLI::Range(-30.0, 30.0));
       app.add_option("--lidar-roll", opt->lidar_roll_deg, "LiDAR mounted rolled right side down by this many degrees")
           ->capture_default_str()->check(CLI::Range(-30.0, 30.0));
       auto cam_offset = std::make_shared<std::vector<double>>();
       app.add_option("--camera-offset", *cam_offset,
                      "another mount: the camera moved by x y z metres in the LiDAR frame (x forward, y left, z up) "
                      "from where the preset draws it")
           ->expected(3);
       app.add_flag("!--no-recording", opt->recording, "skip the Ouster recording");
       // Degraded data (core/sim/degradation.hpp); all off by default.
       auto bump_rot = std::make_shared<std::vector<double>>();
       auto bump_trans = std::make_shared<std::vector<double>>();
       sim::Degradation& d = opt->degradation;
       app.add_option("--drop-rate", d.drop_rate, "degrade: drop each camera frame with this probability")
           ->capture_default_str();
       app.add_option("--drop-every", d.drop_every, "degrade: drop every N-th camera frame (0 = off)")
           ->capture_default_str();
       app.add_option("--blur-exposure", d.exposure_s,
                      "degrade: motion blur, shutter open this long (s) around each frame stamp")
           ->capture_default_str();
       app.add_option("--blur-samples", d.exposure_samples,
                      "sub-instants per blurred frame (0 = from the camera's image motion)")
           ->capture_default_str();
       app.add_option("--bump-time", d.bump_time_s,
                      "degrade: the camera is bumped at this time (s after the first scan; < 0 = off)")
           ->capture_default_str();
       app.add_option("--bump-rotation", *bump_rot, "bump rotation vector in the camera frame, degrees (x y z)")
           ->expected(3);
       app.add_option("--bump-translation", *bump_trans, "bump translation in the camera frame, metres (x y z)")
           ->expected(3);
       app.add_option("--time-offset", d.camera_time_offset_s,
                      "degrade: each image is exposed this long (s) after its written stamp (LiDAR-camera offset)")
           ->capture_default_str();
       app.add_option("--image-noise", d.extra_noise_sigma, "degrade: extra image noise sigma (grey levels)")
           ->capture_default_str();
       app.add_option("--gain", d.gain, "degrade: exposure gain on linear light")->capture_default_str();
       app.add_option("--gain-jitter", d.gain_jitter, "degrade: per-frame gain drawn in [1-J, 1+J]")
           ->capture_default_str();
       return [opt, out, bump_rot, bump_trans, cam_offset] {
         opt->out = *out;
         if (cam_offset->size() == 3) {
           opt->camera_offset_m = galibr::Vec3((*cam_offset)[0], (*cam_offset)[1], (*cam_offset)[2]);
           if (!(opt->camera_offset_m.norm() <= 2.0)) {
             std::cerr << "galibr sim: --camera-offset must be finite and within 2 m\n";
             return 2;
           }
         }
         if (bump_rot->size() == 3)
           opt->degradation.bump_rotation_rad =
               galibr::Vec3((*bump_rot)[0], (*bump_rot)[1], (*bump_rot)[2]) * (3.14159265358979323846 / 180.0);
         if (bump_trans->size() == 3)
           opt->degradation.bump_translation_m = galibr::Vec3((*bump_trans)[0], (*bump_trans)[1], (*bump_trans)[2]);
         if (const std::string why = galibr::sim::validate(opt->degradation); !why.empty()) {
           std::cerr << "galibr sim: bad degradation option: " << why << "\n";
           return 2;
         }
         if (!opt->degradation.bumps() && (!bump_rot->empty() || !bump_trans->empty())) {
           std::cerr << "galibr sim: --bump-rotation/--bump-translation need --bump-time\n";
           return 2;
         }
         return run(*opt);
       };
     }});

}  // namespace
