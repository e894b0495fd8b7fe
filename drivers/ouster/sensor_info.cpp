#include "drivers/ouster/sensor_info.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/io/text_file.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

namespace galibr::drivers::ouster {

using nlohmann::json;

namespace {

struct ProfileName {
  LidarProfile profile;
  const char* name;
};
constexpr ProfileName kProfiles[] = {
    {LidarProfile::LEGACY, "LEGACY"},
    {LidarProfile::RNG19_RFL8_SIG16_NIR16, "RNG19_RFL8_SIG16_NIR16"},
    {LidarProfile::RNG15_RFL8_NIR8, "RNG15_RFL8_NIR8"},
    {LidarProfile::RNG19_RFL8_SIG16_NIR16_DUAL, "RNG19_RFL8_SIG16_NIR16_DUAL"},
    {LidarProfile::RNG15_RFL8_NIR8_DUAL, "RNG15_RFL8_NIR8_DUAL"},
    {LidarProfile::FUSA_RNG15_RFL8_NIR8_DUAL, "FUSA_RNG15_RFL8_NIR8_DUAL"},
};

// Reads typed values out of one JSON document, naming the file and the key path in errors.
class Reader {
 public:
  Reader(const json& root, std::string where) : root_(root), where_(std::move(where)) {}

  const json* find(const std::string& section, const std::string& key) const {
    const json* obj = &root_;
    if (!section.empty()) {
      auto s = root_.find(section);
      if (s == root_.end() || !s->is_object()) return nullptr;
      obj = &*s;
    }
    auto it = obj->find(key);
    return it == obj->end() || it->is_null() ? nullptr : &*it;
  }
  const json& require(const std::string& section, const std::string& key) const {
    const json* v = find(section, key);
    if (!v) throw InputError(where_, "missing key '" + path(section, key) + "'");
    return *v;
  }
  template <typename T>
  T get(const std::string& section, const std::string& key, const T& fallback) const {
    const json* v = find(section, key);
    return v ? as<T>(*v, section, key) : fallback;
  }
  template <typename T>
  T need(const std::string& section, const std::string& key) const {
    return as<T>(require(section, key), section, key);
  }
  template <typename T>
  T as(const json& v, const std::string& section, const std::string& key) const {
    try {
      if constexpr (std::is_same_v<T, std::string>) {
        if (v.is_number_integer()) return std::to_string(v.get<long long>());
        if (!v.is_string()) throw std::invalid_argument("a string");
      } else if constexpr (std::is_arithmetic_v<T>) {
        if (!v.is_number()) throw std::invalid_argument("a number");
      }
      return v.get<T>();
    } catch (const std::exception& e) {
      throw InputError(where_, "key '" + path(section, key) + "' has the wrong type (" +
                                   std::string(v.type_name()) + "), expected " + expected<T>());
    }
  }
  const std::string& where() const { return where_; }
  static std::string path(const std::string& section, const std::string& key) {
    return section.empty() ? key : section + "." + key;
  }

