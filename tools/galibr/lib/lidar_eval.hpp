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

// KITTI-style relative error over path segments of a fixed length (the KITTI odometry benchmark's
// metric, here from every start scan instead of every tenth): a segment runs from scan i to the first
// scan j whose reference path length from i reaches length_m; its error E = (ref_i^-1 ref_j)^-1
// (est_i^-1 est_j) gives |t(E)| / length_m and angle(E) / length_m. Averaged over the segments.
struct SegmentErrors {
  double length_m = 0;                 // requested length; 0 in the "all lengths" entry
  int count = 0;                       // segments that fit in the path (0: none, figures are 0)
  double translation_percent = 0;      // mean |t(E)| / length, in % of the length
  double rotation_deg_per_m = 0;       // mean angle(E) / length
};

// One entry per length (in the given order), then one averaging every segment of every length (as
// KITTI's overall figure does; its length_m is 0).
std::vector<SegmentErrors> segment_errors(const std::vector<Isometry3>& est, const std::vector<Isometry3>& ref,
                                          const std::vector<double>& lengths_m);

double median(std::vector<double> v);

}  // namespace galibr::tools
