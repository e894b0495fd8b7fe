#pragma once
// Estimates the offset between the LiDAR clock (packet column timestamps) and host
// CLOCK_MONOTONIC from (sensor_ns, host_receive_ns) pairs, so host-stamped data (V4L2 frames) can
// be put on the LiDAR clock:  t_lidar = t_host - offset.
// Every packet's host_rx - sensor_ts = true offset + a non-negative delay (network, IP
// reassembly, the receive batch). The lower envelope removes the delay: the minimum of
// host - sensor is kept per window of `window_ns` sensor time, and the estimate is the minimum
// over the last `windows` windows (bounded memory; follows oscillator skew of tens of ppm with a
// lag of at most windows x window_ns). Allocation-free after construction.
#include <array>
#include <cstdint>

namespace galibr::drivers::ouster {

class UdpClockOffset {
 public:
  static constexpr int kMaxWindows = 16;
  explicit UdpClockOffset(std::int64_t window_ns = 1'000'000'000, int windows = 8);

  void observe(std::int64_t sensor_ns, std::int64_t host_ns);
  void reset();  // e.g. when the sensor's init_id changes
  bool valid() const { return count_ > 0; }
  std::int64_t offset_ns() const;  // host - sensor (lower envelope); 0 when !valid()
  std::int64_t host_to_lidar(std::int64_t host_ns) const { return host_ns - offset_ns(); }
  std::uint64_t samples() const { return samples_; }

 private:
  std::int64_t window_ns_;
  int windows_;
  std::array<std::int64_t, kMaxWindows> minima_{};
  int count_ = 0;   // windows filled (<= windows_)
  int head_ = 0;    // index of the current window
  std::int64_t window_start_ = 0;
  std::uint64_t samples_ = 0;
};

}  // namespace galibr::drivers::ouster
