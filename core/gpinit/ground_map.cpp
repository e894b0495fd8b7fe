#include "core/gpinit/ground_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <tuple>

namespace galibr::gpinit {

void accumulate_ground(std::vector<GpKeyframe>& keyframes, const GroundMapConfig& config) {
  const std::size_t n = keyframes.size();
  if (n == 0 || !(config.cell_m > 0)) return;
  std::vector<std::vector<Vec3>> own(n);
  for (std::size_t k = 0; k < n; ++k) own[k] = keyframes[k].lidar_ground;
  const auto window_ns = static_cast<std::int64_t>(config.window_s * 1e9);
  const double r2 = config.max_range_m * config.max_range_m;
  struct Cell {
    std::int64_t i, j;
    double range;  // horizontal range of the point from the LiDAR that measured it
    Vec3 p;        // in the receiving keyframe's LiDAR frame
  };
  std::vector<Cell> cells;
  for (std::size_t k = 0; k < n; ++k) {
    GpKeyframe& kf = keyframes[k];
    if (own[k].empty()) continue;
    const Vec3 up = kf.n_l.normalized();
    const Vec3 e1 = up.unitOrthogonal(), e2 = up.cross(e1);
    const Isometry3 T_k_w = kf.T_world_lidar.inverse();
    cells.clear();
    for (std::size_t j = 0; j < n; ++j) {
      if (own[j].empty() || std::llabs(keyframes[j].stamp_ns - kf.stamp_ns) > window_ns) continue;
      const Isometry3 T_k_j = T_k_w * keyframes[j].T_world_lidar;
      const Vec3 up_j = keyframes[j].n_l.normalized();
      for (const Vec3& q : own[j]) {
        const Vec3 x = T_k_j * q;
        const Vec3 xh = x - x.dot(up) * up;
        if (xh.squaredNorm() > r2) continue;
        const Vec3 qh = q - q.dot(up_j) * up_j;
        cells.push_back(Cell{static_cast<std::int64_t>(std::floor(x.dot(e1) / config.cell_m)),
                             static_cast<std::int64_t>(std::floor(x.dot(e2) / config.cell_m)), qh.norm(), x});
      }
    }
    std::sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) {
      return std::tie(a.i, a.j, a.range) < std::tie(b.i, b.j, b.range);
    });
    kf.lidar_ground.clear();
    for (std::size_t c = 0; c < cells.size(); ++c)
      if (c == 0 || cells[c].i != cells[c - 1].i || cells[c].j != cells[c - 1].j) kf.lidar_ground.push_back(cells[c].p);
  }
}

}  // namespace galibr::gpinit
