#pragma once
// KITTI Velodyne HDL-64E scans: *.bin files of float32 (x, y, z, reflectance), little-endian.
//
// Per-point time convention (KITTI raw devkit: the cameras are triggered when the lasers face
// forward; a revolution starts and ends facing backward; the HDL-64E spins clockwise seen from above,
// i.e. the azimuth atan2(y, x) decreases with time):
//   time_s = period * (0.5 - atan2(y, x) / (2 pi)),   in [0, period)
// so time 0 is the rear (azimuth +pi, just left of straight back), period/2 straight ahead (the
// camera instant), period the rear again from the right. The scan's stamp_ns (time of its first
// column) is therefore the forward-facing (camera) stamp minus period/2. The file's point order is
// laser by laser and is not time order. Rings are recovered from the per-laser blocks of the file.
#include "core/types.hpp"

#include <filesystem>

namespace galibr::drivers {

constexpr int kHdl64Rings = 64;
// Columns are the time bins column = floor(time_s / period * kHdl64Columns) (about one firing each).
constexpr int kHdl64Columns = 2048;

// Reads one scan; InputError naming the file when unreadable or its size is not a multiple of 16.
// `stamp_ns` is the scan start (see above), `period_s` the rotation period used for time_s.
LidarScan read_kitti_velodyne(const std::filesystem::path& path, std::int64_t stamp_ns,
                              double period_s);
// The same into `scan`, reusing its point memory (and a per-thread file buffer).
void read_kitti_velodyne(const std::filesystem::path& path, std::int64_t stamp_ns, double period_s,
                         LidarScan& scan);

// The time convention above, for one point.
float kitti_point_time(float x, float y, double period_s);

}  // namespace galibr::drivers
