#pragma once
// The LiDAR ground accumulated over the keyframe window in the odometry world (GP-init's ground
// rows, initial_extrinsic.cpp): the camera's ground points lie 5-15 m ahead, where one scan has a few
// sparse rings; the LiDAR drives over that patch a second later and scans it at close range. Each
// keyframe's `lidar_ground` is replaced by the window's ground points placed in that keyframe's LiDAR
// frame with the odometry, one point per cell of a grid along the ground: the one seen from the
// shortest range (densest, least range and beam-angle error).
#include "core/gpinit/initial_extrinsic.hpp"

#include <vector>

namespace galibr::gpinit {

struct GroundMapConfig {
  double cell_m = 0.25;    // grid cell along the ground (one point kept per cell)
  double window_s = 3.0;   // keyframes within +- this of a keyframe contribute (odometry drift)
  double max_range_m = 30; // horizontal distance from the receiving keyframe's LiDAR
};

// Replaces every keyframe's lidar_ground by the accumulated ground (inputs are each keyframe's own
// scan points, read before any is replaced). Keyframes without ground points keep none.
void accumulate_ground(std::vector<GpKeyframe>& keyframes, const GroundMapConfig& config = {});

}  // namespace galibr::gpinit
