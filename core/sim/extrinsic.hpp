#pragma once
// The true LiDAR->camera extrinsic of a simulated rig, drawn per seed around a nominal mount.
// The mount is given as the camera's position in the LiDAR frame and its orientation relative to
// a camera looking straight along LiDAR +x (camera z = LiDAR x, x = -y, y = -z): tilt (down,
// positive), pan (left, positive) and roll (about the optical axis), each drawn uniformly in
// [nominal - range, nominal + range].
#include "core/types.hpp"

#include <cstdint>

namespace galibr::sim {

struct MountConfig {
  Vec3 position = Vec3(0.2, 0.0, -0.15);        // camera centre in the LiDAR frame (m)
  Vec3 position_range = Vec3(0.1, 0.06, 0.1);   // +- uniform (m)
  double tilt = 0.12, tilt_range = 0.08;        // rad
  double pan = 0.0, pan_range = 0.08;           // rad
  double roll = 0.0, roll_range = 0.06;         // rad
};

Isometry3 nominal_T_lidar_camera(const Vec3& position, double tilt, double pan, double roll);
// T_camera_lidar drawn for `seed`.
Isometry3 draw_extrinsic(const MountConfig& mount, std::uint64_t seed);

}  // namespace galibr::sim
