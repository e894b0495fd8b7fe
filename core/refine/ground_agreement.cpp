#include "core/refine/ground_agreement.hpp"

#include <algorithm>
#include <cmath>

namespace galibr::refine {

GroundAgreement ground_agreement(const Isometry3& reference, const Isometry3& refined, const Vec3& ground_normal_lidar) {
  const Vec3 n = ground_normal_lidar.normalized();
  // Camera centre in the LiDAR frame: c = -R^T t of T_camera_lidar.
  const Vec3 c_ref = -(reference.linear().transpose() * reference.translation());
  const Vec3 c_new = -(refined.linear().transpose() * refined.translation());
  GroundAgreement g;
  g.height_m = n.dot(c_new - c_ref);
  const Vec3 a = reference.linear() * n, b = refined.linear() * n;
  g.tilt_rad = std::atan2(a.cross(b).norm(), std::clamp(a.dot(b), -1.0, 1.0));
  return g;
}

}  // namespace galibr::refine
