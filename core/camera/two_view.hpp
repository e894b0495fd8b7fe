#pragma once
// Relative pose of two calibrated views: five-point essential matrix in RANSAC
// (cv::findEssentialMat) and the cheirality-checked decomposition (cv::recoverPose).
#include "core/types.hpp"

#include <vector>

namespace galibr::camera {

struct TwoViewConfig {
  double ransac_threshold_px = 1.0;  // Sampson distance threshold, pixels
  double confidence = 0.999;
  int min_inliers = 30;
};

struct TwoViewResult {
  bool ok = false;
  Isometry3 T_b_a = Isometry3::Identity();  // view a -> view b; translation has unit norm
  std::vector<unsigned char> inlier;        // per input correspondence
  int inliers = 0;
};

// `a`, `b`: normalised image coordinates (K^-1 applied, undistorted) of the same points.
// `focal_px` converts the pixel threshold into normalised units.
TwoViewResult estimate_two_view(const std::vector<Eigen::Vector2d>& a,
                                const std::vector<Eigen::Vector2d>& b, double focal_px,
                                const TwoViewConfig& config = {});

}  // namespace galibr::camera
