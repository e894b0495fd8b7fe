#include "tools/galibr/lib/eval_report.hpp"

#include "core/geometry/se3.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

namespace galibr::tools {

AxisErrors axis_errors(const Isometry3& T_est, const Isometry3& T_gt) {
  const geometry::ExtrinsicError e = geometry::extrinsic_error(T_est, T_gt);
  AxisErrors a;
  a.translation_cm = e.translation * 100.0;
  a.rotation_deg = e.rpy * (180.0 / geometry::kPi);
  a.translation_norm_cm = a.translation_cm.norm();
  const Mat3 R = (T_est * T_gt.inverse()).linear();
  a.rotation_angle_deg = geometry::rad2deg(geometry::so3_log(R).norm());
  const geometry::ExtrinsicError el = geometry::extrinsic_error_lidar_axes(T_est, T_gt);
  a.lidar_translation_cm = el.translation * 100.0;
  a.lidar_rotation_deg = el.rpy * (180.0 / geometry::kPi);
  return a;
}

EvalReport evaluate(const CalibrationResult& result, const Isometry3& T_gt) {
  EvalReport r;
  r.status = to_string(result.status);
  r.reason = result.reason;
  r.final_errors = axis_errors(result.T_camera_lidar, T_gt);
  if (result.has_init) r.init_errors = axis_errors(result.T_camera_lidar_init, T_gt);
  return r;
}

std::string format_table(const EvalReport& report) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-10s | %7s %7s %7s | %7s | %7s %7s %7s | %7s\n", "stage", "x cm", "y cm",
                "z cm", "|t| cm", "roll", "pitch", "yaw", "angle");
  out += line;
  out += std::string(86, '-') + "\n";
  const auto row = [&](const char* name, const Vec3& t, const Vec3& r, const AxisErrors& e) {
    std::snprintf(line, sizeof line, "%-10s | %7.2f %7.2f %7.2f | %7.2f | %7.3f %7.3f %7.3f | %7.3f\n", name,
                  std::abs(t.x()), std::abs(t.y()), std::abs(t.z()), e.translation_norm_cm, std::abs(r.x()),
                  std::abs(r.y()), std::abs(r.z()), e.rotation_angle_deg);
    out += line;
  };
  out += "camera axes (x right, y down, z forward; E = T_est * T_gt^-1):\n";
  if (report.init_errors)
    row("gp-init", report.init_errors->translation_cm, report.init_errors->rotation_deg, *report.init_errors);
  row("final", report.final_errors.translation_cm, report.final_errors.rotation_deg, report.final_errors);
  out += "lidar axes (x forward, y left, z up = height; E = T_gt^-1 * T_est):\n";
  if (report.init_errors)
    row("gp-init", report.init_errors->lidar_translation_cm, report.init_errors->lidar_rotation_deg,
        *report.init_errors);
  row("final", report.final_errors.lidar_translation_cm, report.final_errors.lidar_rotation_deg,
      report.final_errors);
  out += "(absolute values; rotation in degrees; status: " + report.status +
         (report.reason.empty() ? "" : ", " + report.reason) + ")\n";
  return out;
}

namespace {
nlohmann::json to_json(const AxisErrors& e) {
  return {{"translation_cm",
           {std::abs(e.translation_cm.x()), std::abs(e.translation_cm.y()), std::abs(e.translation_cm.z())}},
          {"rotation_deg", {std::abs(e.rotation_deg.x()), std::abs(e.rotation_deg.y()), std::abs(e.rotation_deg.z())}},
          {"translation_norm_cm", e.translation_norm_cm},
          {"rotation_angle_deg", e.rotation_angle_deg},
          {"lidar_axes",
           {{"translation_cm", {std::abs(e.lidar_translation_cm.x()), std::abs(e.lidar_translation_cm.y()),
                                std::abs(e.lidar_translation_cm.z())}},
            {"rotation_deg", {std::abs(e.lidar_rotation_deg.x()), std::abs(e.lidar_rotation_deg.y()),
                              std::abs(e.lidar_rotation_deg.z())}}}}};
}
}  // namespace

std::string format_json(const EvalReport& report) {
  nlohmann::json j = to_json(report.final_errors);
  j["status"] = report.status;
  j["reason"] = report.reason;
  j["init"] = report.init_errors ? to_json(*report.init_errors) : nlohmann::json(nullptr);
  return j.dump();
}

}  // namespace galibr::tools
