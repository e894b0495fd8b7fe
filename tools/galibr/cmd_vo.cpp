// `galibr vo DATASET -o cam_poses.txt`: the camera trajectory of the calibrator's monocular SfM,
// metric-scaled by the LiDAR odometry, one keyframe a line in the KITTI pose format (3x4 row-major
// T_world_camera, world = first keyframe's camera frame). A second file `<out>.stamps.txt` lists
// "frame_index stamp_ns segment scaled" per line, `<out>.sides.txt` the raw SfM and LiDAR poses
// (tools/galibr/lib/trajectory_writer.hpp).
#include "core/pipeline/calibrator.hpp"
#include "drivers/dataset.hpp"
#include "tools/galibr/command.hpp"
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
  const std::size_t ns = seq->info().lidar_count;
  std::size_t nf = seq->info().frame_count;
  if (max_frames > 0) nf = std::min<std::size_t>(nf, static_cast<std::size_t>(max_frames));
  std::size_t si = 0, fi = 0;
  while (si < ns || fi < nf) {
    const bool take_scan = si < ns && (fi >= nf || seq->lidar_stamp_ns(si) <= seq->frame_stamp_ns(fi));
    if (take_scan) {
      if (fi >= nf) break;
      cal.add_scan(seq->lidar(si++));
    } else {
      cal.add_frame(seq->frame(fi++));
    }
    cal.step();
  }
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
