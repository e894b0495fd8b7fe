#pragma once
// Shared by the GP-init extrinsic tests: a LiDAR->camera extrinsic built from a camera mount
// (rpy from the nominal forward-looking camera, translation of the camera in the LiDAR frame) and
// unit-direction noise.
#include "core/geometry/se3.hpp"
#include "core/gpinit/initial_extrinsic.hpp"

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

// Fills a keyframe's ground observations from its poses (g.T_world_lidar, g.T_world_camera) over the
// flat ground z = 0 of the world: the LiDAR plane (normal noise 0.002 rad, height 1.5 m) and ground
// points 2-25 m ahead, the camera plane (normal noise camera_normal_noise_rad) and ground points 3-15 m
// ahead; hn is the ground's height noise (LiDAR points get 0.3 of it).
inline void add_flat_ground_observations(gpinit::GpKeyframe& g, double camera_normal_noise_rad, std::mt19937& rng,
                                         std::normal_distribution<double>& hn) {
  const Isometry3& T_w_l = g.T_world_lidar;
  const Isometry3 T_l_w = T_w_l.inverse();
  g.lidar_plane_ok = true;
  g.n_l = perturb(T_l_w.linear() * Vec3::UnitZ(), 0.002, rng);
  g.d_l = 1.5;
  for (double gx = 2; gx < 25; gx += 0.7)
    for (double gy = -6; gy < 6; gy += 0.7) {
      const Vec3 pw = T_w_l * Vec3(gx, gy, 0);
      g.lidar_ground.push_back(T_l_w * Vec3(pw.x(), pw.y(), hn(rng) * 0.3));
    }
  const Isometry3 T_c_w = g.T_world_camera.inverse();
  g.camera_plane_ok = true;
  g.n_c = perturb(T_c_w.linear() * Vec3::UnitZ(), camera_normal_noise_rad, rng);
  g.d_c = g.T_world_camera.translation().z();
  for (double gz = 3; gz < 15; gz += 1.0)
    for (double gy = -3; gy < 3; gy += 1.0) {
      const Vec3 pw = g.T_world_camera * Vec3(0, 0, gz) + Vec3(0, gy, 0);
      g.camera_ground.push_back(T_c_w * Vec3(pw.x(), pw.y(), hn(rng)));
    }
}

}  // namespace galibr::test
