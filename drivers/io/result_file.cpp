#include "drivers/io/result_file.hpp"

#include "drivers/io/text_file.hpp"
#include "drivers/io/yaml_matrix.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <iomanip>
#include <sstream>

namespace galibr::drivers {
namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') { out += "\\n"; continue; }
    out += c;
  }
  return out + "\"";
}

std::map<std::string, double> number_map(const YAML::Node& root, const std::string& key,
                                         const std::string& where) {
  std::map<std::string, double> out;
  const YAML::Node n = root[key];
  if (!n || n.IsNull()) return out;
  if (!n.IsMap()) throw InputError(where, "'" + key + "' must be a mapping of name: number");
  for (const auto& kv : n) {
    try {
      out[kv.first.as<std::string>()] = kv.second.as<double>();
    } catch (const YAML::Exception&) {
      throw InputError(where, "'" + key + "' entries must be name: number");
    }
  }
  return out;
}

}  // namespace

std::string format_result_yaml(const CalibrationResult& r) {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "# Galibr calibration result (T_camera_lidar maps LiDAR points into the camera frame)\n";
  o << "status: " << to_string(r.status) << "\n";
  o << "reason: " << quoted(r.reason) << "\n";
  o << "reason_code: " << static_cast<int>(r.reason_code) << "\n";
  o << "reason_name: " << to_string(r.reason_code) << "\n";
  o << isometry_to_yaml("T_camera_lidar", r.T_camera_lidar);
  if (r.has_init) o << isometry_to_yaml("T_camera_lidar_init", r.T_camera_lidar_init);
  o << "sigma:\n";
  for (int i = 0; i < 6; ++i) o << "  " << kSigmaNames[i] << ": " << r.sigma[static_cast<std::size_t>(i)] << "\n";
  o << "translation_source:\n";
  const char* axes[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) o << "  " << axes[i] << ": " << quoted(r.translation_source[static_cast<std::size_t>(i)]) << "\n";
  o << "stage: " << quoted(r.stage) << "\n";
  o << "timings_s:" << (r.timings_s.empty() ? " {}" : "") << "\n";
  for (const auto& [k, v] : r.timings_s) o << "  " << quoted(k) << ": " << v << "\n";
  o << "frames_used:\n  lidar: " << r.lidar_frames_used << "\n  camera: " << r.camera_frames_used << "\n";
  o << "quality:" << (r.quality.empty() ? " {}" : "") << "\n";
  for (const auto& [k, v] : r.quality) o << "  " << quoted(k) << ": " << v << "\n";
  return o.str();
}

CalibrationResult parse_result_yaml(const std::string& text, const std::string& where) {
  const YAML::Node root =
      load_yaml_mapping(text, where, "expected a Galibr result YAML mapping (status, T_camera_lidar, ...)");
  CalibrationResult r;
  const auto status = required_yaml<std::string>(root, "status", where);
  if (!parse_status(status, &r.status))
    throw InputError(where, "status '" + status + "' unknown (expected converged, not_converged or failed)");
  r.reason = required_yaml<std::string>(root, "reason", where);
  const int code = required_yaml<int>(root, "reason_code", where);
  if (!reason_code_from_int(code, &r.reason_code))
    throw InputError(where, "reason_code " + std::to_string(code) + " out of range");
  r.T_camera_lidar = yaml_to_isometry(root["T_camera_lidar"], "T_camera_lidar", where);
  if (root["T_camera_lidar_init"] && !root["T_camera_lidar_init"].IsNull()) {
    r.T_camera_lidar_init = yaml_to_isometry(root["T_camera_lidar_init"], "T_camera_lidar_init", where);
    r.has_init = true;
  }
  if (const YAML::Node s = root["sigma"]; s) {
    if (!s.IsMap()) throw InputError(where, "'sigma' must be a mapping x_m .. yaw_rad");
    for (int i = 0; i < 6; ++i) {
      if (!s[kSigmaNames[i]]) throw InputError(where, std::string("missing key 'sigma.") + kSigmaNames[i] + "'");
      try {
        r.sigma[static_cast<std::size_t>(i)] = s[kSigmaNames[i]].as<double>();
      } catch (const YAML::Exception&) {
        throw InputError(where, std::string("'sigma.") + kSigmaNames[i] + "' must be a number");
      }
    }
  }
  if (const YAML::Node t = root["translation_source"]; t) {
    const char* axes[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      if (!t[axes[i]]) throw InputError(where, std::string("missing key 'translation_source.") + axes[i] + "'");
      r.translation_source[static_cast<std::size_t>(i)] = t[axes[i]].as<std::string>();
    }
  }
  r.stage = required_yaml<std::string>(root, "stage", where);
  if (r.stage != "none" && r.stage != "gp-init" && r.stage != "refine")
    throw InputError(where, "stage '" + r.stage + "' unknown (expected none, gp-init or refine)");
  r.timings_s = number_map(root, "timings_s", where);
  r.quality = number_map(root, "quality", where);
  if (const YAML::Node f = root["frames_used"]; f) {
    try {
      r.lidar_frames_used = f["lidar"] ? f["lidar"].as<int>() : 0;
      r.camera_frames_used = f["camera"] ? f["camera"].as<int>() : 0;
    } catch (const YAML::Exception&) {
      throw InputError(where, "'frames_used.lidar/camera' must be integers");
    }
  }
  return r;
}

void write_result_file(const std::filesystem::path& path, const CalibrationResult& result) {
  write_file_atomic(path, format_result_yaml(result));
}

CalibrationResult read_result_file(const std::filesystem::path& path) {
  return parse_result_yaml(read_text_file(path), path.string());
}

std::string to_kitti_calib_velo_to_cam(const CalibrationResult& result, const std::string& calib_time) {
  std::string when = calib_time;
  if (when.empty()) {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    char buf[64];
    std::strftime(buf, sizeof buf, "%d-%b-%Y %H:%M:%S", &tm);
    when = buf;
  }
  const Mat3 R = result.T_camera_lidar.linear();
  const Vec3 t = result.T_camera_lidar.translation();
  std::string out = "calib_time: " + when + "\nR:";
  char buf[32];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      std::snprintf(buf, sizeof buf, " %e", R(r, c));
      out += buf;
    }
  out += "\nT:";
  for (int i = 0; i < 3; ++i) {
    std::snprintf(buf, sizeof buf, " %e", t(i));
    out += buf;
  }
  out += "\ndelta_f: 0.000000e+00 0.000000e+00\ndelta_c: 0.000000e+00 0.000000e+00\n";
  return out;
}

}  // namespace galibr::drivers
