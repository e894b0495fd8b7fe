#pragma once
// SO(3)/SE(3) helpers: exp/log maps, roll-pitch-yaw, and the paper's error metric.
#include "core/types.hpp"

namespace galibr::geometry {

using Vec6 = Eigen::Matrix<double, 6, 1>;

Mat3 skew(const Vec3& v);
Mat3 so3_exp(const Vec3& omega);
Vec3 so3_log(const Mat3& R);
// Twist ordering: [rho (translation part), phi (rotation part)]; T = exp(xi).
Isometry3 se3_exp(const Vec6& xi);
Vec6 se3_log(const Isometry3& T);

// Roll (about x), pitch (about y), yaw (about z) with R = Rz(yaw) * Ry(pitch) * Rx(roll).
Vec3 rotation_to_rpy(const Mat3& R);
Mat3 rpy_to_rotation(const Vec3& rpy);

// Re-orthonormalises a nearly-rotation matrix (SVD projection onto SO(3)).
Mat3 nearest_rotation(const Mat3& M);

// The paper's calibration error: E = T_est * T_gt^-1; per-axis translation (m) of E and
// roll/pitch/yaw (rad) of E's rotation.
struct ExtrinsicError {
  Vec3 translation = Vec3::Zero();
  Vec3 rpy = Vec3::Zero();
};
ExtrinsicError extrinsic_error(const Isometry3& T_est, const Isometry3& T_gt);
// The same error seen from the LiDAR: E_l = T_gt^-1 * T_est (LiDAR axes: x forward, y left, z up),
// so z is the height error and roll/pitch are the tilts about the forward and left axes — the axes
// the paper's GP-init discussion uses ("z, roll and pitch"). Same rotation angle as extrinsic_error.
ExtrinsicError extrinsic_error_lidar_axes(const Isometry3& T_est, const Isometry3& T_gt);

constexpr double kPi = 3.14159265358979323846;
constexpr double deg2rad(double d) { return d * kPi / 180.0; }
constexpr double rad2deg(double r) { return r * 180.0 / kPi; }

}  // namespace galibr::geometry
