#include "firmware_host/calibration_store.hpp"

#include "drivers/io/text_file.hpp"
#include "firmware_host/crc32.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace galibr::firmware {
namespace {

constexpr const char* kMagic = "GALIBR-CALIBRATION 1";

std::string payload_yaml(const StoredCalibration& c) {
  const CalibrationResult& r = c.result;
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "status" << YAML::Value << to_string(r.status);
  out << YAML::Key << "reason_code" << YAML::Value << static_cast<int>(r.reason_code);
  out << YAML::Key << "reason" << YAML::Value << r.reason;
  out << YAML::Key << "stage" << YAML::Value << r.stage;
  out << YAML::Key << "T_camera_lidar" << YAML::Value << YAML::BeginSeq;
  const Mat4 T = r.T_camera_lidar.matrix();
  for (int i = 0; i < 4; ++i) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int j = 0; j < 4; ++j) out << T(i, j);
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "sigma" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double s : r.sigma) out << s;
  out << YAML::EndSeq;
  const auto q = [&](const char* k) {
    const auto it = r.quality.find(k);
    return it == r.quality.end() ? -1.0 : it->second;
  };
  out << YAML::Key << "residual_px" << YAML::Value << q("residual_px");
  out << YAML::Key << "inlier_ratio" << YAML::Value << q("inlier_ratio");
  out << YAML::Key << "lidar_frames" << YAML::Value << r.lidar_frames_used;
  out << YAML::Key << "camera_frames" << YAML::Value << r.camera_frames_used;
  out << YAML::Key << "rig" << YAML::Value << c.rig;
  out << YAML::Key << "saved_unix_s" << YAML::Value << c.saved_unix_s;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

bool parse_payload(const std::string& text, StoredCalibration* out, std::string* error) {
  try {
    const YAML::Node n = YAML::Load(text);
    StoredCalibration c;
    CalibrationResult& r = c.result;
    if (!parse_status(n["status"].as<std::string>(), &r.status)) {
      *error = "payload: unknown status";
      return false;
    }
    r.reason_code = static_cast<ReasonCode>(n["reason_code"].as<int>());
    r.reason = n["reason"].as<std::string>();
    r.stage = n["stage"].as<std::string>();
    const YAML::Node T = n["T_camera_lidar"];
    if (!T.IsSequence() || T.size() != 4) {
      *error = "payload: T_camera_lidar is not 4x4";
      return false;
    }
    Mat4 m;
    for (int i = 0; i < 4; ++i) {
      if (!T[i].IsSequence() || T[i].size() != 4) {
        *error = "payload: T_camera_lidar is not 4x4";
        return false;
      }
      for (int j = 0; j < 4; ++j) m(i, j) = T[i][j].as<double>();
    }
    const Mat3 R = m.topLeftCorner<3, 3>();
    if (!m.allFinite() || (R * R.transpose() - Mat3::Identity()).norm() > 1e-6 || std::fabs(R.determinant() - 1) > 1e-6 ||
        m.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
      *error = "payload: T_camera_lidar is not a rigid transform";
      return false;
    }
    r.T_camera_lidar.matrix() = m;
    const YAML::Node s = n["sigma"];
    if (!s.IsSequence() || s.size() != 6) {
      *error = "payload: sigma must have 6 values";
      return false;
    }
    for (int i = 0; i < 6; ++i) r.sigma[i] = s[i].as<double>();
    const double res = n["residual_px"].as<double>(), inl = n["inlier_ratio"].as<double>();
    if (res >= 0) r.quality["residual_px"] = res;
    if (inl >= 0) r.quality["inlier_ratio"] = inl;
    r.lidar_frames_used = n["lidar_frames"].as<int>();
    r.camera_frames_used = n["camera_frames"].as<int>();
    c.rig = n["rig"].as<std::string>();
    c.saved_unix_s = n["saved_unix_s"].as<std::int64_t>();
    *out = c;
    return true;
  } catch (const std::exception& e) {
    *error = std::string("payload: ") + e.what();
    return false;
  }
}

bool read_file(const std::filesystem::path& p, std::string* out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return true;
}

}  // namespace

std::string encode_calibration_file(const StoredCalibration& calibration) {
  const std::string payload = payload_yaml(calibration);
  char header[128];
  std::snprintf(header, sizeof header, "%s\npayload-bytes: %zu\npayload-crc32: %08x\n---\n", kMagic, payload.size(),
                crc32_ieee(payload.data(), payload.size()));
  return header + payload;
}

