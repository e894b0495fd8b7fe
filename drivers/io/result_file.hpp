#pragma once
// The calibration result file (YAML), the contract of DESIGN.md. Example:
//   # Galibr calibration result
//   status: converged            # converged | not_converged | failed
//   reason: "refinement residual 0.8 px, all checks passed"
//   reason_code: 0               # ReasonCode as an integer (core/pipeline/calibration_result.hpp)
//   reason_name: none            # the same, as text (informative; reason_code is authoritative)
//   T_camera_lidar:              # 4x4, row-major, maps LiDAR points into the camera frame
//     - [r00, r01, r02, tx]
//     - [r10, r11, r12, ty]
//     - [r20, r21, r22, tz]
//     - [0, 0, 0, 1]
//   T_camera_lidar_init:         # after GP-init; omitted when GP-init did not run
//     - [...]
//   sigma:                       # 1-sigma of T_camera_lidar; -1 = unknown
//     {x_m: .., y_m: .., z_m: .., roll_rad: .., pitch_rad: .., yaw_rad: ..}
//   translation_source: {x: ground, y: hand-eye, z: edges}
//   stage: refine                # none | gp-init | refine
//   timings_s: {lidar: 3.1, camera: 5.2, gp_init: 0.1, refine: 2.0}
//   frames_used: {lidar: 77, camera: 77}
//   quality: {inlier_ratio: 0.8, residual_px: 0.9}
// Required on read: status, reason, reason_code, T_camera_lidar (a rigid transform), stage. Others
// take the CalibrationResult defaults when absent. Anything malformed -> InputError naming the file.
#include "core/pipeline/calibration_result.hpp"

#include <filesystem>
#include <string>

namespace galibr::drivers {

std::string format_result_yaml(const CalibrationResult& result);
CalibrationResult parse_result_yaml(const std::string& text, const std::string& where);
// Atomic (temporary file + fsync + rename).
void write_result_file(const std::filesystem::path& path, const CalibrationResult& result);
CalibrationResult read_result_file(const std::filesystem::path& path);

// KITTI calib_velo_to_cam.txt form of result.T_camera_lidar:
//   calib_time: <calib_time>\nR: 9 values\nT: 3 values\ndelta_f: 0 0\ndelta_c: 0 0
// `calib_time` empty = now (UTC), in KITTI's "15-Mar-2012 11:37:16" style.
std::string to_kitti_calib_velo_to_cam(const CalibrationResult& result, const std::string& calib_time = "");

}  // namespace galibr::drivers
