#pragma once
// Plain data shared by every stage of the method. Conventions (DESIGN.md):
//  - T_a_b maps a point from frame b into frame a: x_a = T_a_b * x_b.
//  - LiDAR frame x forward, y left, z up; camera frame x right, y down, z forward.
//  - SI units; timestamps are int64 nanoseconds on one monotonic clock (the LiDAR's).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace galibr {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Isometry3 = Eigen::Isometry3d;

// One LiDAR return in the sensor frame.
struct LidarPoint {
  float x = 0, y = 0, z = 0;
  float intensity = 0;   // reflectivity / signal, sensor-specific scale
  float time_s = 0;      // seconds since the scan's stamp_ns (>= 0), for deskew
  std::uint16_t ring = 0;    // beam (row) index
  std::uint16_t column = 0;  // measurement (column) index, destaggered
};

// One full sweep. Points are in the LiDAR frame at their own measurement time (not deskewed).
struct LidarScan {
  std::int64_t stamp_ns = 0;  // time of the first column
  std::uint32_t frame_id = 0;
  std::vector<LidarPoint> points;
  int rings = 0;    // 0 when unknown
  int columns = 0;  // 0 when unknown
  std::uint32_t missing_packets = 0;  // packets the assembler expected but never saw
};

// Pinhole intrinsics with optional distortion (OpenCV ordering k1 k2 p1 p2 k3).
struct CameraIntrinsics {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::string distortion_model = "plumb_bob";
  std::vector<double> distortion;  // empty = none
  Mat3 K() const {
    Mat3 k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
};

// One camera image on the LiDAR clock. `image` is 8-bit gray or BGR.
struct CameraFrame {
  std::int64_t stamp_ns = 0;
  std::uint32_t index = 0;
  cv::Mat image;
};

}  // namespace galibr
