// `galibr vo DATASET -o cam_poses.txt`: the camera trajectory of the calibrator's monocular SfM,
// metric-scaled by the LiDAR odometry, one keyframe a line in the KITTI pose format (3x4 row-major
// T_world_camera, world = first keyframe's camera frame). A second file `<out>.stamps.txt` lists
// "frame_index stamp_ns segment scaled" per line, `<out>.sides.txt` the raw SfM and LiDAR poses
// (tools/galibr/lib/trajectory_writer.hpp).
#include "core/pipeline/calibrator.hpp"
#include "drivers/dataset.hpp"
#include "tools/galibr/command.hpp"
#include "tools/galibr/lib/feed_sequence.hpp"
#include "tools/galibr/lib/trajectory_writer.hpp"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

namespace {

int run(const std::string& dataset, const std::string& out, int max_frames) {
  auto seq = galibr::drivers::open_sequence(dataset);
  galibr::CalibratorConfig cfg;
  cfg.stop_after = "gp-init";
  galibr::Calibrator cal(cfg, seq->intrinsics());
  galibr::tools::feed_sequence(*seq, cal, max_frames > 0 ? static_cast<std::size_t>(max_frames) : 0);
  cal.finish();
  const auto traj = cal.camera_trajectory();
  galibr::tools::write_camera_trajectory(traj, out);
  std::fprintf(stderr, "vo: %zu keyframes written to %s\n", traj.size(), out.c_str());
  return traj.empty() ? 1 : 0;
}

const bool registered = galibr::tools::register_command(
    {"vo", "Metric monocular camera trajectory (KITTI pose format) of a recorded sequence", [](CLI::App& app) {
       auto dataset = std::make_shared<std::string>();
       auto out = std::make_shared<std::string>("cam_poses.txt");
       auto max_frames = std::make_shared<int>(0);
       app.add_option("dataset", *dataset, "Sequence folder")->required();
       app.add_option("-o,--output", *out, "Pose file (KITTI format)");
       app.add_option("--max-frames", *max_frames, "Use at most this many camera frames (0 = all)");
       return [=] { return run(*dataset, *out, *max_frames); };
     }});

}  // namespace
