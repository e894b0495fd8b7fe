#include "core/sim/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace galibr::sim {

GroundSample ground_truth(const World& world, const Isometry3& T_world_lidar, double radius) {
  const Vec3 o = T_world_lidar.translation();
  const Terrain& terrain = world.terrain();
  // Least squares z = a + b x + c y on a polar grid around the LiDAR's xy.
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Vec3 Atb = Vec3::Zero();
  const int rings = 12, spokes = 36;
  for (int r = 0; r <= rings; ++r) {
    const double rr = radius * r / rings;
    const int ns = r == 0 ? 1 : spokes;
    for (int s = 0; s < ns; ++s) {
      const double a = 2 * 3.14159265358979323846 * s / ns;
      const double dx = rr * std::cos(a), dy = rr * std::sin(a);
      const double z = terrain.height(o.x() + dx, o.y() + dy);
      const Vec3 row(1, dx, dy);
      AtA += row * row.transpose();
      Atb += row * z;
    }
  }
  const Vec3 abc = AtA.ldlt().solve(Atb);
  GroundSample g;
  g.normal_world = Vec3(-abc.y(), -abc.z(), 1).normalized();
  g.normal_lidar = T_world_lidar.linear().transpose() * g.normal_world;
  const Hit h = world.raycast_terrain(o, -g.normal_world, 0.0, 100.0);
  g.height = h.valid() ? h.t : std::numeric_limits<double>::quiet_NaN();
  const Vec3& n = g.normal_lidar;
  g.pitch = -std::asin(std::clamp(n.x(), -1.0, 1.0));
  g.roll = std::atan2(n.y(), n.z());
  return g;
}

}  // namespace galibr::sim
