#include "firmware_host/health_monitor.hpp"

namespace galibr::firmware {

bool WindowMinimum::add(std::int64_t host_ns, std::int64_t value) {
  bool published = false;
  if (!started_) {
    started_ = true;
    window_start_ = host_ns;
  } else if (host_ns - window_start_ >= window_ns_) {
    if (have_current_) {
      const std::int64_t change = have_published_ ? current_ - published_ : 0;
      last_change_ = change < 0 ? -change : change;
      published_ = current_;
      have_published_ = true;
      published = true;
    }
    have_current_ = false;
    window_start_ = host_ns;
  }
  if (!have_current_ || value < current_) current_ = value;
  have_current_ = true;
  return published;
}

void StreamMonitor::update(std::int64_t now_ns, std::uint64_t total_dropped) {
  if (!started_) {
    started_ = true;
    window_start_ = now_ns;
    drop_base_ = total_dropped;
    items_ = 0;
    return;
  }
  const std::int64_t elapsed = now_ns - window_start_;
  if (elapsed < 1'000'000'000) return;
  rate_hz_ = static_cast<double>(items_) * 1e9 / static_cast<double>(elapsed);
  dropped_last_s_ = total_dropped - drop_base_;
  drop_base_ = total_dropped;
  items_ = 0;
  window_start_ = now_ns;
}

}  // namespace galibr::firmware
