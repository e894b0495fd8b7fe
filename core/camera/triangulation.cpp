#include "core/camera/triangulation.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace galibr::camera {

Eigen::Vector2d reprojection_residual(const Isometry3& T_cam_world, const Vec3& X_world,
                                      const Eigen::Vector2d& xy) {
  const Vec3 Xc = T_cam_world * X_world;
  if (Xc.z() <= 1e-9) return Eigen::Vector2d(1e3, 1e3);
  return Eigen::Vector2d(Xc.x() / Xc.z() - xy.x(), Xc.y() / Xc.z() - xy.y());
}

TriangulationResult triangulate(const std::vector<Isometry3>& T_cam_world,
                                const std::vector<Eigen::Vector2d>& xy) {
  TriangulationResult out;
  const std::size_t n = T_cam_world.size();
  if (n < 2 || xy.size() != n) return out;
  Eigen::MatrixXd A(2 * n, 4);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix<double, 3, 4> P = T_cam_world[i].matrix().topRows<3>();
    A.row(2 * i) = xy[i].x() * P.row(2) - P.row(0);
    A.row(2 * i + 1) = xy[i].y() * P.row(2) - P.row(1);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (std::abs(h(3)) < 1e-12) return out;
  out.X_world = h.head<3>() / h(3);
  std::vector<Vec3> rays;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 Xc = T_cam_world[i] * out.X_world;
    if (Xc.z() <= 0) return out;
    out.max_error_norm = std::max(out.max_error_norm, reprojection_residual(T_cam_world[i], out.X_world, xy[i]).norm());
    const Vec3 center = T_cam_world[i].inverse().translation();
    rays.push_back((out.X_world - center).normalized());
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      out.max_angle_rad = std::max(out.max_angle_rad, std::acos(std::clamp(rays[i].dot(rays[j]), -1.0, 1.0)));
  out.ok = out.X_world.allFinite();
  return out;
}

}  // namespace galibr::camera
