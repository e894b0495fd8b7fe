#include "drivers/ouster/xyz_lut.hpp"

#include <cmath>

namespace galibr::drivers::ouster {

XyzLut::XyzLut(const SensorInfo& info) : rows_(info.pixels_per_column), columns_(info.columns_per_frame) {
  const std::size_t n = static_cast<std::size_t>(rows_) * columns_;
  direction_.resize(3 * n);
  origin_.resize(3 * n);
  const auto& B = info.beam_to_lidar_transform;
  const auto& T = info.lidar_to_sensor_transform;
  const double beam_x = B[3], beam_z = B[11];  // [0][3], [2][3] in mm
  const double n_radial = beam_z == 0 ? beam_x : std::sqrt(beam_x * beam_x + beam_z * beam_z);
  const double two_pi = 2.0 * M_PI;
  for (int u = 0; u < rows_; ++u) {
    const double phi = info.beam_altitude_angles[u] * M_PI / 180.0;
    const double theta_a = -info.beam_azimuth_angles[u] * M_PI / 180.0;
    for (int m = 0; m < columns_; ++m) {
      const double theta_e = two_pi - m * two_pi / columns_;
      const double d[3] = {std::cos(theta_e + theta_a) * std::cos(phi), std::sin(theta_e + theta_a) * std::cos(phi),
                           std::sin(phi)};
      const double o[3] = {std::cos(theta_e) * beam_x - d[0] * n_radial, std::sin(theta_e) * beam_x - d[1] * n_radial,
                           -d[2] * n_radial + beam_z};
      const std::size_t i = 3 * (static_cast<std::size_t>(u) * columns_ + m);
      for (int r = 0; r < 3; ++r) {
        const double dir = T[4 * r] * d[0] + T[4 * r + 1] * d[1] + T[4 * r + 2] * d[2];
        const double off = T[4 * r] * o[0] + T[4 * r + 1] * o[1] + T[4 * r + 2] * o[2] + T[4 * r + 3];
        direction_[i + r] = static_cast<float>(dir);
        origin_[i + r] = static_cast<float>(0.001 * off);
      }
    }
  }
}

Eigen::Vector3f XyzLut::direction(int row, int column) const {
  const std::size_t i = 3 * (static_cast<std::size_t>(row) * columns_ + column);
  return {direction_[i], direction_[i + 1], direction_[i + 2]};
}

Eigen::Vector3f XyzLut::origin(int row, int column) const {
  const std::size_t i = 3 * (static_cast<std::size_t>(row) * columns_ + column);
  return {origin_[i], origin_[i + 1], origin_[i + 2]};
}

Eigen::Vector3f XyzLut::point(int row, int column, std::uint32_t range_mm) const {
  return origin(row, column) + (0.001f * static_cast<float>(range_mm)) * direction(row, column);
}

}  // namespace galibr::drivers::ouster
