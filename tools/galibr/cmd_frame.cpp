// `galibr frame DIR [--starts N --perturb-m M --perturb-deg D] [--levels] [--overlay out.png]`: the edge
// refinement on ONE LiDAR + camera frame of another rig (PJLab OpenCalib sample layouts, see
// drivers/opencalib), started from N displaced copies of the authors' reference extrinsic. A single
// frame has no motion, so GP-init cannot run and the refiner's halves gate has no halves: this
// measures the refinement's basin on real images and clouds of a sensor pair it was never tuned on,
// and whether its gates say so when one frame is not enough. The reference is the authors' (not an
// independent truth); the refiner never reads it (tools/galibr/lib/single_frame).
#include "drivers/io/png_encoder.hpp"
#include "tools/galibr/command.hpp"
#include "tools/galibr/lib/overlay_render.hpp"
#include "tools/galibr/lib/single_frame.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

namespace galibr::tools {
namespace {

struct FrameArgs {
  std::string dir, overlay;
  int max_width = 1280;
  SingleFrameOptions options;
};

void print_error(const char* label, const geometry::ExtrinsicError& e) {
  std::printf("%s %7.2f %7.2f %7.2f cm %6.3f %6.3f %6.3f deg", label, 100 * e.translation.x(), 100 * e.translation.y(),
              100 * e.translation.z(), geometry::rad2deg(e.rpy.x()), geometry::rad2deg(e.rpy.y()),
              geometry::rad2deg(e.rpy.z()));
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int run_frame(const FrameArgs& a) {
  const drivers::OpenCalibFrame f = drivers::read_opencalib_frame(a.dir);
  std::printf("frame %s (%s layout): image %dx%d, fx %.1f, %zu distortion terms; cloud %zu points (%s, fields",
              a.dir.c_str(), f.layout.c_str(), f.image.cols, f.image.rows, f.intrinsics.fx, f.intrinsics.distortion.size(),
              f.cloud.points.size(), f.cloud.data_format.c_str());
  for (const auto& n : f.cloud.fields) std::printf(" %s", n.c_str());
  std::printf(")\n");
  const SingleFrameOptions& o = a.options;
  const SingleFrameReport rep = refine_single_frame(f, o);
  std::printf("LiDAR: %d rings, line spacing %.3f deg, ground plane %s (height %.3f m), %zu non-ground and %zu ground "
              "points kept, %d object clusters\n",
              rep.rings, geometry::rad2deg(rep.line_spacing_rad), rep.ground_plane_found ? "found" : "not found",
              rep.ground_height_m, rep.non_ground_points, rep.ground_points, rep.clusters);
  std::printf("starts: %.1f cm and %.2f deg in random directions off the reference (seed %u); errors in camera axes, "
              "estimate minus reference\n",
              100 * o.perturb_m, o.perturb_deg, o.seed);
  std::vector<double> abs_start[6], abs_refined[6];
  int within = 0, converged = 0;
  for (std::size_t i = 0; i < rep.starts.size(); ++i) {
    const SingleFrameStart& s = rep.starts[i];
    std::printf("%2zu ", i + 1);
    print_error("start", s.start_error);
    print_error("  -> refined", s.refined_error);
    std::printf("  %d matches, %.2f px RMS; %s (%s)\n     %s\n", s.result.figures.inliers, s.result.figures.residual_px,
                to_string(s.result.status), to_string(s.result.reason_code), s.result.reason.c_str());
    for (std::size_t l = 0; a.options.levels && l < s.result.level_stats.size(); ++l) {
      const refine::LevelStats& ls = s.result.level_stats[l];
      std::printf("     level %2.0f px: %5d edge points, %5d matches, %5.2f px RMS, %2d iterations", ls.radius_px,
                  ls.edge_points, ls.matches, ls.rms_px, ls.iterations);
      if (l < s.level_errors.size()) print_error(";", s.level_errors[l]);
      std::printf("\n");
    }
    for (int k = 0; k < 3; ++k) {
      abs_start[k].push_back(100 * std::abs(s.start_error.translation(k)));
      abs_refined[k].push_back(100 * std::abs(s.refined_error.translation(k)));
      abs_start[3 + k].push_back(geometry::rad2deg(std::abs(s.start_error.rpy(k))));
      abs_refined[3 + k].push_back(geometry::rad2deg(std::abs(s.refined_error.rpy(k))));
    }
    if (s.refined_error.translation.cwiseAbs().maxCoeff() <= 0.02 &&
        s.refined_error.rpy.cwiseAbs().maxCoeff() <= geometry::deg2rad(0.3))
      ++within;
    if (s.result.status == CalibrationStatus::kConverged) ++converged;
  }
  std::printf("median |error| (x y z cm, roll pitch yaw deg): start");
  for (int k = 0; k < 6; ++k) std::printf(k < 3 ? " %.2f" : " %.3f", median(abs_start[k]));
  std::printf("; refined");
  for (int k = 0; k < 6; ++k) std::printf(k < 3 ? " %.2f" : " %.3f", median(abs_refined[k]));
  std::printf("\n%d of %zu refined within 2 cm / 0.3 deg of the reference on every axis; %d passed the refiner's gates\n",
              within, rep.starts.size(), converged);
  std::printf("(one frame: the halves gate is off; the reference is the authors', not ground truth)\n");

  if (!a.overlay.empty() && !rep.starts.empty()) {
    OverlayOptions ov;
    ov.max_width_px = a.max_width;
    ov.point_radius_px = 2;
    ov.caption = "start 1 (the reference displaced)";
    const cv::Mat top = render_overlay(f.image, rep.scan.points, f.intrinsics, rep.starts[0].T_start, ov);
    ov.caption = std::string("refined from start 1 (") + to_string(rep.starts[0].result.status) + ")";
    const cv::Mat mid = render_overlay(f.image, rep.scan.points, f.intrinsics, rep.starts[0].result.T_camera_lidar, ov);
    ov.caption = "the authors' reference";
    const cv::Mat bottom = render_overlay(f.image, rep.scan.points, f.intrinsics, f.T_camera_lidar_reference, ov);
    cv::Mat out;
    cv::vconcat(std::vector<cv::Mat>{top, mid, bottom}, out);
    drivers::write_png_file(a.overlay, out);
    std::printf("overlay: %s\n", a.overlay.c_str());
  }
  return 0;
}

const bool registered = register_command(
    {"frame", "edge refinement on one LiDAR+camera frame of another rig (OpenCalib layout), from displaced starts",
     [](CLI::App& app) {
       auto a = std::make_shared<FrameArgs>();
       app.add_option("dir", a->dir, "folder with the frame (OpenCalib json layout or calib.txt layout)")->required();
       app.add_option("--starts", a->options.starts, "number of displaced starts")->check(CLI::Range(1, 1000));
       app.add_option("--perturb-m", a->options.perturb_m, "translation of each start off the reference (m)")
           ->check(CLI::Range(0.0, 1.0));
       app.add_option("--perturb-deg", a->options.perturb_deg, "rotation of each start off the reference (deg)")
           ->check(CLI::Range(0.0, 20.0));
       app.add_option("--seed", a->options.seed, "random directions of the starts");
       app.add_flag("--levels", a->options.levels, "per coarse-to-fine level: radius, edge points, matches, RMS, error");
       app.add_option("--overlay", a->overlay, "PNG: the cloud at start 1, refined from it, and at the reference");
       app.add_option("--max-width", a->max_width, "overlay panels at most this wide (px)")->check(CLI::Range(160, 8192));
       return [a] { return run_frame(*a); };
     }});

}  // namespace
}  // namespace galibr::tools
