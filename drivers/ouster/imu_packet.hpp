#pragma once
// Ouster IMU packets (reference/ouster_packets.md §5): the 48-byte LEGACY packet (one sample) and
// the ACCEL32_GYRO32_NMEA packet (32 B header, 100 B NMEA block, N × 36 B measurements, 32 B
// footer). Decoding writes into a caller-provided span, so the live path allocates nothing.
// LEGACY carries g and deg/s, ACCEL32_GYRO32_NMEA carries m/s² and rad/s (see imu_packet.cpp).
// Output is SI in the sensor frame: acceleration in m/s² and angular rate in rad/s, rotated from
// the IMU frame by imu_to_sensor_transform (the lever arm is not applied).
#include "core/types.hpp"
#include "drivers/ouster/sensor_info.hpp"

#include <cstddef>
#include <cstdint>
#include <span>

namespace galibr::drivers::ouster {

struct ImuSample {
  std::int64_t stamp_ns = 0;   // accelerometer read time (LEGACY) / measurement time, sensor clock
  Vec3 accel_mps2 = Vec3::Zero();
  Vec3 gyro_radps = Vec3::Zero();
};

constexpr double kStandardGravity = 9.80665;  // m/s² per g

class ImuPacketDecoder {
 public:
  explicit ImuPacketDecoder(const SensorInfo& info);

  bool legacy() const { return legacy_; }
  std::size_t packet_bytes() const { return packet_bytes_; }
  std::size_t samples_per_packet() const { return samples_per_packet_; }

  // Decodes one packet into `out` (capacity >= samples_per_packet()). Returns the number of valid
  // samples written, or -1 with `*error` set to a static message when the packet is malformed
  // (wrong size, wrong packet type, non-finite values). Measurements flagged invalid are skipped.
  int decode(const std::uint8_t* data, std::size_t size, std::span<ImuSample> out, const char** error) const;

 private:
  bool legacy_ = true;
  std::size_t packet_bytes_ = 48;
  std::size_t samples_per_packet_ = 1;
  Mat3 R_sensor_imu_ = Mat3::Identity();
};

}  // namespace galibr::drivers::ouster
