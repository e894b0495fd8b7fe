#pragma once
// LidarFrame (staggered, native fields) -> core galibr::LidarScan (points in the sensor frame).
#include "core/types.hpp"
#include "drivers/ouster/lidar_frame.hpp"
#include "drivers/ouster/sensor_info.hpp"
#include "drivers/ouster/xyz_lut.hpp"

namespace galibr::drivers::ouster {

struct ScanConversionConfig {
  float min_range_m = 0.0f;   // returns closer than this are dropped (range 0 = no return, always dropped)
  bool second_return = false;  // use RANGE2/REFLECTIVITY2 (dual profiles) instead of the strongest return
};

// stamp_ns = earliest timestamp among received columns; each point's time_s is its column's
// timestamp minus stamp_ns; ring = row; column = destaggered column; intensity = reflectivity
// (or signal when the profile has no reflectivity); missing_packets from the assembler.
// Columns that were never received contribute no points.
galibr::LidarScan to_lidar_scan(const LidarFrame& frame, const SensorInfo& info, const XyzLut& lut,
                                const ScanConversionConfig& config = {});

// The same conversion into an existing scan without allocating (the live receive path): points
// beyond scan.points.capacity() are dropped and counted in the return value.
std::size_t fill_lidar_scan(const LidarFrame& frame, const SensorInfo& info, const XyzLut& lut,
                            galibr::LidarScan& scan, const ScanConversionConfig& config = {});

}  // namespace galibr::drivers::ouster
