#pragma once
// floor(f) as an int32 for finite floats within the int32 range, the same value as
// static_cast<std::int32_t>(std::floor(f)). Without SSE4.1 (the default x86-64 target) std::floor on
// a float is a longer emulation sequence; per-point voxel keys take three of them per point.
// Truncation rounds toward zero: a negative non-integer f then comes out one too high, which the
// comparison detects ((float)i is exact whenever f is not an integer, since |f| < 2^24 there).
#include <cstdint>

namespace galibr::lidar {

inline std::int32_t floor_to_int(float f) {
  const auto i = static_cast<std::int32_t>(f);
  return i - (static_cast<float>(i) > f ? 1 : 0);
}

}  // namespace galibr::lidar
