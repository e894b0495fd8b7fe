#include "drivers/kitti/kitti_velodyne.hpp"

#include "drivers/io/text_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace galibr::drivers {

namespace {
// Fraction of the sweep at which a point at this azimuth was measured: the HDL-64 starts and ends
// behind the car (azimuth ±π) and turns clockwise seen from above, so the front (0) is mid-sweep.
double sweep_fraction(double azimuth) {
  constexpr double kInvTwoPi = 0.15915494309189535;
  const double frac = 0.5 - azimuth * kInvTwoPi;
  if (frac < 0) return 0;
  if (frac >= 1) return std::nextafter(1.0, 0.0);
  return frac;
}
}  // namespace

float kitti_point_time(float x, float y, double period_s) {
  return static_cast<float>(sweep_fraction(std::atan2(static_cast<double>(y), static_cast<double>(x))) * period_s);
}

LidarScan read_kitti_velodyne(const std::filesystem::path& path, std::int64_t stamp_ns,
                              double period_s) {
  LidarScan scan;
  read_kitti_velodyne(path, stamp_ns, period_s, scan);
  return scan;
}

void read_kitti_velodyne(const std::filesystem::path& path, std::int64_t stamp_ns, double period_s,
                         LidarScan& scan) {
  thread_local std::vector<std::uint8_t> bytes;  // reused: no new pages per scan
  read_file_into(path, bytes);
  if (bytes.size() % 16 != 0)
    throw InputError(path.string(), "size " + std::to_string(bytes.size()) +
                                        " bytes is not a multiple of 16 (expected float32 x, y, z, "
                                        "reflectance per point)");
  const std::size_t n = bytes.size() / 16;
  scan.frame_id = 0;
  scan.missing_packets = 0;
  scan.stamp_ns = stamp_ns;
  scan.rings = kHdl64Rings;
  scan.columns = kHdl64Columns;
  scan.points.resize(n);
  // Laser blocks: within one laser the azimuth sweeps once around; a new laser starts where the
  // azimuth, having wrapped through the rear, crosses zero again from the right to the left.
  int ring = 0;
  bool wrapped = false;
  float prev_az = 0;
  for (std::size_t i = 0; i < n; ++i) {
    float v[4];
    std::memcpy(v, bytes.data() + 16 * i, sizeof v);
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
      throw InputError(path.string(), "point " + std::to_string(i) + " is not finite");
    // Double atan2 on purpose: single precision (1 ulp ~ 1e-8 s of the sweep) moved KITTI's GP-init
    // height by 3 mm through discrete choices downstream; keep the reader's output reproducible.
    const double azimuth = std::atan2(static_cast<double>(v[1]), static_cast<double>(v[0]));  // once per point
    const auto az = static_cast<float>(azimuth);
    if (i > 0) {
      if (az - prev_az < -3.14159f) wrapped = true;
      else if (wrapped && prev_az < 0 && az >= 0) {
        wrapped = false;
        if (ring < kHdl64Rings - 1) ++ring;
      }
    }
    prev_az = az;
    LidarPoint& p = scan.points[i];
    p.x = v[0];
    p.y = v[1];
    p.z = v[2];
    p.intensity = v[3];
    const double frac = sweep_fraction(azimuth);
    p.time_s = static_cast<float>(frac * period_s);
    p.ring = static_cast<std::uint16_t>(ring);
    p.column = static_cast<std::uint16_t>(std::min(kHdl64Columns - 1, static_cast<int>(frac * kHdl64Columns)));
  }
}

}  // namespace galibr::drivers
