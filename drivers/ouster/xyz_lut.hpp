#pragma once
// Per-pixel rays of an Ouster sensor, exactly as ouster-sdk's make_xyz_lut: for row u and
// STAGGERED column m (= measurement_id), a point at range r (metres) is
//     p_sensor = origin(u, m) + r * direction(u, m)
// in the sensor frame (lidar_to_sensor_transform applied, beam-origin offset included), metres.
// The simulator uses the same rays to ray-cast, so encode -> decode -> XYZ is consistent.
#include "drivers/ouster/sensor_info.hpp"

#include <Eigen/Core>

#include <vector>

namespace galibr::drivers::ouster {

class XyzLut {
 public:
  XyzLut() = default;
  explicit XyzLut(const SensorInfo& info);

  int rows() const { return rows_; }
  int columns() const { return columns_; }
  // Unit ray direction and ray origin (m) of pixel (row, staggered column), sensor frame.
  Eigen::Vector3f direction(int row, int column) const;
  Eigen::Vector3f origin(int row, int column) const;
  // Point of a return at `range_mm` millimetres (the unit of LidarFrame::range).
  Eigen::Vector3f point(int row, int column, std::uint32_t range_mm) const;

 private:
  int rows_ = 0, columns_ = 0;
  std::vector<float> direction_;  // 3 per pixel, row-major [row][column][xyz]
  std::vector<float> origin_;     // 3 per pixel
};

}  // namespace galibr::drivers::ouster
