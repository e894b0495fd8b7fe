#include "tools/galibr/lib/sim_writer.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/io/png_encoder.hpp"
#include "drivers/io/text_file.hpp"


#include <cstdio>
#include <cstring>

namespace galibr::tools {
namespace fs = std::filesystem;

namespace {
std::string seconds_lines(const std::vector<std::int64_t>& stamps, std::int64_t t0) {
  std::string out;
  char buf[64];
  for (std::int64_t ns : stamps) {
    const std::int64_t d = ns - t0;
    std::snprintf(buf, sizeof buf, "%lld.%09lld\n", static_cast<long long>(d / 1000000000),
                  static_cast<long long>(d % 1000000000));
    out += buf;
  }
  return out;
}
}  // namespace

void write_kitti_static(const fs::path& dir, const sim::Scenario& s) {
  fs::create_directories(dir / "velodyne");
  fs::create_directories(dir / "image_2");
  const CameraIntrinsics& k = s.camera.intrinsics;
  std::string calib;
  char buf[512];
  for (int i = 0; i < 4; ++i) {
    std::snprintf(buf, sizeof buf, "P%d: %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e\n", i,
                  k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0);
    calib += buf;
  }
  drivers::write_file_atomic(dir / "calib.txt", calib);
  // KITTI odometry's times.txt holds the camera instants, when the LiDAR faces forward; the readers
  // put each scan's start half a period earlier, which is the simulated scan stamp.
  drivers::write_file_atomic(dir / "times.txt", seconds_lines(s.image_stamps_ns, s.scan_stamps_ns.front()));
}

std::string kitti_scan_bytes(const sim::SimScan& scan, const sim::LidarRays& rays, const PointFn& point) {
  std::string bytes;
  bytes.reserve(scan.range_mm.size() * 16);
  for (int m = 0; m < scan.columns; ++m)
    for (int u = 0; u < scan.rows; ++u) {
      const std::size_t k = rays.index(u, m);
      if (scan.range_mm[k] == 0) continue;
      const Eigen::Vector3f p = point ? point(u, m, scan.range_mm[k])
                                    : sim::lidar_point(rays, u, m, scan.range_mm[k]).cast<float>();
      const float v[4] = {p.x(), p.y(), p.z(), static_cast<float>(scan.reflectivity[k] / 255.0)};
      char raw[16];
      std::memcpy(raw, v, sizeof raw);
      bytes.append(raw, sizeof raw);
    }
  return bytes;
}

void write_png(const fs::path& path, const cv::Mat& image) { drivers::write_png_file(path, image, 1); }

}  // namespace galibr::tools
