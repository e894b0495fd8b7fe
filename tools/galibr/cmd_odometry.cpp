// `galibr odometry DATASET -o poses.txt`: LiDAR-only IESKF odometry over a recorded sequence.
// Writes one KITTI pose line per scan (T_first_lidar, 3x4 row-major, the pose at the sweep middle),
// progress on stderr; --truth / --reference print the drift against simulator truth or a reference
// trajectory (e.g. KISS-ICP's), and the per-scan time.
#include "core/geometry/se3.hpp"
#include "core/lidar/ieskf_odometry.hpp"
#include "drivers/dataset.hpp"
#include "drivers/truth.hpp"
#include "tools/galibr/command.hpp"
#include "tools/galibr/lib/plane_support_options.hpp"
#include "tools/galibr/lib/lidar_eval.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <vector>

namespace galibr::tools {
namespace {

struct OdometryArgs {
  std::string dataset;
  std::string output;
  std::string truth;
  std::string reference;
  std::string twist_output;
  int max_scans = -1;
  double voxel = 0;
  double source_voxel_factor = lidar::OdometryConfig{}.source_voxel_factor;
  double reassociate_shift = lidar::OdometryConfig{}.reassociate_shift;
  int max_associations = lidar::OdometryConfig{}.max_associations;
  PlaneSupportOptions plane_support;
  std::vector<double> segment_lengths{2.0, 4.0, 8.0};
  double rate = 10.0;
  bool quiet = false;
  bool no_deskew = false;
};

int run_odometry(const OdometryArgs& a) {
  drivers::OpenOptions opt;
  opt.nominal_rate_hz = a.rate;
  opt.quiet = a.quiet;
  auto seq = drivers::open_sequence(a.dataset, opt);
  std::size_t n = seq->info().lidar_count;
  if (a.max_scans >= 0) n = std::min(n, static_cast<std::size_t>(a.max_scans));
  lidar::OdometryConfig cfg;
  cfg.voxel_size = a.voxel;
  cfg.source_voxel_factor = a.source_voxel_factor;
  cfg.reassociate_shift = a.reassociate_shift;
  cfg.max_associations = a.max_associations;
  a.plane_support.apply(cfg);
  cfg.deskew = !a.no_deskew;
  lidar::IeskfOdometry odo(cfg);
  std::vector<Isometry3> poses;
  std::ofstream twist;
  if (!a.twist_output.empty()) {
    twist.open(a.twist_output);
    if (!twist) throw std::runtime_error("cannot write " + a.twist_output);
    twist << "# scan stamp_ns wx wy wz (rad/s, LiDAR frame) vx vy vz (m/s, world) ax ay az (rad/s^2, the sweep's angular acceleration, --deskew-within-sweep)\n";
  }
  std::vector<double> ms;
  int degenerate = 0;
  double iterations = 0, associations = 0, searches = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const LidarScan scan = seq->lidar(i);
    const auto t0 = std::chrono::steady_clock::now();
    const auto& r = odo.process(scan);
    const auto t1 = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    poses.push_back(r.T_world_lidar);
    if (twist.is_open()) {
      char line[320];
      std::snprintf(line, sizeof line, "%zu %lld %.6f %.6f %.6f %.6f %.6f %.6f %.5f %.5f %.5f\n", i,
                    static_cast<long long>(r.stamp_ns), r.angular_velocity.x(), r.angular_velocity.y(),
                    r.angular_velocity.z(), r.velocity_world.x(), r.velocity_world.y(), r.velocity_world.z(),
                    r.angular_acceleration.x(), r.angular_acceleration.y(), r.angular_acceleration.z());
      twist << line;
    }
    degenerate += r.degenerate;
    iterations += r.iterations;
    associations += r.associations;
    searches += r.searches;
    if (!a.quiet && (i % 10 == 0 || i + 1 == n))
      std::fprintf(stderr, "odometry: scan %zu/%zu  %.1f ms  p = [%.3f %.3f %.3f]  matched %d  %s\n", i + 1, n,
                   ms.back(), r.T_world_lidar.translation().x(), r.T_world_lidar.translation().y(),
                   r.T_world_lidar.translation().z(), r.matched_points, r.degenerate ? "DEGENERATE" : "");
  }
  if (!a.output.empty()) {
    std::ofstream out(a.output);
    if (!out) throw std::runtime_error("cannot write " + a.output);
    out << drivers::format_kitti_poses(poses);
  }
  std::printf("scans: %zu, voxel %.3f m, median %.2f ms/scan, degenerate scans %d, per scan %.2f iterations, "
              "%.2f associations, %.0f neighbour searches\n",
              n, odo.last().voxel_size, median(ms), degenerate, n > 0 ? iterations / static_cast<double>(n) : 0.0,
              n > 0 ? associations / static_cast<double>(n) : 0.0, n > 0 ? searches / static_cast<double>(n) : 0.0);
  if (!poses.empty()) {
    const Vec3 p = poses.back().translation();
    std::printf("endpoint: [%.4f %.4f %.4f] m, %.3f m from the start\n", p.x(), p.y(), p.z(), p.norm());
  }
  const auto report = [&](const char* what, std::vector<Isometry3> ref) {
    if (ref.size() > poses.size()) ref.resize(poses.size());
    const DriftFigures f = drift_figures(poses, ref);
    std::printf("%s: path %.3f m, endpoint error %.4f m = %.3f %% of the path, rotation %.4f deg = %.5f deg/m, "
                "segment error %.3f %%\n",
                what, f.path_length_m, f.endpoint_error_m, f.endpoint_error_percent, f.rotation_error_deg,
                f.rotation_deg_per_m, f.rpe_percent);
    // KITTI-style segment errors (lidar_eval.hpp): judge drift apart from the gait phase of the last scan.
    const std::vector<SegmentErrors> segs = segment_errors(poses, ref, a.segment_lengths);
    std::printf("%s, segments (KITTI-style, every start scan):", what);
    for (std::size_t l = 0; l < segs.size(); ++l) {
      const SegmentErrors& s = segs[l];
      if (l + 1 < segs.size())
        std::printf(" %g m: %d, %.3f %%, %.5f deg/m;", s.length_m, s.count, s.translation_percent,
                    s.rotation_deg_per_m);
      else
        std::printf(" all: %d, %.3f %%, %.5f deg/m\n", s.count, s.translation_percent, s.rotation_deg_per_m);
    }
  };
  if (!a.truth.empty()) {
    const drivers::Truth t = drivers::load_truth(a.truth);
    // The odometry's poses refer to the sweep middle: judge them there when the truth has it.
    if (!t.lidar_poses_mid.empty()) {
      report("vs truth", t.lidar_poses_mid);
    } else {
      if (t.lidar_poses.empty()) throw std::runtime_error(a.truth + ": no lidar_poses");
      report("vs truth (scan starts; no lidar_poses_mid)", t.lidar_poses);
    }
  }
  if (!a.reference.empty()) report("vs reference", drivers::read_kitti_poses(a.reference));
  return 0;
}

static const bool registered = register_command({
    "odometry", "LiDAR-only IESKF odometry; writes KITTI poses (T_first_lidar per scan)",
    [](CLI::App& app) {
      auto a = std::make_shared<OdometryArgs>();
      app.add_option("dataset", a->dataset, "dataset folder (KITTI odometry/raw, recording)")->required();
      app.add_option("-o,--output", a->output, "poses file (KITTI format)");
      app.add_option("--truth", a->truth, "truth.yaml (simulator) to print the drift against");
      app.add_option("--reference", a->reference, "reference poses (KITTI format) to print the drift against");
      app.add_option("--segments", a->segment_lengths,
                     "segment lengths in m, comma-separated (default 2,4,8), for the KITTI-style relative error "
                     "printed with --truth / --reference")
          ->allow_extra_args(false)
          ->delimiter(',')
          ->check(CLI::PositiveNumber);
      app.add_option("--twist-output", a->twist_output,
                     "per-scan twist file (scan, stamp_ns, angular rate in the LiDAR frame, velocity in the world frame)");
      app.add_option("--max-scans", a->max_scans, "process at most this many scans");
      app.add_option("--voxel", a->voxel, "map voxel size in m (0 = automatic from the first scan)");
      app.add_option("--source-voxel-factor", a->source_voxel_factor,
                     "registered points: one per (factor x voxel) voxel (OdometryConfig::source_voxel_factor)")
          ->check(CLI::PositiveNumber);
      app.add_option("--reassociate-shift", a->reassociate_shift,
                     "a re-association keeps a point's plane while it moved less than this fraction of the voxel "
                     "(diagnostic: OdometryConfig::reassociate_shift)")
          ->check(CLI::NonNegativeNumber);
      app.add_option("--max-associations", a->max_associations,
                     "associations (neighbour-search passes over the scan) per scan at most (diagnostic: "
                     "OdometryConfig::max_associations)")
          ->check(CLI::Range(1, 16));
      add_plane_support_options(app, a->plane_support);
      app.add_option("--rate", a->rate, "nominal LiDAR rate when the dataset has no timestamps");
      app.add_flag("--no-deskew", a->no_deskew, "register sweeps as measured (diagnostic: OdometryConfig::deskew)");
      app.add_flag("-q,--quiet", a->quiet, "no progress on stderr");
      return [a] { return run_odometry(*a); };
    }});

}  // namespace
}  // namespace galibr::tools
