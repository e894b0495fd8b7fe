#include "core/pipeline/calibration_result.hpp"

namespace galibr {

const char* to_string(CalibrationStatus status) {
  switch (status) {
    case CalibrationStatus::kConverged: return "converged";
    case CalibrationStatus::kNotConverged: return "not_converged";
    case CalibrationStatus::kFailed: return "failed";
  }
  return "failed";
}

bool parse_status(const std::string& text, CalibrationStatus* out) {
  if (text == "converged") *out = CalibrationStatus::kConverged;
  else if (text == "not_converged") *out = CalibrationStatus::kNotConverged;
  else if (text == "failed") *out = CalibrationStatus::kFailed;
  else return false;
  return true;
}

const char* to_string(ReasonCode code) {
  switch (code) {
    case ReasonCode::kNone: return "none";
    case ReasonCode::kNoMotion: return "no_motion";
    case ReasonCode::kNoGround: return "no_ground";
    case ReasonCode::kNoEdges: return "no_edges";
    case ReasonCode::kDegenerateDirection: return "degenerate_direction";
    case ReasonCode::kSubsetDisagreement: return "subset_disagreement";
    case ReasonCode::kPureRotation: return "pure_rotation";
    case ReasonCode::kNoCameraGround: return "no_camera_ground";
    case ReasonCode::kNotEnoughData: return "not_enough_data";
    case ReasonCode::kHighUncertainty: return "high_uncertainty";
    case ReasonCode::kInternalError: return "internal_error";
    case ReasonCode::kBadInput: return "bad_input";
  }
  return "internal_error";
}

bool reason_code_from_int(int value, ReasonCode* out) {
  if (value < static_cast<int>(ReasonCode::kNone) || value > static_cast<int>(ReasonCode::kBadInput))
    return false;
  *out = static_cast<ReasonCode>(value);
  return true;
}

}  // namespace galibr
