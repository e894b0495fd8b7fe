#include "core/sim/extrinsic.hpp"

#include "core/sim/rng.hpp"

namespace galibr::sim {

Isometry3 nominal_T_lidar_camera(const Vec3& position, double tilt, double pan, double roll) {
  Mat3 R_forward;  // columns: camera x, y, z axes in the LiDAR frame
  R_forward.col(0) = -Vec3::UnitY();
  R_forward.col(1) = -Vec3::UnitZ();
  R_forward.col(2) = Vec3::UnitX();
  // Pan about LiDAR z, then tilt down about the camera x axis, then roll about the optical axis.
  const Mat3 R = Eigen::AngleAxisd(pan, Vec3::UnitZ()).toRotationMatrix() * R_forward *
                 Eigen::AngleAxisd(-tilt, Vec3::UnitX()).toRotationMatrix() *
                 Eigen::AngleAxisd(roll, Vec3::UnitZ()).toRotationMatrix();
  Isometry3 T = Isometry3::Identity();
  T.linear() = R;
  T.translation() = position;
  return T;
}

Isometry3 draw_extrinsic(const MountConfig& m, std::uint64_t seed) {
  Rng rng(stream_id(seed, 0xE7));
  Vec3 p;
  for (int k = 0; k < 3; ++k) p[k] = m.position[k] + rng.uniform(-1, 1) * m.position_range[k];
  const double tilt = m.tilt + rng.uniform(-1, 1) * m.tilt_range;
  const double pan = m.pan + rng.uniform(-1, 1) * m.pan_range;
  const double roll = m.roll + rng.uniform(-1, 1) * m.roll_range;
  return nominal_T_lidar_camera(p, tilt, pan, roll).inverse();
}

}  // namespace galibr::sim
