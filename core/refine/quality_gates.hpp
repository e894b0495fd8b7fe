#pragma once
// Honest convergence: a refinement is reported converged only when every gate passes; otherwise the
// first failing gate gives the reason code and a human-readable reason.
#include "core/pipeline/calibration_result.hpp"

#include <array>
#include <string>

namespace galibr::refine {

struct QualityGateConfig {
  int min_edge_points = 300;          // associated edge points (all keyframes, final level)
  int min_segments = 12;              // distinct image segments used
  // Associated / projected edge points at the final level. Real scenes have many LiDAR silhouettes
  // with no straight image segment (tree crowns, rounded cars): 0.25-0.3 on KITTI and 0.4-0.5 on the
  // simulator at the true extrinsic, so this gate only catches gross failures.
  double min_inlier_ratio = 0.2;
  double max_residual_px = 2.5;       // RMS point-to-line distance of the matches (px, 4 px radius)
  double max_sigma_translation_m = 0.02;
  double max_sigma_rotation_rad = 0.2 * 3.14159265358979323846 / 180.0;
  double min_observability = 0.05;    // per-DOF figure in [0,1] (see RefineResult::observability)
  double max_subset_translation_m = 0.03;  // two disjoint keyframe halves must agree within these
  double max_subset_rotation_rad = 0.3 * 3.14159265358979323846 / 180.0;
  bool require_subset_check = true;   // not converged when the halves cannot be compared
  // The refined extrinsic against GP-init on the three degrees of freedom the ground gives
  // (ground_agreement.hpp): camera height above the ground and tilt against its normal. GP-init's
  // height is within 4 cm of the truth on every simulated car / rover run and 0.9 cm on KITTI, its
  // tilt within 0.21 deg: a correct refinement disagrees with it by about that, a larger disagreement
  // means one of the two is wrong. (3 cm can turn a correct refinement after a 3-4 cm GP-init
  // height into not_converged: the safe side.)
  double max_ground_height_disagreement_m = 0.03;
  double max_ground_tilt_disagreement_rad = 0.5 * 3.14159265358979323846 / 180.0;
};

// The figures the gates look at (filled by the refiner).
struct QualityFigures {
  int edge_points = 0;           // projected occlusion edge points at the final level
  int inliers = 0;               // associated within the final radius
  int segments_used = 0;
  double inlier_ratio = 0;
  double residual_px = -1;       // RMS of inlier residuals
  std::array<double, 6> sigma{{-1, -1, -1, -1, -1, -1}};   // x y z (m), roll pitch yaw (rad)
  std::array<double, 6> observability{{0, 0, 0, 0, 0, 0}};
  bool hessian_ok = false;       // finite and positive definite
  bool subset_checked = false;
  double subset_translation_m = -1;  // disagreement between the halves
  double subset_rotation_rad = -1;
  bool subset_halves_ok = false;     // each half itself had enough edges
  // Distance of the full solution (the one reported) from the farther of the two halves' solutions;
  // -1 = not measured (the gate is then not applied). The full solution is refined over all keyframes
  // from the start extrinsic on its own, so it can end in a different minimum from both halves (simulated
  // car_urban seed 3, 200 scans: halves 1.3 / 0.9 cm off the truth, full 5.5 cm): the halves agreeing
  // with each other then says nothing about it. Compared with the same limits as the halves.
  double subset_full_translation_m = -1;
  double subset_full_rotation_rad = -1;
};

struct GateVerdict {
  CalibrationStatus status = CalibrationStatus::kNotConverged;
  ReasonCode reason_code = ReasonCode::kNotEnoughData;
  std::string reason;
};

GateVerdict evaluate_gates(const QualityGateConfig& config, const QualityFigures& figures);

}  // namespace galibr::refine
