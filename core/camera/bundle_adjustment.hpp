#pragma once
// Small windowed bundle adjustment: Levenberg-Marquardt over camera poses (left se(3)
// increments) and 3-D points, Huber-weighted normalised reprojection residuals, points
// eliminated by the Schur complement so the solve is a dense (6·poses)² system.
#include "core/types.hpp"

#include <vector>

namespace galibr::camera {

struct BundleAdjustmentConfig {
  int max_iterations = 10;
  double huber_px = 1.5;     // Huber threshold on the reprojection error, pixels
  double focal_px = 500;     // converts pixel thresholds to normalised units
  double initial_lambda = 1e-3;
};

struct BaObservation {
  int pose = 0;
  int point = 0;
  Eigen::Vector2d xy;  // normalised image coordinates
};

struct BaProblem {
  std::vector<Isometry3> T_cam_world;
  std::vector<bool> pose_fixed;  // fix at least two poses to hold the gauge (incl. scale)
  std::vector<Vec3> points;
  std::vector<BaObservation> observations;
};

struct BaSummary {
  double initial_rms_px = 0;
  double final_rms_px = 0;
  int iterations = 0;
};

BaSummary bundle_adjust(BaProblem& problem, const BundleAdjustmentConfig& config);

// RMS reprojection error of the problem's current state, pixels.
double reprojection_rms_px(const BaProblem& problem, double focal_px);

}  // namespace galibr::camera
