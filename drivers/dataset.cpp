#include "drivers/dataset.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/kitti/kitti_sequence.hpp"
#include "drivers/recording/recording_sequence.hpp"

#include <cstdlib>

namespace galibr::drivers {

const char* to_string(DatasetKind kind) {
  switch (kind) {
    case DatasetKind::kKittiOdometry: return "kitti_odometry";
    case DatasetKind::kKittiRaw: return "kitti_raw";
    case DatasetKind::kRecording: return "recording";
  }
  return "unknown";
}

std::unique_ptr<Sequence> open_sequence(const std::filesystem::path& path, const OpenOptions& options) {
  namespace fs = std::filesystem;
  if (!fs::exists(path)) throw InputError(path.string(), "not found");
  if (!fs::is_directory(path))
    throw InputError(path.string(), "expected a dataset folder (KITTI odometry, KITTI raw drive or recording)");
  if (!(options.nominal_rate_hz > 0)) throw InputError(path.string(), "nominal rate must be positive");
  if (looks_like_recording(path)) return open_recording(path, options);
  if (looks_like_kitti_odometry(path)) return open_kitti_odometry(path, options);
  if (const auto drive = find_kitti_raw_drive(path)) return open_kitti_raw(*drive, options);
  throw InputError(path.string(),
                   "unrecognised layout: expected KITTI odometry (calib.txt + velodyne/), a KITTI raw drive "
                   "(velodyne_points/data/), or a recording (lidar.pcap + lidar.json + camera.yaml + frames/)");
}

std::size_t nearest_scan(const Sequence& sequence, std::int64_t stamp_ns) {
  const std::size_t n = sequence.info().lidar_count;
  if (n == 0) throw InputError(sequence.info().path, "sequence has no LiDAR scan");
  // A scan's stamp is its start; compare with its middle (start + half a rotation).
  const double rate = sequence.info().lidar_rate_hz > 0 ? sequence.info().lidar_rate_hz : 10.0;
  const auto half = static_cast<std::int64_t>(0.5e9 / rate);
  const auto mid_of = [&](std::size_t i) { return sequence.lidar_stamp_ns(i) + half; };
  std::size_t lo = 0, hi = n - 1;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (mid_of(mid) < stamp_ns) lo = mid + 1;
    else hi = mid;
  }
  if (lo > 0 && std::llabs(mid_of(lo - 1) - stamp_ns) <= std::llabs(mid_of(lo) - stamp_ns)) return lo - 1;
  return lo;
}

}  // namespace galibr::drivers
