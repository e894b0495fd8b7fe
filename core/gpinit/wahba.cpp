#include "core/gpinit/wahba.hpp"

#include <Eigen/SVD>
#include <Eigen/LU>

#include <cmath>

namespace galibr::gpinit {

double residual_angle(const Mat3& R, const DirectionPair& p) {
  const Vec3 a = (R * p.from).normalized(), b = p.to.normalized();
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

WahbaResult solve_wahba(const std::vector<DirectionPair>& pairs) {
  WahbaResult out;
  if (pairs.size() < 2) return out;
  Mat3 B = Mat3::Zero();
  Mat3 H = Mat3::Zero();
  for (const auto& p : pairs) {
    const double w = 1.0 / (p.sigma_rad * p.sigma_rad);
    const Vec3 a = p.from.normalized(), b = p.to.normalized();
    B += w * b * a.transpose();
    H += w * (Mat3::Identity() - b * b.transpose());
  }
  Eigen::JacobiSVD<Mat3> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  out.R = svd.matrixU() * D * svd.matrixV().transpose();
  // Two non-parallel directions are needed: the second singular value must not vanish.
  const Eigen::Vector3d sv = svd.singularValues();
  if (sv(1) < 1e-9 * sv(0)) return out;
  Eigen::FullPivLU<Mat3> lu(H);
  if (!lu.isInvertible()) return out;
  out.covariance = lu.inverse();
  double s2 = 0;
  for (const auto& p : pairs) s2 += std::pow(residual_angle(out.R, p), 2);
  out.rms_rad = std::sqrt(s2 / pairs.size());
  out.ok = out.R.allFinite();
  return out;
}

}  // namespace galibr::gpinit
