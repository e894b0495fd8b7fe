#include "rt/periodic_timer.hpp"

#include "rt/monotonic_time.hpp"

namespace galibr::rt {

PeriodicTimer::PeriodicTimer(std::int64_t period_ns, std::int64_t start_ns)
    : period_ns_(period_ns > 0 ? period_ns : 1), next_ns_(start_ns) {}

std::uint32_t PeriodicTimer::wait() {
  next_ns_ += period_ns_;
  sleep_until_ns(next_ns_);
  const std::int64_t late = monotonic_ns() - next_ns_;
  if (late > max_lateness_ns_) max_lateness_ns_ = late;
  std::uint32_t skipped = 0;
  if (late > period_ns_) {
    skipped = static_cast<std::uint32_t>(late / period_ns_);
    next_ns_ += static_cast<std::int64_t>(skipped) * period_ns_;
    overruns_ += skipped;
  }
  return skipped;
}

}  // namespace galibr::rt