 private:
  template <typename T>
  static std::string expected() {
    if constexpr (std::is_same_v<T, std::string>) return "a string";
    else if constexpr (std::is_arithmetic_v<T>) return "a number";
    else return "an array of numbers";
  }
  const json& root_;
  std::string where_;
};

void parse_mode(const std::string& mode, SensorInfo& info, const std::string& where) {
  int w = 0, fps = 0;
  char tail = 0;
  if (std::sscanf(mode.c_str(), "%dx%d%c", &w, &fps, &tail) != 2 || w <= 0 || fps <= 0)
    throw InputError(where, "lidar_mode '" + mode + "' is not of the form <columns>x<fps>");
  info.frames_per_second = fps;
  if (info.columns_per_frame == 0) info.columns_per_frame = w;
}

Mat4Row mat4(const std::vector<double>& v, const std::string& key, const std::string& where) {
  if (v.size() != 16)
    throw InputError(where, "key '" + key + "' has " + std::to_string(v.size()) +
                                " values, expected 16 (row-major 4x4)");
  Mat4Row m;
  std::copy(v.begin(), v.end(), m.begin());
  return m;
}

std::array<int, 2> pair(const std::vector<int>& v, const std::string& key, const std::string& where) {
  if (v.size() != 2)
    throw InputError(where, "key '" + key + "' has " + std::to_string(v.size()) + " values, expected 2");
  return {v[0], v[1]};
}

void check_sizes(const SensorInfo& info, const std::string& where) {
  const auto h = static_cast<std::size_t>(info.pixels_per_column);
  auto expect = [&](std::size_t n, const char* key) {
    if (n != h)
      throw InputError(where, std::string("key '") + key + "' has " + std::to_string(n) +
                                  " values, expected pixels_per_column = " + std::to_string(h));
  };
  if (info.pixels_per_column <= 0 || info.pixels_per_column > 256)
    throw InputError(where, "pixels_per_column = " + std::to_string(info.pixels_per_column) +
                                ", expected 1..256");
  if (info.columns_per_frame <= 0 || info.columns_per_frame > 65536)
    throw InputError(where, "columns_per_frame = " + std::to_string(info.columns_per_frame) +
                                ", expected 1..65536");
  if (info.columns_per_packet <= 0 || info.columns_per_packet > 64 ||
      info.columns_per_packet > info.columns_per_frame)
    throw InputError(where, "columns_per_packet = " + std::to_string(info.columns_per_packet) +
                                ", expected 1..64 and at most columns_per_frame");
  for (int c : info.column_window)
    if (c < 0 || c >= info.columns_per_frame)
      throw InputError(where, "column_window entry " + std::to_string(c) + " outside 0.." +
                                  std::to_string(info.columns_per_frame - 1));
  expect(info.beam_altitude_angles.size(), "beam_altitude_angles");
  expect(info.beam_azimuth_angles.size(), "beam_azimuth_angles");
  expect(info.pixel_shift_by_row.size(), "pixel_shift_by_row");
}

}  // namespace

const char* to_string(LidarProfile profile) {
  for (const auto& p : kProfiles)
    if (p.profile == profile) return p.name;
  return "?";
}

const char* to_string(HeaderType header) { return header == HeaderType::FUSA ? "FUSA" : "STANDARD"; }

LidarProfile parse_lidar_profile(const std::string& name, const std::string& where) {
  std::string known;
  for (const auto& p : kProfiles) {
    if (name == p.name) return p.profile;
    known += known.empty() ? p.name : std::string(", ") + p.name;
  }
  throw InputError(where, "unknown udp_profile_lidar '" + name + "' (supported: " + known + ")");
}

double default_lidar_origin_to_beam_origin_mm(const std::string& prod_line) {
  if (prod_line.rfind("OS-0", 0) == 0) return 27.67;
  if (prod_line.rfind("OS-1", 0) == 0) return 15.806;
  if (prod_line.rfind("OS-2", 0) == 0) return 13.762;
  return 12.163;
}

SensorInfo parse_sensor_info(const std::string& json_text, const std::string& where) {
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::parse_error& e) {
    throw InputError(where, std::string("malformed JSON: ") + e.what());
  }
  if (!root.is_object()) throw InputError(where, "expected a JSON object at top level");
  const Reader r(root, where);
  const bool nested = root.contains("lidar_data_format") || root.contains("sensor_info");
  // Section names of each group of keys in the two layouts.
  const std::string s_info = nested ? "sensor_info" : "";
  const std::string s_beam = nested ? "beam_intrinsics" : "";
  const std::string s_lidar = nested ? "lidar_intrinsics" : "";
  const std::string s_imu = nested ? "imu_intrinsics" : "";
  const std::string s_fmt = nested ? "lidar_data_format" : "data_format";
  const std::string s_cfg = nested ? "config_params" : "";
  if (!root.contains(s_fmt)) throw InputError(where, "missing key '" + s_fmt + "'");

  SensorInfo info;
  info.prod_line = r.get<std::string>(s_info, "prod_line", "");
  info.prod_sn = r.get<std::string>(s_info, "prod_sn", "");
  info.prod_pn = r.get<std::string>(s_info, "prod_pn", "");
  info.fw_rev = r.get<std::string>(s_info, "build_rev", "");
  info.status = r.get<std::string>(s_info, "status", "");
  info.init_id = r.get<std::uint32_t>(s_info, "initialization_id", 0);

  info.columns_per_frame = r.need<int>(s_fmt, "columns_per_frame");
  info.pixels_per_column = r.need<int>(s_fmt, "pixels_per_column");
  info.columns_per_packet = r.get<int>(s_fmt, "columns_per_packet", 16);
  info.column_window = pair(r.get<std::vector<int>>(s_fmt, "column_window", {0, info.columns_per_frame - 1}),
                            Reader::path(s_fmt, "column_window"), where);
  info.pixel_shift_by_row = r.need<std::vector<int>>(s_fmt, "pixel_shift_by_row");
  info.udp_profile_lidar =
      parse_lidar_profile(r.get<std::string>(s_fmt, "udp_profile_lidar", "LEGACY"), where);
  info.udp_profile_imu = r.get<std::string>(s_fmt, "udp_profile_imu", "LEGACY");
  const bool fusa_profile = info.udp_profile_lidar == LidarProfile::FUSA_RNG15_RFL8_NIR8_DUAL;
  const std::string header = r.get<std::string>(s_fmt, "header_type", fusa_profile ? "FUSA" : "STANDARD");
  if (header == "FUSA") info.header_type = HeaderType::FUSA;
  else if (header == "STANDARD") info.header_type = HeaderType::STANDARD;
  else throw InputError(where, "unknown header_type '" + header + "', expected STANDARD or FUSA");
  info.imu_measurements_per_packet =
      r.get<int>(nested ? "imu_data_format" : "", "imu_measurements_per_packet", 0);

