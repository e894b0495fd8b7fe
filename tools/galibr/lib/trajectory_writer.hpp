#pragma once
// Writes the calibrator's metric camera keyframe trajectory (`galibr vo`, `galibr calibrate --vo`):
//   PATH              KITTI pose lines, T_world_camera (world = first keyframe's camera frame)
//   PATH.stamps.txt   "frame_index stamp_ns segment scaled" per keyframe
//   PATH.sides.txt    "frame_index segment scale <12 raw SfM T_segment_camera> <12 T_world_lidar>" per
//                     keyframe: the two inputs of the metric trajectory, so that an evaluator with the
//                     truth can tell camera-side (SfM shape/scale) from LiDAR-side (odometry) error.
#include "core/pipeline/calibrator.hpp"

#include <string>
#include <vector>

namespace galibr::tools {

// Throws std::runtime_error naming the file when it cannot be written.
void write_camera_trajectory(const std::vector<CameraTrajectoryPose>& trajectory, const std::string& path);

}  // namespace galibr::tools
