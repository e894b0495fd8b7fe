#include "tools/galibr/lib/sim_writer.hpp"

#include "core/sim/ground_truth.hpp"
#include "drivers/io/text_file.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace galibr::tools {
namespace fs = std::filesystem;

std::string format_pose_line(const Isometry3& T) {
  const Mat4 M = T.matrix();
  std::string line;
  char buf[40];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof buf, "%s%.9e", (r == 0 && c == 0) ? "" : " ", M(r, c));
      line += buf;
    }
  return line + "\n";
}

namespace {

std::string poses_text(const sim::Scenario& s, const std::vector<std::int64_t>& stamps, bool camera) {
  std::string out;
  for (std::int64_t ns : stamps) out += format_pose_line(camera ? s.T_world_camera(ns) : s.T_world_lidar(ns));
  return out;
}

std::string matrix_yaml(const Mat4& M) {
  std::string out;
  char buf[200];
  for (int r = 0; r < 4; ++r) {
    std::snprintf(buf, sizeof buf, "  - [%.12f, %.12f, %.12f, %.12f]\n", M(r, 0), M(r, 1), M(r, 2), M(r, 3));
    out += buf;
  }
  return out;
}

std::string degradation_yaml(const sim::Scenario& s) {
  const sim::Degradation& d = s.degradation;
  if (!d.any()) return "degradation: none\n";
  std::string y = "degradation:\n";
  char buf[256];
  std::snprintf(buf, sizeof buf, "  drop_rate: %.4f\n  drop_every: %d\n", d.drop_rate, d.drop_every);
  y += buf;
  std::string dropped;
  for (std::size_t k = 0; k < s.image_dropped.size(); ++k)
    if (s.image_dropped[k]) dropped += (dropped.empty() ? "" : ", ") + std::to_string(k);
  y += "  kitti_images_dropped: [" + dropped + "]   # no image_2 file; camera_poses.txt keeps their lines\n";
  std::snprintf(buf, sizeof buf, "  exposure_s: %.6f\n  exposure_samples: %d\n", d.exposure_s, d.exposure_samples);
  y += buf;
  std::snprintf(buf, sizeof buf, "  camera_time_offset_s: %.6f   # images exposed this long after their stamps (camera poses files: at the stamps)\n",
                d.camera_time_offset_s);
  y += buf;
  std::snprintf(buf, sizeof buf, "  extra_noise_sigma: %.3f\n  gain: %.4f\n  gain_jitter: %.4f\n", d.extra_noise_sigma,
                d.gain, d.gain_jitter);
  y += buf;
  if (d.bumps()) {
    y += "bump:   # the camera moves on the rig: T_camera_lidar above holds before t, this one from t on\n";
    std::snprintf(buf, sizeof buf, "  time_s: %.6f\n  time_ns: %lld\n", d.bump_time_s,
                  static_cast<long long>(s.t0_ns + std::llround(d.bump_time_s * 1e9)));
    y += buf;
    std::snprintf(buf, sizeof buf, "  rotation_rad: [%.9f, %.9f, %.9f]   # in the camera frame before the bump\n",
                  d.bump_rotation_rad.x(), d.bump_rotation_rad.y(), d.bump_rotation_rad.z());
    y += buf;
    std::snprintf(buf, sizeof buf, "  translation_m: [%.9f, %.9f, %.9f]\n", d.bump_translation_m.x(),
                  d.bump_translation_m.y(), d.bump_translation_m.z());
    y += buf;
    y += "  T_camera_lidar_after:\n";
    const std::string m = matrix_yaml(sim::bumped_T_camera_lidar(d, s.T_camera_lidar).matrix());
    for (std::size_t i = 0; i < m.size();) {  // indent by two more
      const std::size_t e = m.find('\n', i);
      y += "  " + m.substr(i, e - i + 1);
      i = e + 1;
    }
    y += "  truth_after: truth_after_bump.yaml\n";
  }
  return y;
}

}  // namespace

