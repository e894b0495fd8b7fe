#include "core/geometry/se3.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace galibr::geometry {

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Mat3 so3_exp(const Vec3& omega) {
  const double theta = omega.norm();
  const Mat3 W = skew(omega);
  if (theta < 1e-10) return Mat3::Identity() + W + 0.5 * W * W;
  return Mat3::Identity() + std::sin(theta) / theta * W +
         (1.0 - std::cos(theta)) / (theta * theta) * W * W;
}

Vec3 so3_log(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  Vec3 v = aa.angle() * aa.axis();
  if (!v.allFinite()) v.setZero();
  return v;
}

namespace {
// Left Jacobian of SO(3) and its inverse.
Mat3 left_jacobian(const Vec3& phi) {
  const double theta = phi.norm();
  const Mat3 W = skew(phi);
  if (theta < 1e-8) return Mat3::Identity() + 0.5 * W;
  return Mat3::Identity() + (1.0 - std::cos(theta)) / (theta * theta) * W +
         (theta - std::sin(theta)) / (theta * theta * theta) * W * W;
}
}  // namespace

Isometry3 se3_exp(const Vec6& xi) {
  const Vec3 rho = xi.head<3>();
  const Vec3 phi = xi.tail<3>();
  Isometry3 T = Isometry3::Identity();
  T.linear() = so3_exp(phi);
  T.translation() = left_jacobian(phi) * rho;
  return T;
}

Vec6 se3_log(const Isometry3& T) {
  const Vec3 phi = so3_log(T.linear());
  Vec6 xi;
  xi.head<3>() = left_jacobian(phi).inverse() * T.translation();
  xi.tail<3>() = phi;
  return xi;
}

Vec3 rotation_to_rpy(const Mat3& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

Mat3 rpy_to_rotation(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Mat3 nearest_rotation(const Mat3& M) {
  Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

ExtrinsicError extrinsic_error(const Isometry3& T_est, const Isometry3& T_gt) {
  const Isometry3 E = T_est * T_gt.inverse();
  ExtrinsicError err;
  err.translation = E.translation();
  err.rpy = rotation_to_rpy(E.linear());
  return err;
}

ExtrinsicError extrinsic_error_lidar_axes(const Isometry3& T_est, const Isometry3& T_gt) {
  const Isometry3 E = T_gt.inverse() * T_est;
  ExtrinsicError err;
  err.translation = E.translation();
  err.rpy = rotation_to_rpy(E.linear());
  return err;
}

}  // namespace galibr::geometry
