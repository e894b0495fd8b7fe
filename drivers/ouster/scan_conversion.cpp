#include "drivers/ouster/scan_conversion.hpp"

#include "drivers/ouster/destagger.hpp"

#include <limits>
#include <stdexcept>

namespace galibr::drivers::ouster {

std::size_t fill_lidar_scan(const LidarFrame& frame, const SensorInfo& info, const XyzLut& lut,
                            galibr::LidarScan& scan, const ScanConversionConfig& config) {
  const int h = frame.rows, w = frame.columns;
  if (lut.rows() != h || lut.columns() != w || info.pixels_per_column != h || info.columns_per_frame != w)
    throw std::invalid_argument("fill_lidar_scan: frame, metadata and XyzLut sizes differ");
  const auto& range = config.second_return ? frame.range2 : frame.range;
  if (range.empty()) throw std::invalid_argument("fill_lidar_scan: the profile has no second return");
  const auto& refl = config.second_return ? frame.reflectivity2 : frame.reflectivity;
  scan.points.clear();
  scan.frame_id = frame.frame_id;
  scan.rings = h;
  scan.columns = w;
  scan.missing_packets = frame.missing_packets();
  scan.stamp_ns = 0;
  std::uint64_t first = std::numeric_limits<std::uint64_t>::max();
  for (int m = 0; m < w; ++m)
    if (frame.status[static_cast<std::size_t>(m)] != 0 && frame.timestamp[static_cast<std::size_t>(m)] < first)
      first = frame.timestamp[static_cast<std::size_t>(m)];
  if (first == std::numeric_limits<std::uint64_t>::max()) return 0;  // nothing received
  scan.stamp_ns = static_cast<std::int64_t>(first);
  const auto min_mm = static_cast<std::uint32_t>(config.min_range_m * 1000.0f);
  std::size_t dropped = 0;
  for (int u = 0; u < h; ++u) {
    const int shift = info.pixel_shift_by_row[static_cast<std::size_t>(u)];
    for (int m = 0; m < w; ++m) {
      if (frame.status[static_cast<std::size_t>(m)] == 0) continue;
      const std::size_t i = static_cast<std::size_t>(u) * static_cast<std::size_t>(w) + static_cast<std::size_t>(m);
      const std::uint32_t r = range[i];
      if (r == 0 || r < min_mm) continue;
      if (scan.points.size() == scan.points.capacity()) {
        ++dropped;
        continue;
      }
      const Eigen::Vector3f p = lut.point(u, m, r);
      galibr::LidarPoint pt;
      pt.x = p.x();
      pt.y = p.y();
      pt.z = p.z();
      pt.intensity = !refl.empty() ? static_cast<float>(refl[i])
                     : !frame.signal.empty() ? static_cast<float>(frame.signal[i]) : 0.0f;
      pt.time_s = static_cast<float>(static_cast<double>(frame.timestamp[static_cast<std::size_t>(m)] - first) * 1e-9);
      pt.ring = static_cast<std::uint16_t>(u);
      pt.column = static_cast<std::uint16_t>(destaggered_column(m, shift, w));
      scan.points.push_back(pt);
    }
  }
  return dropped;
}

galibr::LidarScan to_lidar_scan(const LidarFrame& frame, const SensorInfo& info, const XyzLut& lut,
                                const ScanConversionConfig& config) {
  galibr::LidarScan scan;
  scan.points.reserve(static_cast<std::size_t>(frame.rows) * static_cast<std::size_t>(frame.columns));
  fill_lidar_scan(frame, info, lut, scan, config);
  return scan;
}

}  // namespace galibr::drivers::ouster
