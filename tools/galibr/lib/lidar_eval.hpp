#pragma once
// Accuracy figures for the LiDAR GP-init commands (odometry drift vs reference poses, ground pose vs
// per-scan truth). Tools-only: the calibrator never sees truth.
#include "core/types.hpp"

#include <vector>

namespace galibr::tools {

struct DriftFigures {
  double path_length_m = 0;
  double endpoint_error_m = 0;
  double endpoint_error_percent = 0;   // of the path length
  double rotation_error_deg = 0;
  double rotation_deg_per_m = 0;
  double rpe_percent = 0;              // mean relative translation error over ~10 m segments (or the whole path)
};

// est and ref: T_world_lidar per scan (same count; each relative to its own first pose).
DriftFigures drift_figures(const std::vector<Isometry3>& est, const std::vector<Isometry3>& ref);

double median(std::vector<double> v);

}  // namespace galibr::tools
