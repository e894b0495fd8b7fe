#pragma once
// Ground truth for judging (galibr eval / overlay --truth). Never handed to the calibrator.
//
// load_truth(path) accepts:
//  1. A simulator truth.yaml (written by `galibr sim`, core/sim), format:
//       T_camera_lidar:            # 4x4, row-major list of lists, maps LiDAR points into the camera
//         - [r00, r01, r02, tx]
//         - [r10, r11, r12, ty]
//         - [r20, r21, r22, tz]
//         - [0, 0, 0, 1]
//       preset: quadruped_forest   # optional, string
//       seed: 1                    # optional, integer
//       lidar_poses: lidar_poses.txt    # optional, file name relative to truth.yaml: KITTI pose format,
//                                       # one line per scan, 12 values = row-major 3x4 T_world_lidar
//       camera_poses: camera_poses.txt  # optional, same format, T_world_camera per camera frame
//       ground: ground.csv         # optional, per-scan CSV with header
//                                  #   scan,height_m,nx,ny,nz
//                                  # LiDAR height above the ground (m) and the ground normal (unit,
//                                  # pointing up) in the LiDAR frame
//       lidar_poses_mid: ...       # optional, as lidar_poses / ground at each sweep middle
//       ground_mid: ...
//  2. A KITTI raw drive folder (or a folder holding calib_velo_to_cam.txt + calib_cam_to_cam.txt, or a
//     parent/child of one): T_camera_lidar for the chosen rectified camera k, exactly as KITTI defines
//     it: T = [I | t] * R_rect_00 * Tr_velo_to_cam, with t = K^-1 * P_rect_0k[:,3], K = P_rect_0k[:, :3].
//  3. A KITTI odometry folder whose calib.txt has Tr: T = [I | t] * Tr with t = K^-1 * Pk[:,3].
//  4. A calib.txt file directly (KITTI odometry format, needs Tr) or calib_velo_to_cam.txt's folder.
// Throws InputError naming the file on anything missing or malformed.
#include "core/types.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace galibr::drivers {

struct GroundTruthSample {
  int scan = 0;
  double height_m = 0;
  Vec3 normal_lidar = Vec3::UnitZ();
};

struct Truth {
  Isometry3 T_camera_lidar = Isometry3::Identity();
  std::string source;  // file(s) it came from, for reports
  std::string preset;  // simulator only
  std::int64_t seed = -1;
  std::vector<Isometry3> lidar_poses;   // T_world_lidar per scan (may be empty)
  std::vector<Isometry3> camera_poses;  // T_world_camera per frame (may be empty)
  std::vector<GroundTruthSample> ground;
  // Simulator only, optional: the same at each sweep middle (where LiDAR odometry poses and deskewed
  // ground planes refer to); empty when the truth file has no lidar_poses_mid / ground_mid.
  std::vector<Isometry3> lidar_poses_mid;
  std::vector<GroundTruthSample> ground_mid;
};

struct TruthOptions {
  int camera = -1;  // KITTI rectified camera index; -1 = auto (2 if image_02 exists or unknown, else 0)
};

Truth load_truth(const std::filesystem::path& path, const TruthOptions& options = {});

// Writes a simulator-format truth.yaml (atomically); pose/ground files are written next to it when
// the vectors are non-empty, under the names lidar_poses.txt, camera_poses.txt, ground.csv.
void save_truth(const std::filesystem::path& path, const Truth& truth);

// KITTI pose format helpers (12 values a line, row-major 3x4).
std::vector<Isometry3> read_kitti_poses(const std::filesystem::path& path);
std::string format_kitti_poses(const std::vector<Isometry3>& poses);

}  // namespace galibr::drivers
