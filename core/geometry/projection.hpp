#pragma once
// Pinhole projection of LiDAR points into an image (pure; used by overlay, tests and refinement).
// Distortion is ignored (KITTI and recordings' rectified use); points behind the camera or closer
// than min_depth_m, and pixels outside the image, are dropped.
#include "core/types.hpp"

#include <vector>

namespace galibr::geometry {

struct ProjectedPoint {
  float u = 0, v = 0;   // pixel coordinates (x right, y down), pixel centres at integers
  float depth_m = 0;    // z in the camera frame
  std::uint32_t index = 0;  // index of the point in the input
};

struct ProjectionOptions {
  double min_depth_m = 0.5;
  double max_depth_m = 1e9;
};

std::vector<ProjectedPoint> project_points(const std::vector<LidarPoint>& points, const CameraIntrinsics& K,
                                           const Isometry3& T_camera_lidar,
                                           const ProjectionOptions& options = {});

}  // namespace galibr::geometry
