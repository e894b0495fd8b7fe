#pragma once
// Absolute-time periodic loop on CLOCK_MONOTONIC (clock_nanosleep TIMER_ABSTIME): no drift,
// overruns counted and skipped (never caught up with a burst).
#include <cstdint>

namespace galibr::rt {

class PeriodicTimer {
 public:
  PeriodicTimer(std::int64_t period_ns, std::int64_t start_ns);
  // Sleeps until the next deadline (or returns at once if it has passed). Returns the number of
  // whole periods skipped because we were late (0 normally).
  std::uint32_t wait();
  std::int64_t period_ns() const { return period_ns_; }
  std::int64_t next_deadline_ns() const { return next_ns_; }
  std::uint64_t overruns() const { return overruns_; }
  std::int64_t max_lateness_ns() const { return max_lateness_ns_; }

 private:
  std::int64_t period_ns_;
  std::int64_t next_ns_;
  std::uint64_t overruns_ = 0;
  std::int64_t max_lateness_ns_ = 0;
};

}  // namespace galibr::rt
