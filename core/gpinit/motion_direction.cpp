#include "core/gpinit/motion_direction.hpp"

namespace galibr::gpinit {

Vec3 mean_motion_direction(const std::vector<PathPose>& path, std::size_t i, double half_span_s) {
  if (i >= path.size()) return Vec3::Zero();
  const PathPose& p = path[i];
  const std::int64_t span = static_cast<std::int64_t>(half_span_s * 1e9);
  std::size_t lo = i, hi = i;
  while (lo > 0 && path[lo - 1].segment == p.segment && p.stamp_ns - path[lo - 1].stamp_ns <= span) --lo;
  while (hi + 1 < path.size() && path[hi + 1].segment == p.segment && path[hi + 1].stamp_ns - p.stamp_ns <= span) ++hi;
  if (lo == hi && hi + 1 < path.size() && path[hi + 1].segment == p.segment) ++hi;
  if (lo == hi && lo > 0 && path[lo - 1].segment == p.segment) --lo;
  if (lo == hi) return Vec3::Zero();
  const Vec3 chord = path[hi].T_world_sensor.translation() - path[lo].T_world_sensor.translation();
  const Vec3 v = p.T_world_sensor.linear().transpose() * chord;
  return v.norm() > 1e-12 ? Vec3(v.normalized()) : Vec3::Zero();
}

}  // namespace galibr::gpinit
