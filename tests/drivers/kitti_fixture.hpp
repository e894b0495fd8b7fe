#pragma once
// Small synthetic KITTI odometry folder for reader tests (64x48 gray images, 4-point scans).
#include "drivers/io/text_file.hpp"

#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace galibr::test {

inline void write_kitti_odometry(const std::filesystem::path& dir, int frames, bool with_tr) {
  namespace fs = std::filesystem;
  fs::create_directories(dir / "velodyne");
  fs::create_directories(dir / "image_0");
  std::string calib =
      "P0: 50 0 32 5 0 50 24 0 0 0 1 0\n"
      "P1: 50 0 32 -20 0 50 24 0 0 0 1 0\n";
  if (with_tr) calib += "Tr: 0 -1 0 0.01 0 0 -1 -0.02 1 0 0 -0.03\n";
  drivers::write_file_atomic(dir / "calib.txt", calib);
  std::string times;
  for (int i = 0; i < frames; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d", i);
    const float pts[16] = {10, 0, 0, 0.5f, 0, 10, 0, 0.1f, -10, 0.01f, 0, 0.2f, 0, -10, -1, 0.3f};
    drivers::write_file_atomic(dir / "velodyne" / (std::string(name) + ".bin"),
                               std::string(reinterpret_cast<const char*>(pts), sizeof pts));
    cv::Mat img(48, 64, CV_8UC1, cv::Scalar(40 + 10 * i));
    cv::imwrite((dir / "image_0" / (std::string(name) + ".png")).string(), img);
    times += std::to_string(0.003 + 0.1 * i) + "\n";
  }
  drivers::write_file_atomic(dir / "times.txt", times);
}

}  // namespace galibr::test
