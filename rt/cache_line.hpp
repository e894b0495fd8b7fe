#pragma once
// Cache-line size used to separate data written by different threads. Pinned to 64 (x86-64,
// most ARMv8 cores) rather than std::hardware_destructive_interference_size, whose value may
// change with compiler flags (GCC warns with -Winterference-size).
#include <cstddef>

namespace galibr::rt {
inline constexpr std::size_t kCacheLine = 64;
}  // namespace galibr::rt