  info.lidar_mode = r.need<std::string>(s_cfg, "lidar_mode");
  parse_mode(info.lidar_mode, info, where);
  if (nested && root.contains("lidar_data_format") && root["lidar_data_format"].contains("fps"))
    info.frames_per_second = r.need<double>(s_fmt, "fps");
  info.udp_port_lidar = r.get<int>(s_cfg, "udp_port_lidar", 7502);
  info.udp_port_imu = r.get<int>(s_cfg, "udp_port_imu", 7503);
  info.udp_dest = r.get<std::string>(s_cfg, "udp_dest", "");
  info.timestamp_mode = r.get<std::string>(s_cfg, "timestamp_mode", "TIME_FROM_INTERNAL_OSC");
  info.azimuth_window = pair(r.get<std::vector<int>>(s_cfg, "azimuth_window", {0, 360000}),
                             Reader::path(s_cfg, "azimuth_window"), where);

  info.beam_altitude_angles = r.need<std::vector<double>>(s_beam, "beam_altitude_angles");
  info.beam_azimuth_angles = r.need<std::vector<double>>(s_beam, "beam_azimuth_angles");
  const double default_offset = default_lidar_origin_to_beam_origin_mm(info.prod_line);
  info.lidar_origin_to_beam_origin_mm = r.get<double>(s_beam, "lidar_origin_to_beam_origin_mm", default_offset);
  if (r.find(s_beam, "beam_to_lidar_transform")) {
    info.beam_to_lidar_transform = mat4(r.need<std::vector<double>>(s_beam, "beam_to_lidar_transform"),
                                        Reader::path(s_beam, "beam_to_lidar_transform"), where);
  } else {
    info.beam_to_lidar_transform = kIdentity4;
    info.beam_to_lidar_transform[3] = info.lidar_origin_to_beam_origin_mm;
  }
  info.lidar_to_sensor_transform = mat4(r.need<std::vector<double>>(s_lidar, "lidar_to_sensor_transform"),
                                        Reader::path(s_lidar, "lidar_to_sensor_transform"), where);
  if (r.find(s_imu, "imu_to_sensor_transform"))
    info.imu_to_sensor_transform = mat4(r.need<std::vector<double>>(s_imu, "imu_to_sensor_transform"),
                                        Reader::path(s_imu, "imu_to_sensor_transform"), where);
  check_sizes(info, where);
  return info;
}

SensorInfo read_sensor_info(const std::filesystem::path& path) {
  return parse_sensor_info(read_text_file(path), path.string());
}

std::string to_json(const SensorInfo& info) {
  json j;
  json prod_sn = info.prod_sn;
  if (!info.prod_sn.empty() && info.prod_sn.find_first_not_of("0123456789") == std::string::npos)
    prod_sn = std::stoull(info.prod_sn);
  j["sensor_info"] = {{"prod_line", info.prod_line}, {"prod_sn", prod_sn},
                      {"prod_pn", info.prod_pn},     {"build_rev", info.fw_rev},
                      {"status", info.status},       {"initialization_id", info.init_id}};
  j["beam_intrinsics"] = {{"beam_altitude_angles", info.beam_altitude_angles},
                          {"beam_azimuth_angles", info.beam_azimuth_angles},
                          {"lidar_origin_to_beam_origin_mm", info.lidar_origin_to_beam_origin_mm},
                          {"beam_to_lidar_transform", info.beam_to_lidar_transform}};
  j["lidar_intrinsics"] = {{"lidar_to_sensor_transform", info.lidar_to_sensor_transform}};
  j["imu_intrinsics"] = {{"imu_to_sensor_transform", info.imu_to_sensor_transform}};
  j["lidar_data_format"] = {{"columns_per_frame", info.columns_per_frame},
                            {"columns_per_packet", info.columns_per_packet},
                            {"pixels_per_column", info.pixels_per_column},
                            {"column_window", info.column_window},
                            {"pixel_shift_by_row", info.pixel_shift_by_row},
                            {"udp_profile_lidar", to_string(info.udp_profile_lidar)},
                            {"udp_profile_imu", info.udp_profile_imu},
                            {"header_type", to_string(info.header_type)},
                            {"fps", info.frames_per_second}};
  j["imu_data_format"] = {{"imu_measurements_per_packet", info.imu_measurements_per_packet}};
  j["config_params"] = {{"lidar_mode", info.lidar_mode},
                        {"udp_port_lidar", info.udp_port_lidar},
                        {"udp_port_imu", info.udp_port_imu},
                        {"udp_dest", info.udp_dest},
                        {"timestamp_mode", info.timestamp_mode},
                        {"azimuth_window", info.azimuth_window},
                        {"columns_per_packet", info.columns_per_packet},
                        {"udp_profile_lidar", to_string(info.udp_profile_lidar)}};
  return j.dump(2) + "\n";
}

}  // namespace galibr::drivers::ouster
