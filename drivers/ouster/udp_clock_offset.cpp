#include "drivers/ouster/udp_clock_offset.hpp"

#include <algorithm>

namespace galibr::drivers::ouster {

UdpClockOffset::UdpClockOffset(std::int64_t window_ns, int windows)
    : window_ns_(window_ns > 0 ? window_ns : 1), windows_(std::clamp(windows, 1, kMaxWindows)) {}

void UdpClockOffset::reset() {
  count_ = 0;
  head_ = 0;
  samples_ = 0;
}

void UdpClockOffset::observe(std::int64_t sensor_ns, std::int64_t host_ns) {
  const std::int64_t d = host_ns - sensor_ns;
  ++samples_;
  if (count_ == 0) {
    count_ = 1;
    head_ = 0;
    minima_[0] = d;
    window_start_ = sensor_ns;
    return;
  }
  if (sensor_ns < window_start_ || sensor_ns - window_start_ >= window_ns_) {
    head_ = (head_ + 1) % windows_;
    count_ = std::min(count_ + 1, windows_);
    minima_[static_cast<std::size_t>(head_)] = d;
    window_start_ = sensor_ns;
    return;
  }
  minima_[static_cast<std::size_t>(head_)] = std::min(minima_[static_cast<std::size_t>(head_)], d);
}

std::int64_t UdpClockOffset::offset_ns() const {
  if (count_ == 0) return 0;
  std::int64_t m = minima_[static_cast<std::size_t>(head_)];
  for (int i = 0; i < count_; ++i) {
    const int k = (head_ - i + windows_) % windows_;
    m = std::min(m, minima_[static_cast<std::size_t>(k)]);
  }
  return m;
}

}  // namespace galibr::drivers::ouster
