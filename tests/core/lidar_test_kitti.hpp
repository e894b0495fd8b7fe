#pragma once
// Test-only access to the shared KITTI drive: velodyne .bin scans with per-point times derived from the
// azimuth (the sweep starts behind the car and turns clockwise, 10 Hz nominal) and the KISS-ICP
// reference poses. Tests skip when ../shared/data is absent.
#include "core/types.hpp"
#include "tests/test_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace galibr::test {

inline const char* kKittiVelodyne = "kitti_raw_2011_09_26/2011_09_26/sfnd_sync/velodyne_points/data";
inline const char* kKittiReference = "kitti_raw_2011_09_26/reference_poses_kiss_icp.txt";

inline LidarScan load_kitti_bin(const std::filesystem::path& file, std::uint32_t frame_id, double period = 0.1) {
  LidarScan scan;
  scan.frame_id = frame_id;
  scan.stamp_ns = static_cast<std::int64_t>(frame_id) * static_cast<std::int64_t>(period * 1e9);
  std::ifstream in(file, std::ios::binary);
  in.seekg(0, std::ios::end);
  const auto bytes = static_cast<std::size_t>(in.tellg());
  in.seekg(0);
  std::vector<float> v(bytes / sizeof(float));
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(float)));
  const double pi = 3.14159265358979323846;
  for (std::size_t i = 0; i + 3 < v.size(); i += 4) {
    LidarPoint p;
    p.x = v[i];
    p.y = v[i + 1];
    p.z = v[i + 2];
    p.intensity = v[i + 3];
    const double yaw = -std::atan2(static_cast<double>(p.y), static_cast<double>(p.x));
    p.time_s = static_cast<float>(period * 0.5 * (yaw / pi + 1.0));
    scan.points.push_back(p);
  }
  return scan;
}

inline std::vector<std::filesystem::path> kitti_scan_files() {
  std::vector<std::filesystem::path> files;
  const auto dir = shared_data() / kKittiVelodyne;
  if (!std::filesystem::exists(dir)) return files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".bin") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

inline std::vector<Isometry3> load_kitti_pose_file(const std::filesystem::path& file) {
  std::vector<Isometry3> poses;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    Isometry3 T = Isometry3::Identity();
    double m[12];
    int k = 0;
    while (k < 12 && ss >> m[k]) ++k;
    if (k != 12) continue;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) T.matrix()(r, c) = m[r * 4 + c];
    poses.push_back(T);
  }
  return poses;
}

}  // namespace galibr::test
