// Ouster IMU packets: LEGACY (48 B) and ACCEL32_GYRO32_NMEA decoding into SI units in the sensor
// frame, malformed packets rejected with a reason, and the real captures' IMU streams reading as a
// sensor at rest (|accel| close to one g, small rates, increasing stamps).
#include "drivers/io/pcap_reader.hpp"
#include "drivers/ouster/imu_packet.hpp"
#include "drivers/ouster/ouster_pcap_source.hpp"
#include "drivers/ouster/sensor_info.hpp"
#include "tests/test_process.hpp"
#include "tests/test_support.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <vector>

using namespace galibr;
using namespace galibr::drivers::ouster;
using ::testing::HasSubstr;

namespace {

const char* kDir = "ouster_pcaps/pcaps";

template <typename T>
void put(std::vector<std::uint8_t>& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
}

void put3(std::vector<std::uint8_t>& b, std::size_t at, float x, float y, float z) {
  put(b, at, x);
  put(b, at + 4, y);
  put(b, at + 8, z);
}

SensorInfo legacy_info() {
  SensorInfo info;
  info.udp_profile_imu = "LEGACY";
  return info;
}

SensorInfo nmea_info(int n) {
  SensorInfo info;
  info.udp_profile_imu = "ACCEL32_GYRO32_NMEA";
  info.imu_measurements_per_packet = n;
  return info;
}

}  // namespace

TEST(OusterImu, LegacyPacketDecodesToSiUnits) {
  std::vector<std::uint8_t> p(48, 0);
  put<std::uint64_t>(p, 0, 1000);
  put<std::uint64_t>(p, 8, 2000);  // accel_ts
  put<std::uint64_t>(p, 16, 3000);
  put3(p, 24, 0.0f, 0.0f, 1.0f);    // 1 g up
  put3(p, 36, 10.0f, 0.0f, -5.0f);  // deg/s
  ImuPacketDecoder dec(legacy_info());
  std::array<ImuSample, 1> out;
  const char* err = nullptr;
  ASSERT_EQ(dec.decode(p.data(), p.size(), out, &err), 1);
  EXPECT_EQ(out[0].stamp_ns, 2000);
  EXPECT_NEAR(out[0].accel_mps2.z(), kStandardGravity, 1e-9);
  EXPECT_NEAR(out[0].gyro_radps.x(), 10.0 * M_PI / 180.0, 1e-6);
  EXPECT_NEAR(out[0].gyro_radps.z(), -5.0 * M_PI / 180.0, 1e-6);
}

TEST(OusterImu, ImuToSensorRotationIsApplied) {
  SensorInfo info = legacy_info();
  info.imu_to_sensor_transform = {0, -1, 0, 5, 1, 0, 0, 6, 0, 0, 1, 7, 0, 0, 0, 1};  // 90° about z, mm offset
  std::vector<std::uint8_t> p(48, 0);
  put3(p, 24, 1.0f, 0.0f, 0.0f);
  ImuPacketDecoder dec(info);
  std::array<ImuSample, 1> out;
  const char* err = nullptr;
  ASSERT_EQ(dec.decode(p.data(), p.size(), out, &err), 1);
  EXPECT_NEAR(out[0].accel_mps2.x(), 0.0, 1e-9);
  EXPECT_NEAR(out[0].accel_mps2.y(), kStandardGravity, 1e-9);  // the lever arm is not added
}

TEST(OusterImu, MalformedPacketsAreRejectedWithAReason) {
  ImuPacketDecoder legacy(legacy_info());
  std::array<ImuSample, 8> out;
  const char* err = nullptr;
  std::vector<std::uint8_t> short_packet(47, 0);
  EXPECT_EQ(legacy.decode(short_packet.data(), short_packet.size(), out, &err), -1);
  EXPECT_THAT(err, HasSubstr("48 bytes"));
  std::vector<std::uint8_t> nan_packet(48, 0);
  put3(nan_packet, 24, NAN, 0.0f, 0.0f);
  EXPECT_EQ(legacy.decode(nan_packet.data(), nan_packet.size(), out, &err), -1);
  EXPECT_THAT(err, HasSubstr("non-finite"));

  ImuPacketDecoder nmea(nmea_info(2));
  ASSERT_EQ(nmea.packet_bytes(), 32u + 100u + 72u + 32u);
  std::vector<std::uint8_t> p(nmea.packet_bytes(), 0);
  put<std::uint16_t>(p, 0, 1);  // a lidar packet type
  EXPECT_EQ(nmea.decode(p.data(), p.size(), out, &err), -1);
  EXPECT_THAT(err, HasSubstr("packet_type"));
}

