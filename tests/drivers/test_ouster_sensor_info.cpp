// Metadata JSON: both layouts from real sensors, to_json round trip, and bad input.
#include "drivers/io/input_error.hpp"
#include "drivers/io/text_file.hpp"
#include "drivers/ouster/sensor_info.hpp"
#include "tests/test_support.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using namespace galibr::drivers::ouster;
using galibr::drivers::InputError;
using ::testing::HasSubstr;

namespace {
const char* kPcaps = "ouster_pcaps/pcaps";

std::string message_of(const std::string& text, const std::string& where) {
  try {
    parse_sensor_info(text, where);
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

SensorInfo small_info() {
  SensorInfo s;
  s.prod_line = "OS-0-128";
  s.prod_sn = "122150000150";
  s.fw_rev = "v2.3.0";
  s.init_id = 5431292;
  s.columns_per_frame = 512;
  s.columns_per_packet = 16;
  s.pixels_per_column = 4;
  s.column_window = {370, 85};
  s.pixel_shift_by_row = {12, 4, -4, -12};
  s.udp_profile_lidar = LidarProfile::RNG19_RFL8_SIG16_NIR16_DUAL;
  s.lidar_mode = "512x20";
  s.frames_per_second = 20;
  s.udp_port_lidar = 7702;
  s.udp_port_imu = 7703;
  s.beam_altitude_angles = {20.5, 7.25, -7.5, -21.0};
  s.beam_azimuth_angles = {4.2, 1.4, -1.4, -4.2};
  s.lidar_origin_to_beam_origin_mm = 27.67;
  s.beam_to_lidar_transform[3] = 27.67;
  s.lidar_to_sensor_transform = {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1};
  return s;
}
}  // namespace

TEST(OusterSensorInfo, ParsesLegacyFlatLayout) {
  GALIBR_REQUIRE_SHARED(std::string(kPcaps) + "/OS-0-128-U1_v2.3.0_1024x10.json");
  const auto path = galibr::test::shared_data() / kPcaps / "OS-0-128-U1_v2.3.0_1024x10.json";
  const SensorInfo s = read_sensor_info(path);
  EXPECT_EQ(s.prod_line, "OS-0-128");
  EXPECT_EQ(s.prod_sn, "122150000150");
  EXPECT_EQ(s.init_id, 5431292u);
  EXPECT_EQ(s.columns_per_frame, 1024);
  EXPECT_EQ(s.pixels_per_column, 128);
  EXPECT_EQ(s.udp_profile_lidar, LidarProfile::RNG15_RFL8_NIR8);
  EXPECT_EQ(s.pixel_shift_by_row.at(0), 64);
  EXPECT_DOUBLE_EQ(s.beam_altitude_angles.at(0), 45.75);
  EXPECT_DOUBLE_EQ(s.lidar_origin_to_beam_origin_mm, 27.67);
  // No beam_to_lidar_transform in the legacy file: built from the beam-origin offset.
  EXPECT_DOUBLE_EQ(s.beam_to_lidar_transform[3], 27.67);
  EXPECT_DOUBLE_EQ(s.lidar_to_sensor_transform[0], -1.0);
  EXPECT_DOUBLE_EQ(s.frames_per_second, 10.0);
}

TEST(OusterSensorInfo, LegacyWithoutProfileIsLegacyWithDefaultPorts) {
  GALIBR_REQUIRE_SHARED(std::string(kPcaps) + "/OS-1-32-G_v2.1.1_1024x10.json");
  const SensorInfo s = read_sensor_info(galibr::test::shared_data() / kPcaps / "OS-1-32-G_v2.1.1_1024x10.json");
  EXPECT_EQ(s.udp_profile_lidar, LidarProfile::LEGACY);
  EXPECT_EQ(s.udp_port_lidar, 7502);
  EXPECT_EQ(s.init_id, 0u);
  EXPECT_EQ(s.pixels_per_column, 32);
}

TEST(OusterSensorInfo, ParsesNestedLayoutWithFusaHeader) {
  GALIBR_REQUIRE_SHARED(std::string(kPcaps) + "/OS-1-128_767798045_1024x10_20230712_120049.json");
  const SensorInfo s =
      read_sensor_info(galibr::test::shared_data() / kPcaps / "OS-1-128_767798045_1024x10_20230712_120049.json");
  EXPECT_EQ(s.udp_profile_lidar, LidarProfile::FUSA_RNG15_RFL8_NIR8_DUAL);
  EXPECT_EQ(s.header_type, HeaderType::FUSA);  // implied by the profile: no header_type key
  EXPECT_EQ(s.init_id, 390076u);
  EXPECT_EQ(s.prod_sn, "122246000293");
  EXPECT_DOUBLE_EQ(s.lidar_origin_to_beam_origin_mm, 16.721);
  EXPECT_EQ(s.pixel_shift_by_row.at(1), 4);
}

TEST(OusterSensorInfo, WindowedNestedLayoutAndPort) {
  GALIBR_REQUIRE_SHARED(std::string(kPcaps) + "/windowed_frame2_0.json");
  const SensorInfo s = read_sensor_info(galibr::test::shared_data() / kPcaps / "windowed_frame2_0.json");
  EXPECT_EQ(s.column_window[0], 370);
  EXPECT_EQ(s.column_window[1], 85);
  EXPECT_EQ(s.udp_port_lidar, 53750);
  EXPECT_EQ(s.columns_per_frame, 512);
}

TEST(OusterSensorInfo, ToJsonRoundTrips) {
  const SensorInfo a = small_info();
  const SensorInfo b = parse_sensor_info(to_json(a), "roundtrip");
  EXPECT_EQ(b.prod_line, a.prod_line);
  EXPECT_EQ(b.prod_sn, a.prod_sn);
  EXPECT_EQ(b.fw_rev, a.fw_rev);
  EXPECT_EQ(b.init_id, a.init_id);
  EXPECT_EQ(b.columns_per_frame, a.columns_per_frame);
  EXPECT_EQ(b.pixels_per_column, a.pixels_per_column);
  EXPECT_EQ(b.column_window, a.column_window);
  EXPECT_EQ(b.pixel_shift_by_row, a.pixel_shift_by_row);
  EXPECT_EQ(b.udp_profile_lidar, a.udp_profile_lidar);
  EXPECT_EQ(b.header_type, a.header_type);
  EXPECT_EQ(b.lidar_mode, a.lidar_mode);
  EXPECT_DOUBLE_EQ(b.frames_per_second, 20.0);
  EXPECT_EQ(b.udp_port_lidar, 7702);
  EXPECT_EQ(b.udp_port_imu, 7703);
  EXPECT_EQ(b.beam_altitude_angles, a.beam_altitude_angles);
  EXPECT_EQ(b.beam_azimuth_angles, a.beam_azimuth_angles);
  EXPECT_EQ(b.beam_to_lidar_transform, a.beam_to_lidar_transform);
  EXPECT_EQ(b.lidar_to_sensor_transform, a.lidar_to_sensor_transform);
  EXPECT_DOUBLE_EQ(b.lidar_origin_to_beam_origin_mm, a.lidar_origin_to_beam_origin_mm);
}

TEST(OusterSensorInfo, RealFileSurvivesToJsonRoundTrip) {
  GALIBR_REQUIRE_SHARED(std::string(kPcaps) + "/OS-0-32-U1_v2.2.0_1024x10.json");
  const SensorInfo a = read_sensor_info(galibr::test::shared_data() / kPcaps / "OS-0-32-U1_v2.2.0_1024x10.json");
  const SensorInfo b = parse_sensor_info(to_json(a), "roundtrip");
  EXPECT_EQ(b.beam_altitude_angles, a.beam_altitude_angles);
  EXPECT_EQ(b.pixel_shift_by_row, a.pixel_shift_by_row);
  EXPECT_EQ(b.udp_profile_lidar, LidarProfile::RNG19_RFL8_SIG16_NIR16_DUAL);
  EXPECT_EQ(b.init_id, 9599938u);
}

TEST(OusterSensorInfo, MalformedJsonNamesTheFile) {
  const std::string msg = message_of("{\"sensor_info\": {", "broken.json");
  EXPECT_THAT(msg, HasSubstr("broken.json"));
  EXPECT_THAT(msg, HasSubstr("malformed JSON"));
}

TEST(OusterSensorInfo, MissingKeyIsNamed) {
  nlohmann::json j = nlohmann::json::parse(to_json(small_info()));
  j["lidar_data_format"].erase("pixel_shift_by_row");
  const std::string msg = message_of(j.dump(), "lidar.json");
  EXPECT_THAT(msg, HasSubstr("lidar.json"));
  EXPECT_THAT(msg, HasSubstr("missing key 'lidar_data_format.pixel_shift_by_row'"));
}

TEST(OusterSensorInfo, WrongTypeAndSizeAreNamed) {
  nlohmann::json j = nlohmann::json::parse(to_json(small_info()));
  j["lidar_data_format"]["columns_per_frame"] = "many";
  EXPECT_THAT(message_of(j.dump(), "x.json"), HasSubstr("'lidar_data_format.columns_per_frame' has the wrong type"));
  j = nlohmann::json::parse(to_json(small_info()));
  j["beam_intrinsics"]["beam_altitude_angles"] = {1.0, 2.0};
  EXPECT_THAT(message_of(j.dump(), "x.json"), HasSubstr("'beam_altitude_angles' has 2 values, expected pixels_per_column = 4"));
}

TEST(OusterSensorInfo, UnknownProfileOnRealFile) {
  // A newer sensor profile this decoder does not implement: refused with the name in the message.
  GALIBR_REQUIRE_SHARED(std::string(kPcaps) + "/imu_zm_no_lidar_0.json");
  try {
    read_sensor_info(galibr::test::shared_data() / kPcaps / "imu_zm_no_lidar_0.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("imu_zm_no_lidar_0.json"));
    EXPECT_THAT(e.what(), HasSubstr("unknown udp_profile_lidar 'RNG19_RFL8_SIG16_NIR16_ZONE16'"));
  }
}
