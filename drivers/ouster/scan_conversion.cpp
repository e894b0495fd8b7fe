#include "drivers/ouster/scan_conversion.hpp"

#include "drivers/ouster/destagger.hpp"

#include <limits>
#include <stdexcept>

namespace galibr::drivers::ouster {

galibr::LidarScan to_lidar_scan(const LidarFrame& frame, const SensorInfo& info, const XyzLut& lut,
                                const ScanConversionConfig& config) {
  const int h = frame.rows, w = frame.columns;
  if (lut.rows() != h || lut.columns() != w || info.pixels_per_column != h || info.columns_per_frame != w)
    throw std::invalid_argument("to_lidar_scan: frame, metadata and XyzLut sizes differ");
  const auto& range = config.second_return ? frame.range2 : frame.range;
  if (range.empty()) throw std::invalid_argument("to_lidar_scan: the profile has no second return");
  const auto& refl = config.second_return ? frame.reflectivity2 : frame.reflectivity;

  galibr::LidarScan scan;
  scan.frame_id = frame.frame_id;
  scan.rings = h;
  scan.columns = w;
  scan.missing_packets = frame.missing_packets();
  std::vector<bool> received(static_cast<std::size_t>(w));
  std::uint64_t first = std::numeric_limits<std::uint64_t>::max();
  for (int m = 0; m < w; ++m) {
    received[m] = frame.status[m] != 0;
    if (received[m] && frame.timestamp[m] < first) first = frame.timestamp[m];
  }
  if (first == std::numeric_limits<std::uint64_t>::max()) return scan;  // nothing received
  scan.stamp_ns = static_cast<std::int64_t>(first);
  const auto min_mm = static_cast<std::uint32_t>(config.min_range_m * 1000.0f);
  scan.points.reserve(static_cast<std::size_t>(h) * w);
  for (int u = 0; u < h; ++u) {
    const int shift = info.pixel_shift_by_row[static_cast<std::size_t>(u)];
    for (int m = 0; m < w; ++m) {
      if (!received[m]) continue;
      const std::size_t i = static_cast<std::size_t>(u) * w + m;
      const std::uint32_t r = range[i];
      if (r == 0 || r < min_mm) continue;
      const Eigen::Vector3f p = lut.point(u, m, r);
      galibr::LidarPoint pt;
      pt.x = p.x();
      pt.y = p.y();
      pt.z = p.z();
      pt.intensity = !refl.empty() ? static_cast<float>(refl[i]) : !frame.signal.empty() ? static_cast<float>(frame.signal[i]) : 0.0f;
      pt.time_s = static_cast<float>(static_cast<double>(frame.timestamp[m] - first) * 1e-9);
      pt.ring = static_cast<std::uint16_t>(u);
      pt.column = static_cast<std::uint16_t>(destaggered_column(m, shift, w));
      scan.points.push_back(pt);
    }
  }
  return scan;
}

}  // namespace galibr::drivers::ouster
