#pragma once
// ROS camera_info YAML (the camera.yaml of a recording; written by `galibr sim` and `galibr record`):
//   image_width: 640
//   image_height: 480
//   camera_name: d435i_color          # optional
//   camera_matrix: {rows: 3, cols: 3, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1]}
//   distortion_model: plumb_bob        # plumb_bob | rational_polynomial | equidistant | none
//   distortion_coefficients: {rows: 1, cols: 5, data: [k1, k2, p1, p2, k3]}
//   rectification_matrix / projection_matrix: optional, ignored on read, written for ROS tools.
// Missing or malformed keys -> InputError naming the file and the key.
#include "core/types.hpp"

#include <filesystem>
#include <string>

namespace galibr::drivers {

CameraIntrinsics parse_camera_info_yaml(const std::string& text, const std::string& where);
CameraIntrinsics read_camera_info_yaml(const std::filesystem::path& path);
std::string format_camera_info_yaml(const CameraIntrinsics& intrinsics, const std::string& camera_name = "camera");
// Atomic write (write_file_atomic).
void write_camera_info_yaml(const std::filesystem::path& path, const CameraIntrinsics& intrinsics,
                            const std::string& camera_name = "camera");

}  // namespace galibr::drivers
