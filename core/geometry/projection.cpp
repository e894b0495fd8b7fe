#include "core/geometry/projection.hpp"

namespace galibr::geometry {

std::vector<ProjectedPoint> project_points(const std::vector<LidarPoint>& points, const CameraIntrinsics& K,
                                           const Isometry3& T_camera_lidar, const ProjectionOptions& options) {
  std::vector<ProjectedPoint> out;
  out.reserve(points.size() / 4);
  const Mat3 R = T_camera_lidar.linear();
  const Vec3 t = T_camera_lidar.translation();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const LidarPoint& p = points[i];
    const Vec3 c = R * Vec3(p.x, p.y, p.z) + t;
    if (c.z() < options.min_depth_m || c.z() > options.max_depth_m) continue;
    const double u = K.fx * c.x() / c.z() + K.cx;
    const double v = K.fy * c.y() / c.z() + K.cy;
    if (u < -0.5 || v < -0.5 || u >= K.width - 0.5 || v >= K.height - 0.5) continue;
    out.push_back({static_cast<float>(u), static_cast<float>(v), static_cast<float>(c.z()),
                   static_cast<std::uint32_t>(i)});
  }
  return out;
}

}  // namespace galibr::geometry
