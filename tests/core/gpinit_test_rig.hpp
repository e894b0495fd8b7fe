#pragma once
// Shared by the GP-init extrinsic tests: a LiDAR->camera extrinsic built from a camera mount
// (rpy from the nominal forward-looking camera, translation of the camera in the LiDAR frame) and
// unit-direction noise.
#include "core/geometry/se3.hpp"

#include <random>

namespace galibr::test {

// T_camera_lidar for a camera looking along the LiDAR's +x, turned by rpy_deg (LiDAR axes) and
// mounted at t_l_c (LiDAR frame).
inline Isometry3 make_T_camera_lidar(const Vec3& rpy_deg, const Vec3& t_l_c) {
  Mat3 R_l_c0;
  R_l_c0.col(0) = -Vec3::UnitY();
  R_l_c0.col(1) = -Vec3::UnitZ();
  R_l_c0.col(2) = Vec3::UnitX();
  Isometry3 T_l_c = Isometry3::Identity();
  T_l_c.linear() = geometry::rpy_to_rotation(rpy_deg * geometry::kPi / 180) * R_l_c0;
  T_l_c.translation() = t_l_c;
  return T_l_c.inverse();
}

// d plus isotropic Gaussian noise of sigma per axis, renormalised.
inline Vec3 perturb(const Vec3& d, double sigma, std::mt19937& rng) {
  std::normal_distribution<double> n(0, sigma);
  return (d + Vec3(n(rng), n(rng), n(rng))).normalized();
}

}  // namespace galibr::test
