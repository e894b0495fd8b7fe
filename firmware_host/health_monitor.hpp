#pragma once
// Sensor health for the status messages: rates and drops over the last whole second, liveness
// timeouts, and the LiDAR-camera clock offset estimated from (sensor stamp, host arrival) pairs
// with a per-second lower envelope (the minimum of host - sensor over a window is the least
// delayed sample; camera clock - LiDAR clock = min(host - t_lidar) - min(host - t_camera)).
// Single-threaded (the calibration thread); no allocation.
#include <cstdint>

namespace galibr::firmware {

class WindowMinimum {
 public:
  explicit WindowMinimum(std::int64_t window_ns) : window_ns_(window_ns) {}
  // Returns true when a window closed and a new minimum was published.
  bool add(std::int64_t host_ns, std::int64_t value);
  bool known() const { return have_published_; }
  std::int64_t value() const { return published_; }
  std::int64_t last_change() const { return last_change_; }  // |published - previous published|

 private:
  std::int64_t window_ns_;
  std::int64_t window_start_ = 0;
  bool started_ = false;
  std::int64_t current_ = 0;
  bool have_current_ = false;
  std::int64_t published_ = 0;
  bool have_published_ = false;
  std::int64_t last_change_ = 0;
};

class ClockOffsetEstimator {
 public:
  explicit ClockOffsetEstimator(std::int64_t window_ns = 1'000'000'000) : lidar_(window_ns), camera_(window_ns) {}
  void add_lidar(std::int64_t sensor_ns, std::int64_t host_ns) { lidar_.add(host_ns, host_ns - sensor_ns); }
  void add_camera(std::int64_t sensor_ns, std::int64_t host_ns) { camera_.add(host_ns, host_ns - sensor_ns); }
  bool known() const { return lidar_.known() && camera_.known(); }
  // Camera clock minus LiDAR clock: t_lidar = t_camera - offset_ns().
  std::int64_t offset_ns() const { return lidar_.value() - camera_.value(); }
  std::int64_t jitter_ns() const { return lidar_.last_change() + camera_.last_change(); }

 private:
  WindowMinimum lidar_, camera_;
};

// Items per second and drops per second over the last complete one-second window.
class StreamMonitor {
 public:
  void on_item(std::int64_t host_ns) {
    ++items_;
    last_item_ns_ = host_ns;
    seen_ = true;
  }
  // total_dropped: a monotonically increasing drop counter (ring + source). Call regularly.
  void update(std::int64_t now_ns, std::uint64_t total_dropped);
  bool alive(std::int64_t now_ns, std::int64_t timeout_ns) const {
    return seen_ && now_ns - last_item_ns_ <= timeout_ns;
  }
  double rate_hz() const { return rate_hz_; }
  std::uint64_t dropped_last_second() const { return dropped_last_s_; }

 private:
  std::int64_t window_start_ = 0;
  bool started_ = false;
  std::uint64_t items_ = 0;
  std::uint64_t drop_base_ = 0;
  double rate_hz_ = 0;
  std::uint64_t dropped_last_s_ = 0;
  std::int64_t last_item_ns_ = 0;
  bool seen_ = false;
};

}  // namespace galibr::firmware
