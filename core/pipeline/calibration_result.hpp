#pragma once
// The calibration result: what the calibrator concludes, in plain data. Written and read as YAML by
// drivers/io/result_file.* (contract in DESIGN.md), reported over CAN by the daemon.
#include "core/types.hpp"

#include <array>
#include <map>
#include <string>

namespace galibr {

enum class CalibrationStatus { kConverged, kNotConverged, kFailed };

// Lowercase names used in the result file: converged | not_converged | failed.
const char* to_string(CalibrationStatus status);
bool parse_status(const std::string& text, CalibrationStatus* out);

// Machine-readable reasons (also sent over CAN as a code); `reason` text carries the detail.
enum class ReasonCode : int {
  kNone = 0,
  kNoMotion = 1,
  kNoGround = 2,
  kNoEdges = 3,
  kDegenerateDirection = 4,
  kSubsetDisagreement = 5,
  kPureRotation = 6,
  kNoCameraGround = 7,
  kNotEnoughData = 8,
  kHighUncertainty = 9,
  kInternalError = 10,
  kBadInput = 11,
};
const char* to_string(ReasonCode code);
// Integer (as stored in the result file / sent over CAN) -> code; false when out of range.
bool reason_code_from_int(int value, ReasonCode* out);
// Axis names used for sigma and errors: x y z (translation), roll pitch yaw (rotation).
inline constexpr const char* kSigmaNames[6] = {"x_m", "y_m", "z_m", "roll_rad", "pitch_rad", "yaw_rad"};

struct CalibrationResult {
  CalibrationStatus status = CalibrationStatus::kNotConverged;
  ReasonCode reason_code = ReasonCode::kNotEnoughData;
  std::string reason;                   // human-readable: why (not) converged
  Isometry3 T_camera_lidar = Isometry3::Identity();       // final (after refinement when it ran)
  Isometry3 T_camera_lidar_init = Isometry3::Identity();  // after GP-init
  bool has_init = false;
  // 1-sigma per axis: translation x y z (m), rotation roll pitch yaw (rad), of T_camera_lidar.
  std::array<double, 6> sigma{{-1, -1, -1, -1, -1, -1}};
  // Where each translation axis came from, e.g. "ground", "hand-eye", "edges", "none".
  std::array<std::string, 3> translation_source{{"none", "none", "none"}};
  std::string stage = "none";           // last stage run: none | gp-init | refine
  std::map<std::string, double> timings_s;  // per phase, seconds
  int lidar_frames_used = 0;
  int camera_frames_used = 0;
  std::map<std::string, double> quality;  // inlier ratio, residual px, observability, ...
};

}  // namespace galibr
