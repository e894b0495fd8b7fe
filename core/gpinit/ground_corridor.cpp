#include "core/gpinit/ground_corridor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace galibr::gpinit {

namespace {

// Squared distance of x to the segment [a, b] (all already projected across the up axis).
double segment_distance2(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double L2 = ab.squaredNorm();
  const double u = L2 > 1e-12 ? std::clamp((x - a).dot(ab) / L2, 0.0, 1.0) : 0.0;
  return (x - (a + u * ab)).squaredNorm();
}

}  // namespace

std::vector<Vec3> corridor_points(const std::vector<Vec3>& points, const std::vector<Vec3>& path, const Vec3& forward,
                                  const Vec3& up_in, const GroundCorridorConfig& c) {
  if (!c.enabled) return points;
  const Vec3 up = up_in.normalized();
  auto flat = [&](const Vec3& v) { return Vec3(v - v.dot(up) * up); };
  std::vector<Vec3> poly;
  poly.reserve(path.size() + 2);
  poly.push_back(Vec3::Zero());
  for (const auto& p : path) {
    const Vec3 q = flat(p);
    if ((q - poly.back()).norm() > 1e-6) poly.push_back(q);
  }
  // Straight extension beyond the last known pose, along the chord over the path's last
  // extension_chord_m (a stopping vehicle's last steps are millimetres in noisy directions), or
  // along `forward` when the path is shorter than that.
  Vec3 dir = flat(forward);
  for (std::size_t k = poly.size() - 1; k-- > 0;)
    if ((poly.back() - poly[k]).norm() >= c.extension_chord_m) {
      dir = poly.back() - poly[k];
      break;
    }
  double reach = 0;
  for (const auto& p : points)
    if (p.allFinite()) reach = std::max(reach, flat(p).norm());
  if (dir.norm() > 1e-9 && reach > 0) poly.push_back(poly.back() + dir.normalized() * (reach + c.half_width_m));
  const double w2 = c.half_width_m * c.half_width_m;
  std::vector<Vec3> out;
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    const Vec3 x = flat(p);
    double best = std::numeric_limits<double>::infinity();
    if (poly.size() == 1) best = x.squaredNorm();
    for (std::size_t i = 0; i + 1 < poly.size() && best > w2; ++i) best = std::min(best, segment_distance2(x, poly[i], poly[i + 1]));
    if (best <= w2) out.push_back(p);
  }
  return out;
}

}  // namespace galibr::gpinit
