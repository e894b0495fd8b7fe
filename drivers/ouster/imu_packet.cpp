#include "drivers/ouster/imu_packet.hpp"

#include "drivers/ouster/packet_format.hpp"

#include <algorithm>
#include <cmath>

namespace galibr::drivers::ouster {

namespace {

Vec3 load_vec3f(const std::uint8_t* p) {
  return {PacketFormat::load<float>(p), PacketFormat::load<float>(p + 4), PacketFormat::load<float>(p + 8)};
}

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr std::size_t kHeaderBytes = 32, kNmeaBytes = 100, kMeasurementBytes = 36, kFooterBytes = 32;

}  // namespace

ImuPacketDecoder::ImuPacketDecoder(const SensorInfo& info) {
  legacy_ = info.udp_profile_imu.empty() || info.udp_profile_imu == "LEGACY";
  if (!legacy_) {
    samples_per_packet_ = static_cast<std::size_t>(std::max(1, info.imu_measurements_per_packet));
    packet_bytes_ = kHeaderBytes + kNmeaBytes + kMeasurementBytes * samples_per_packet_ + kFooterBytes;
  }
  const Mat4Row& m = info.imu_to_sensor_transform;
  R_sensor_imu_ << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
}

int ImuPacketDecoder::decode(const std::uint8_t* data, std::size_t size, std::span<ImuSample> out,
                             const char** error) const {
  if (size != packet_bytes_) {
    *error = legacy_ ? "IMU packet size is not 48 bytes (LEGACY profile)"
                     : "IMU packet size does not match 32 + 100 + 36 x imu_measurements_per_packet + 32";
    return -1;
  }
  if (out.size() < samples_per_packet_) {
    *error = "IMU sample buffer smaller than the samples per packet";
    return -1;
  }
  // Units differ by profile. LEGACY: g and deg/s. ACCEL32_GYRO32_NMEA: already SI — measured on the
  // real capture imu_zm_no_lidar.pcap (at rest |a| reads 9.73–10.06, and the gyro moves in steps of
  // 0.001065 = the 2000 deg/s / 2^15 LSB expressed in rad/s); reference/ouster_packets.md §5.2 says
  // g and deg/s there, which the capture contradicts.
  const double accel_scale = legacy_ ? kStandardGravity : 1.0;
  const double gyro_scale = legacy_ ? kDegToRad : 1.0;
  const auto fill = [&](ImuSample& s, std::uint64_t stamp, const std::uint8_t* accel, const std::uint8_t* gyro) {
    const Vec3 a = load_vec3f(accel), w = load_vec3f(gyro);
    if (!a.allFinite() || !w.allFinite()) return false;
    s.stamp_ns = static_cast<std::int64_t>(stamp);
    s.accel_mps2 = R_sensor_imu_ * (a * accel_scale);
    s.gyro_radps = R_sensor_imu_ * (w * gyro_scale);
    return true;
  };
  if (legacy_) {
    // sys_ts @0, accel_ts @8, gyro_ts @16, accel xyz @24 (g), gyro xyz @36 (deg/s).
    if (!fill(out[0], PacketFormat::load<std::uint64_t>(data + 8), data + 24, data + 36)) {
      *error = "IMU packet holds a non-finite acceleration or angular rate";
      return -1;
    }
    return 1;
  }
  if (PacketFormat::load<std::uint16_t>(data) != 2) {
    *error = "packet_type is not 2 (IMU) in an ACCEL32_GYRO32_NMEA packet";
    return -1;
  }
  int n = 0;
  for (std::size_t k = 0; k < samples_per_packet_; ++k) {
    const std::uint8_t* m = data + kHeaderBytes + kNmeaBytes + kMeasurementBytes * k;
    const std::uint16_t status = PacketFormat::load<std::uint16_t>(m + 10);
    if ((status & 1u) == 0) continue;  // measurement not valid
    if (!fill(out[static_cast<std::size_t>(n)], PacketFormat::load<std::uint64_t>(m), m + 12, m + 24)) {
      *error = "IMU measurement holds a non-finite acceleration or angular rate";
      return -1;
    }
    ++n;
  }
  return n;
}

}  // namespace galibr::drivers::ouster
