#pragma once
// Draws LiDAR points over a camera image, coloured by depth (TURBO colormap, near = red, far = blue),
// with a depth legend and a caption line. Used by `galibr overlay` and the README pictures.
#include "core/types.hpp"

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace galibr::tools {

struct OverlayOptions {
  double min_depth_m = 1.0;   // colour scale
  double max_depth_m = 40.0;
  int point_radius_px = 1;    // 0 = single pixel
  std::string caption;        // drawn on a dark band at the top
  int max_width_px = 0;       // > 0: downscale the output to at most this width
};

struct OverlayStats {
  std::size_t points_in = 0;
  std::size_t points_drawn = 0;
};

// `image` gray or BGR (8-bit); returns a BGR picture.
cv::Mat render_overlay(const cv::Mat& image, const std::vector<LidarPoint>& points, const CameraIntrinsics& K,
                       const Isometry3& T_camera_lidar, const OverlayOptions& options, OverlayStats* stats = nullptr);

}  // namespace galibr::tools