void write_truth(const fs::path& dir, const sim::Scenario& s) {
  fs::create_directories(dir);
  drivers::write_file_atomic(dir / "lidar_poses.txt", poses_text(s, s.scan_stamps_ns, false));
  drivers::write_file_atomic(dir / "camera_poses.txt", poses_text(s, s.image_stamps_ns, true));
  drivers::write_file_atomic(dir / "frame_poses.txt", poses_text(s, s.frame_stamps_ns, true));

  // LiDAR odometry and ground planes refer to the middle of each sweep (points deskewed there); the
  // truth at the sweep middle (scan start + period/2, which is the KITTI image stamp) judges them.
  drivers::write_file_atomic(dir / "lidar_poses_mid.txt", poses_text(s, s.image_stamps_ns, false));
  const auto ground_csv = [&s](const std::vector<std::int64_t>& stamps) {
    std::string csv = "scan,stamp_ns,height_m,nx,ny,nz,roll_rad,pitch_rad\n";
    char buf[256];
    for (std::size_t k = 0; k < stamps.size(); ++k) {
      const std::int64_t ns = stamps[k];
      const sim::GroundSample g = sim::ground_truth(s.world, s.sim_T_lidar(ns), s.preset.ground_radius);
      std::snprintf(buf, sizeof buf, "%zu,%lld,%.6f,%.9f,%.9f,%.9f,%.9f,%.9f\n", k, static_cast<long long>(ns),
                    g.height, g.normal_lidar.x(), g.normal_lidar.y(), g.normal_lidar.z(), g.roll, g.pitch);
      csv += buf;
    }
    return csv;
  };
  drivers::write_file_atomic(dir / "ground_truth.csv", ground_csv(s.scan_stamps_ns));
  drivers::write_file_atomic(dir / "ground_truth_mid.csv", ground_csv(s.image_stamps_ns));
  char buf[256];

  const CameraIntrinsics& K = s.camera.intrinsics;
  std::string y;
  y += "# galibr sim ground truth. Never give this file to the calibrator.\n";
  y += "# T_camera_lidar maps LiDAR points into the camera frame (x_c = T * x_l).\n";
  y += "T_camera_lidar:\n" + matrix_yaml(s.T_camera_lidar.matrix());
  y += "preset: " + s.preset.name + "\n";
  std::snprintf(buf, sizeof buf, "seed: %llu\n", static_cast<unsigned long long>(s.seed));
  y += buf;
  y += "# Poses: KITTI format (3x4 row-major a line), world = LiDAR frame at scan 0.\n";
  y += "lidar_poses: lidar_poses.txt      # T_world_lidar at each scan start (times.txt - period/2)\n";
  y += "camera_poses: camera_poses.txt    # T_world_camera at each kitti/image_2 image (times.txt)\n";
  y += "frame_poses: frame_poses.txt      # T_world_camera at each recording/frames image (timestamps.txt)\n";
  y += "# per scan: height of the LiDAR above the terrain along the local ground normal (m), that normal\n";
  y += "# in the LiDAR frame, roll/pitch of the LiDAR relative to the local plane (rad).\n";
  y += "ground: ground_truth.csv\n";
  y += "# the same at each sweep middle (scan start + period/2 = times.txt), where LiDAR odometry poses and\n";
  y += "# deskewed ground planes refer to:\n";
  y += "lidar_poses_mid: lidar_poses_mid.txt\n";
  y += "ground_mid: ground_truth_mid.csv\n";
  std::snprintf(buf, sizeof buf, "ground_plane_radius_m: %.3f\n", s.preset.ground_radius);
  y += buf;
  std::snprintf(buf, sizeof buf, "t0_ns: %lld\n", static_cast<long long>(s.t0_ns));
  y += buf;
  y += "kitti_image_trigger: scan_start   # kitti image k is taken at the stamp of scan k\n";
  std::snprintf(buf, sizeof buf, "camera_rate_hz: %.3f\nlidar_rate_hz: %.3f\n", s.preset.camera_rate_hz,
                s.preset.lidar_rate_hz);
  y += buf;
  std::snprintf(buf, sizeof buf,
                "camera_intrinsics: {width: %d, height: %d, fx: %.6f, fy: %.6f, cx: %.6f, cy: %.6f}\n", K.width,
                K.height, K.fx, K.fy, K.cx, K.cy);
  y += buf;
  std::snprintf(buf, sizeof buf, "lidar_model: %s\nscans: %zu\nframes: %zu\n",
                s.preset.lidar == sim::LidarKind::kOusterOs0_128 ? "OS-0-128" : "HDL-64-like",
                s.scan_stamps_ns.size(), s.frame_stamps_ns.size());
  y += buf;
  y += degradation_yaml(s);
  drivers::write_file_atomic(dir / "truth.yaml", y);
  if (s.degradation.bumps()) {
    // The same truth with the extrinsic after the bump, for `galibr eval --truth`.
    const std::string key = "T_camera_lidar:\n" + matrix_yaml(s.T_camera_lidar.matrix());
    std::string after = y;
    after.replace(after.find(key), key.size(),
                  "T_camera_lidar:   # after the bump (see bump: below)\n" +
                      matrix_yaml(sim::bumped_T_camera_lidar(s.degradation, s.T_camera_lidar).matrix()));
    drivers::write_file_atomic(dir / "truth_after_bump.yaml", after);
  }
}

}  // namespace galibr::tools
