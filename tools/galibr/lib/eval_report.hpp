#pragma once
// `galibr eval`: errors of a result against the truth, as the paper reports them — per-axis
// translation (cm) and roll/pitch/yaw (deg) of E = T_est * T_gt^-1 (core/geometry/se3.hpp).
#include "core/pipeline/calibration_result.hpp"

#include <optional>
#include <string>

namespace galibr::tools {

struct AxisErrors {
  Vec3 translation_cm = Vec3::Zero();  // signed
  Vec3 rotation_deg = Vec3::Zero();    // signed roll, pitch, yaw
  double translation_norm_cm = 0;
  double rotation_angle_deg = 0;       // angle of E's rotation
  // The same error in LiDAR axes (E_l = T_gt^-1 * T_est; x forward, y left, z up): z is height.
  Vec3 lidar_translation_cm = Vec3::Zero();
  Vec3 lidar_rotation_deg = Vec3::Zero();
};

struct EvalReport {
  std::string status;
  std::string reason;
  AxisErrors final_errors;
  std::optional<AxisErrors> init_errors;
};

AxisErrors axis_errors(const Isometry3& T_est, const Isometry3& T_gt);
EvalReport evaluate(const CalibrationResult& result, const Isometry3& T_gt);
// Paper-style table (absolute values): | stage | x y z (cm) | roll pitch yaw (deg) |.
std::string format_table(const EvalReport& report);
// One JSON line: {"status":..,"translation_cm":[|x|,|y|,|z|],"rotation_deg":[|r|,|p|,|y|],
//  "translation_norm_cm":..,"rotation_angle_deg":..,
//  "lidar_axes":{"translation_cm":[..],"rotation_deg":[..]},"init":{...same keys...} or null}
std::string format_json(const EvalReport& report);

}  // namespace galibr::tools
