// `galibr overlay DATASET --frame K [--result R | --truth T] -o out.png`: LiDAR points of the scan
// nearest in time to camera frame K, projected with the given extrinsic and coloured by depth.
#include "core/geometry/se3.hpp"
#include "drivers/dataset.hpp"
#include "drivers/io/input_error.hpp"
#include "drivers/io/png_encoder.hpp"
#include "drivers/io/result_file.hpp"
#include "drivers/truth.hpp"
#include "tools/galibr/command.hpp"
#include "tools/galibr/lib/overlay_render.hpp"


#include <cstdio>
#include <iostream>
#include <memory>

namespace galibr::tools {
namespace {

struct OverlayArgs {
  std::string dataset, result, truth, out = "overlay.png";
  int frame = 0;
  int camera = -1;
  double rate = 10.0;
  double max_depth = 40.0;
  int radius = 1;
  int max_width = 0;
};

int run_overlay(const OverlayArgs& a) {
  if (a.result.empty() == a.truth.empty()) {
    std::cerr << "galibr overlay: give exactly one of --result or --truth\n";
    return 1;
  }
  drivers::OpenOptions opt;
  opt.camera = a.camera;
  opt.nominal_rate_hz = a.rate;
  auto seq = drivers::open_sequence(a.dataset, opt);
  const auto& info = seq->info();
  if (a.frame < 0 || static_cast<std::size_t>(a.frame) >= info.frame_count)
    throw drivers::InputError(a.dataset, "frame " + std::to_string(a.frame) + " out of range (sequence has " +
                                             std::to_string(info.frame_count) + " frames)");
  Isometry3 T;
  std::string what;
  if (!a.result.empty()) {
    const CalibrationResult r = drivers::read_result_file(a.result);
    T = r.T_camera_lidar;
    what = std::string("result (") + to_string(r.status) + ")";
  } else {
    drivers::TruthOptions topt;
    topt.camera = a.camera;
    T = drivers::load_truth(a.truth, topt).T_camera_lidar;
    what = "ground truth";
  }
  const CameraFrame frame = seq->frame(static_cast<std::size_t>(a.frame));
  const std::size_t si = drivers::nearest_scan(*seq, frame.stamp_ns);
  const LidarScan scan = seq->lidar(si);
  OverlayOptions o;
  o.max_depth_m = a.max_depth;
  o.point_radius_px = a.radius;
  o.max_width_px = a.max_width;
  char cap[256];
  const double dt_ms = static_cast<double>(frame.stamp_ns - (scan.stamp_ns)) * 1e-6;
  std::snprintf(cap, sizeof cap, "%s  frame %d, scan %zu (frame - scan start %+.1f ms), %s", info.camera_name.c_str(),
                a.frame, si, dt_ms, what.c_str());
  o.caption = cap;
  OverlayStats stats;
  const cv::Mat img = render_overlay(frame.image, scan.points, seq->intrinsics(), T, o, &stats);
  drivers::write_png_file(a.out, img, 9);
  std::printf("%s: %zu of %zu points drawn, %dx%d\n", a.out.c_str(), stats.points_drawn, stats.points_in, img.cols,
              img.rows);
  return 0;
}

const bool registered = register_command({"overlay", "Draw LiDAR points over a camera frame with an extrinsic",
  [](CLI::App& app) {
    auto a = std::make_shared<OverlayArgs>();
    app.add_option("dataset", a->dataset, "Dataset folder (KITTI odometry/raw or recording)")->required();
    app.add_option("--frame,-f", a->frame, "Camera frame index");
    app.add_option("--result,-r", a->result, "Result YAML whose T_camera_lidar to use");
    app.add_option("--truth,-t", a->truth, "Ground truth (truth.yaml or KITTI folder) to use");
    app.add_option("-o,--out", a->out, "Output PNG");
    app.add_option("--camera", a->camera, "KITTI camera index (-1 = auto)");
    app.add_option("--rate", a->rate, "Nominal rate (Hz) for KITTI raw drives without timestamps");
    app.add_option("--max-depth", a->max_depth, "Far end of the colour scale (m)");
    app.add_option("--radius", a->radius, "Point radius in pixels (0 = one pixel)");
    app.add_option("--max-width", a->max_width, "Downscale the picture to at most this width (0 = keep)");
    return [a] { return run_overlay(*a); };
  }});

}  // namespace
}  // namespace galibr::tools
