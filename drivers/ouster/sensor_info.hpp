#pragma once
// Ouster sensor metadata (the lidar.json a sensor serves at /api/v1/sensor/metadata), as a plain
// struct. Both the legacy flat layout (FW 1.x/2.x clients) and the current nested layout
// (sensor_info / beam_intrinsics / lidar_data_format / config_params ...) are read; to_json writes
// the current nested layout, which parse_sensor_info reads back unchanged.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace galibr::drivers::ouster {

// UDP lidar packet layouts (see ../shared/reference/ouster_packets.md §3-4).
enum class LidarProfile {
  LEGACY,
  RNG19_RFL8_SIG16_NIR16,
  RNG15_RFL8_NIR8,
  RNG19_RFL8_SIG16_NIR16_DUAL,
  RNG15_RFL8_NIR8_DUAL,
  FUSA_RNG15_RFL8_NIR8_DUAL,
};
// Packet header layouts of the non-LEGACY profiles.
enum class HeaderType { STANDARD, FUSA };

const char* to_string(LidarProfile profile);
const char* to_string(HeaderType header);
// Throws InputError(where, ...) naming the unknown profile and the known ones.
LidarProfile parse_lidar_profile(const std::string& name, const std::string& where);

using Mat4Row = std::array<double, 16>;  // row-major 4x4, translation in mm (as in the JSON)
constexpr Mat4Row kIdentity4 = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

struct SensorInfo {
  // identity
  std::string prod_line;      // "OS-0-128"
  std::string prod_sn;        // serial number as a decimal string ("122150000150")
  std::string prod_pn;
  std::string fw_rev;         // build_rev, e.g. "v2.3.0"
  std::uint32_t init_id = 0;  // initialization_id (0 = unknown: not checked against packets)
  std::string status;
  // data format
  int columns_per_frame = 0;  // W
  int columns_per_packet = 16;
  int pixels_per_column = 0;  // H
  std::array<int, 2> column_window = {0, 0};  // [first, last] measurement id, may wrap (first > last)
  std::vector<int> pixel_shift_by_row;        // H destagger shifts
  LidarProfile udp_profile_lidar = LidarProfile::LEGACY;
  std::string udp_profile_imu = "LEGACY";
  HeaderType header_type = HeaderType::STANDARD;
  int imu_measurements_per_packet = 0;
  // mode / networking
  std::string lidar_mode;  // "1024x10"
  double frames_per_second = 10.0;  // from lidar_mode
  int udp_port_lidar = 7502;
  int udp_port_imu = 7503;
  std::string udp_dest;
  std::string timestamp_mode = "TIME_FROM_INTERNAL_OSC";
  std::array<int, 2> azimuth_window = {0, 360000};  // millidegrees
  // intrinsics
  std::vector<double> beam_altitude_angles;  // H, degrees, row 0 = top beam
  std::vector<double> beam_azimuth_angles;   // H, degrees
  double lidar_origin_to_beam_origin_mm = 0;
  Mat4Row beam_to_lidar_transform = kIdentity4;   // [0][3] = beam origin radius (mm)
  Mat4Row lidar_to_sensor_transform = kIdentity4;  // mm
  Mat4Row imu_to_sensor_transform = kIdentity4;    // mm
};

// Parses metadata JSON text; `where` names the source (file) in errors. Throws InputError for
// malformed JSON, missing keys, wrong types or inconsistent sizes (e.g. H altitude angles).
SensorInfo parse_sensor_info(const std::string& json_text, const std::string& where);
SensorInfo read_sensor_info(const std::filesystem::path& path);
// Current nested layout; parse_sensor_info(to_json(info)) == info for every field above.
std::string to_json(const SensorInfo& info);

// Beam-origin radius of a product line when the metadata has none (27.67 mm OS-0, 15.806 OS-1,
// 13.762 OS-2, 12.163 otherwise).
double default_lidar_origin_to_beam_origin_mm(const std::string& prod_line);

}  // namespace galibr::drivers::ouster
