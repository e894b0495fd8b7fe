#include "core/gpinit/hand_eye.hpp"

#include "core/geometry/se3.hpp"

#include <algorithm>

namespace galibr::gpinit {

std::vector<DirectionPair> rotation_axis_pairs(const std::vector<RelativeMotion>& motions,
                                               double min_angle_rad, double sigma_at_1rad) {
  std::vector<DirectionPair> out;
  for (const auto& m : motions) {
    const Vec3 wl = geometry::so3_log(m.R_l), wc = geometry::so3_log(m.R_c);
    const double a = std::min(wl.norm(), wc.norm());
    if (a < min_angle_rad) continue;
    out.push_back(DirectionPair{wl.normalized(), wc.normalized(), sigma_at_1rad / a});
  }
  return out;
}

DirectionPair motion_direction_pair(const RelativeMotion& m, const Vec3& t_l_c, double sigma_rad) {
  return DirectionPair{((m.R_l - Mat3::Identity()) * t_l_c + m.p_l).normalized(), m.p_c.normalized(), sigma_rad};
}

void lever_arm_rows(const RelativeMotion& m, const Mat3& R_c_l, Eigen::Matrix<double, 3, 4>* A, Vec3* b) {
  A->leftCols<3>() = m.R_l - Mat3::Identity();
  A->col(3) = -(R_c_l.transpose() * m.p_c);
  *b = -m.p_l;
}

double max_rotation_angle(const std::vector<RelativeMotion>& motions) {
  double a = 0;
  for (const auto& m : motions) a = std::max(a, geometry::so3_log(m.R_l).norm());
  return a;
}

}  // namespace galibr::gpinit
