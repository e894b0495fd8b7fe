#pragma once
// Monotonic time helpers (CLOCK_MONOTONIC), int64 nanoseconds.
#include <cstdint>

namespace galibr::rt {

std::int64_t monotonic_ns();
// Sleeps until the given CLOCK_MONOTONIC time (absolute), resuming after signals.
void sleep_until_ns(std::int64_t deadline_ns);

}  // namespace galibr::rt
