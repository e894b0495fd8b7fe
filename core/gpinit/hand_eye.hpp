#pragma once
// Hand-eye constraints between the LiDAR's and the camera's motions over the same intervals.
// With T_c_l fixed, a LiDAR motion (R_l, p_l) and the camera motion (R_c, p_c) over one interval
// (each expressed in its own frame at the interval start) satisfy
//   R_c = R_c_l R_l R_c_l^T                         (rotation axes map by R_c_l)
//   sigma R_l_c p_c = (R_l - I) t_l_c + p_l          (t_l_c: camera origin in the LiDAR frame)
// where sigma corrects the camera (SfM) scale. The second line is linear in [t_l_c, sigma]; the
// lever arm is observable only along the range of (R_l - I), i.e. when the robot turns.
#include "core/gpinit/wahba.hpp"
#include "core/types.hpp"

#include <vector>

namespace galibr::gpinit {

struct RelativeMotion {
  Mat3 R_l = Mat3::Identity();  // LiDAR motion k -> k+1 in LiDAR frame k
  Vec3 p_l = Vec3::Zero();
  Mat3 R_c = Mat3::Identity();  // camera motion k -> k+1 in camera frame k (metric)
  Vec3 p_c = Vec3::Zero();
};

// Rotation-axis pairs (from = LiDAR axis, to = camera axis) of motions turning more than
// `min_angle_rad` in both sensors; sigma = `axis_sigma_rad_at_1rad` / angle.
std::vector<DirectionPair> rotation_axis_pairs(const std::vector<RelativeMotion>& motions,
                                               double min_angle_rad, double axis_sigma_rad_at_1rad);

// Motion-direction pair of one motion with the lever-arm term removed:
// from = (R_l - I) t_l_c + p_l, to = p_c.
DirectionPair motion_direction_pair(const RelativeMotion& motion, const Vec3& t_lidar_camera, double sigma_rad);

// Appends the 3 rows [A | b] of one motion for the unknowns x = [t_l_c (3), sigma].
void lever_arm_rows(const RelativeMotion& motion, const Mat3& R_camera_lidar, Eigen::Matrix<double, 3, 4>* A,
                    Vec3* b);

// Largest rotation angle of the LiDAR motions (rad).
double max_rotation_angle(const std::vector<RelativeMotion>& motions);

}  // namespace galibr::gpinit