bool decode_calibration_file(const std::string& bytes, StoredCalibration* out, std::string* error) {
  const std::string magic = std::string(kMagic) + "\n";
  if (bytes.compare(0, magic.size(), magic) != 0) {
    *error = bytes.rfind("GALIBR-CALIBRATION ", 0) == 0 ? "unsupported format version" : "not a galibr calibration file";
    return false;
  }
  std::size_t len = 0;
  unsigned crc = 0;
  int consumed = 0;
  if (std::sscanf(bytes.c_str() + magic.size(), "payload-bytes: %zu\npayload-crc32: %8x\n---\n%n", &len, &crc,
                  &consumed) != 2 ||
      consumed == 0) {
    *error = "malformed header";
    return false;
  }
  const std::size_t start = magic.size() + static_cast<std::size_t>(consumed);
  if (bytes.size() != start + len) {
    *error = "payload length " + std::to_string(bytes.size() - start) + " != " + std::to_string(len) +
             " (truncated or extended file)";
    return false;
  }
  const std::string payload = bytes.substr(start);
  if (crc32_ieee(payload.data(), payload.size()) != crc) {
    *error = "checksum mismatch (payload corrupted)";
    return false;
  }
  return parse_payload(payload, out, error);
}

CalibrationStore::CalibrationStore(std::filesystem::path dir)
    : dir_(std::move(dir)), file_(dir_ / "calibration.galibr"), backup_(dir_ / "calibration.galibr.bak") {}

StoreLoadReport CalibrationStore::load() {
  StoreLoadReport report;
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) {
    report.problem = true;
    report.notes.push_back("cannot create state dir " + dir_.string() + ": " + ec.message());
  }
  const std::filesystem::path tmp = file_.string() + ".tmp";
  if (std::filesystem::exists(tmp, ec)) {
    report.notes.push_back("ignored and removed " + tmp.string() + " (left over from an interrupted write)");
    std::filesystem::remove(tmp, ec);
  }
  for (const auto& [path, is_backup] : {std::pair{file_, false}, std::pair{backup_, true}}) {
    if (!std::filesystem::exists(path, ec)) continue;
    std::string bytes, error;
    StoredCalibration c;
    if (!read_file(path, &bytes)) {
      report.problem = true;
      report.notes.push_back("cannot read " + path.string());
      continue;
    }
    if (!decode_calibration_file(bytes, &c, &error)) {
      report.problem = true;
      report.notes.push_back("ignored corrupt " + path.string() + ": " + error);
      continue;
    }
    if (c.result.status != CalibrationStatus::kConverged) {
      report.problem = true;
      report.notes.push_back("ignored " + path.string() + ": status is not converged");
      continue;
    }
    report.loaded = true;
    report.from_backup = is_backup;
    report.calibration = c;
    report.notes.push_back("loaded " + path.string());
    break;
  }
  if (!report.loaded && report.notes.empty()) report.notes.push_back("no stored calibration in " + dir_.string());
  return report;
}

bool CalibrationStore::save(const StoredCalibration& calibration, std::string* error) {
  if (calibration.result.status != CalibrationStatus::kConverged) {
    *error = "refusing to persist a result that is not converged";
    return false;
  }
  const std::string bytes = encode_calibration_file(calibration);
  StoredCalibration check;
  std::string why;
  if (!decode_calibration_file(bytes, &check, &why) ||
      !check.result.T_camera_lidar.matrix().isApprox(calibration.result.T_camera_lidar.matrix(), 1e-12)) {
    *error = "encoded calibration does not re-parse (" + why + "); not written";
    return false;
  }
  try {
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    std::string current;
    StoredCalibration previous;
    if (read_file(file_, &current) && decode_calibration_file(current, &previous, &why))
      drivers::write_file_atomic(backup_, current);  // keep the previous good one
    drivers::write_file_atomic(file_, bytes);
  } catch (const std::exception& e) {
    *error = e.what();
    return false;
  }
  return true;
}

bool CalibrationStore::clear(std::string* error) {
  std::error_code ec;
  for (const auto& p : {file_, backup_}) {
    if (!std::filesystem::exists(p, ec)) continue;
    std::filesystem::rename(p, p.string() + ".cleared", ec);
    if (ec) {
      *error = "cannot rename " + p.string() + ": " + ec.message();
      return false;
    }
  }
  return true;
}

}  // namespace galibr::firmware