TEST(OusterImu, NmeaPacketSkipsInvalidMeasurements) {
  ImuPacketDecoder dec(nmea_info(3));
  std::vector<std::uint8_t> p(dec.packet_bytes(), 0);
  put<std::uint16_t>(p, 0, 2);
  for (int k = 0; k < 3; ++k) {
    const std::size_t m = 132 + 36 * static_cast<std::size_t>(k);
    put<std::uint64_t>(p, m, 100 + static_cast<std::uint64_t>(k));
    put<std::uint16_t>(p, m + 10, k == 1 ? 0 : 1);  // the middle one is flagged invalid
    put3(p, m + 12, 0.0f, 0.0f, 9.8f + 0.1f * static_cast<float>(k));  // this profile is SI: m/s²
    put3(p, m + 24, 0.0f, 0.5f, 0.0f);                                  // rad/s
  }
  std::array<ImuSample, 3> out;
  const char* err = nullptr;
  ASSERT_EQ(dec.decode(p.data(), p.size(), out, &err), 2);
  EXPECT_EQ(out[0].stamp_ns, 100);
  EXPECT_EQ(out[1].stamp_ns, 102);
  EXPECT_NEAR(out[1].accel_mps2.z(), 10.0, 1e-5);
  EXPECT_NEAR(out[1].gyro_radps.y(), 0.5, 1e-6);
}

// The real LEGACY captures: every IMU packet decodes, and the sensor reads as being at rest.
TEST(OusterImu, RealLegacyCapturesReadAsOneG) {
  GALIBR_REQUIRE_SHARED(kDir);
  for (const char* name : {"OS-0-128-U1_v2.3.0_1024x10", "OS-2-128-U1_v2.3.0_1024x10", "OS-1-64_1024x10_fw20"}) {
    const auto dir = test::shared_data() / kDir;
    const auto meta = dir / (std::string(name) + ".json");
    if (!std::filesystem::exists(meta)) continue;
    OusterPcapSource src(dir / (std::string(name) + ".pcap"), meta);
    std::vector<ImuSample> samples;
    while (src.next_frame()) {
      auto s = src.take_imu_samples();
      samples.insert(samples.end(), s.begin(), s.end());
    }
    auto s = src.take_imu_samples();
    samples.insert(samples.end(), s.begin(), s.end());
    SCOPED_TRACE(name);
    EXPECT_EQ(src.stats().imu_bad_packets, 0u) << src.imu_first_error();
    ASSERT_GE(samples.size(), 5u);
    EXPECT_EQ(samples.size(), src.stats().imu_packets);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      EXPECT_NEAR(samples[i].accel_mps2.norm(), kStandardGravity, 0.1 * kStandardGravity);
      EXPECT_LT(samples[i].gyro_radps.norm(), 0.2);
      if (i > 0) {
        EXPECT_GT(samples[i].stamp_ns, samples[i - 1].stamp_ns);
      }
    }
  }
}

// The ACCEL32_GYRO32_NMEA capture (IMU and zone packets, no lidar packets): decoded datagram by
// datagram from the IMU port of its metadata.
TEST(OusterImu, RealNmeaCaptureDecodes) {
  GALIBR_REQUIRE_SHARED(kDir);
  const auto dir = test::shared_data() / kDir;
  // Its lidar profile (…_ZONE16) is not one the lidar decoder supports (read_sensor_info rejects
  // it, rightly); the IMU fields are all this test needs, so the lidar profile is swapped first.
  std::string json = test::slurp(dir / "imu_zm_no_lidar_0.json");
  for (std::size_t at; (at = json.find("RNG19_RFL8_SIG16_NIR16_ZONE16")) != std::string::npos;)
    json.replace(at, 29, "RNG19_RFL8_SIG16_NIR16");
  const auto tmp = test::temp_dir("imu_nmea");
  std::ofstream(tmp / "meta.json") << json;
  const SensorInfo info = read_sensor_info(tmp / "meta.json");
  ASSERT_EQ(info.udp_profile_imu, "ACCEL32_GYRO32_NMEA");
  const ImuPacketDecoder dec(info);
  drivers::PcapReader reader(dir / "imu_zm_no_lidar.pcap");
  std::vector<ImuSample> buf(dec.samples_per_packet());
  int packets = 0, samples = 0;
  std::int64_t last = 0;
  while (auto d = reader.next()) {
    if (d->dst_port != info.udp_port_imu) continue;
    const char* err = nullptr;
    const int n = dec.decode(d->payload.data(), d->payload.size(), buf, &err);
    ASSERT_GE(n, 0) << "datagram " << d->record << ": " << err;
    ++packets;
    for (int k = 0; k < n; ++k) {
      const ImuSample& s = buf[static_cast<std::size_t>(k)];
      EXPECT_NEAR(s.accel_mps2.norm(), kStandardGravity, 0.1 * kStandardGravity);
      EXPECT_LT(s.gyro_radps.norm(), 0.1);
      EXPECT_GT(s.stamp_ns, last);
      last = s.stamp_ns;
      ++samples;
    }
  }
  EXPECT_GT(packets, 0);
  EXPECT_GT(samples, packets);  // several measurements per packet
}
