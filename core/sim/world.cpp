#include "core/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace galibr::sim {

double DistanceRaster::at(double x, double y) const {
  if (nx < 2 || ny < 2) return cap;
  const double u = (x - x0) / res, v = (y - y0) / res;
  if (u < 0 || v < 0 || u >= nx - 1 || v >= ny - 1) return cap;
  const int i = static_cast<int>(u), j = static_cast<int>(v);
  const double fu = u - i, fv = v - j;
  auto g = [&](int a, int b) { return static_cast<double>(d[static_cast<std::size_t>(b) * nx + a]); };
  return (g(i, j) * (1 - fu) + g(i + 1, j) * fu) * (1 - fv) + (g(i, j + 1) * (1 - fu) + g(i + 1, j + 1) * fu) * fv;
}

World::World(Terrain terrain, std::vector<Primitive> primitives, DistanceRaster path_distance)
    : terrain_(std::move(terrain)), primitives_(std::move(primitives)), path_distance_(std::move(path_distance)) {
  const int tx = terrain_.tiles_x(), ty = terrain_.tiles_y();
  tile_size_ = terrain_.resolution() * terrain_.tile_cells();
  std::vector<std::vector<std::uint32_t>> lists(static_cast<std::size_t>(tx) * ty);
  max_z_ = terrain_.max_height();
  for (std::size_t k = 0; k < primitives_.size(); ++k) {
    const Primitive& p = primitives_[k];
    max_z_ = std::max(max_z_, p.top());
    const double r = p.bounding_radius_xy();
    const int i0 = std::max(0, static_cast<int>(std::floor((p.center.x() - r - terrain_.x0()) / tile_size_)));
    const int i1 = std::min(tx - 1, static_cast<int>(std::floor((p.center.x() + r - terrain_.x0()) / tile_size_)));
    const int j0 = std::max(0, static_cast<int>(std::floor((p.center.y() - r - terrain_.y0()) / tile_size_)));
    const int j1 = std::min(ty - 1, static_cast<int>(std::floor((p.center.y() + r - terrain_.y0()) / tile_size_)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) lists[static_cast<std::size_t>(j) * tx + i].push_back(static_cast<std::uint32_t>(k));
  }
  tile_begin_.resize(lists.size() + 1);
  std::uint32_t n = 0;
  for (std::size_t t = 0; t < lists.size(); ++t) {
    tile_begin_[t] = n;
    n += static_cast<std::uint32_t>(lists[t].size());
  }
  tile_begin_[lists.size()] = n;
  tile_items_.reserve(n);
  for (const auto& l : lists) tile_items_.insert(tile_items_.end(), l.begin(), l.end());
}

Hit World::raycast(const Vec3& o, const Vec3& d, double t_min, double t_max) const {
  return cast(o, d, t_min, t_max, true);
}

Hit World::raycast_terrain(const Vec3& o, const Vec3& d, double t_min, double t_max) const {
  return cast(o, d, t_min, t_max, false);
}

Hit World::cast(const Vec3& o, const Vec3& d, double t_min, double t_max, bool objects) const {
  Hit hit;
  const int tx = terrain_.tiles_x(), ty = terrain_.tiles_y();
  const double inf = std::numeric_limits<double>::infinity();
  const double gx0 = terrain_.x0(), gy0 = terrain_.y0();
  const double gx1 = gx0 + tx * tile_size_, gy1 = gy0 + ty * tile_size_;
  // Clip the ray to the grid's xy box.
  double ta = t_min, tb = t_max;
  for (int k = 0; k < 2; ++k) {
    const double lo = k == 0 ? gx0 : gy0, hi = k == 0 ? gx1 : gy1;
    const double ok = o[k], dk = d[k];
    if (std::abs(dk) < 1e-15) {
      if (ok < lo || ok > hi) return hit;
      continue;
    }
    double t0 = (lo - ok) / dk, t1 = (hi - ok) / dk;
    if (t0 > t1) std::swap(t0, t1);
    ta = std::max(ta, t0);
    tb = std::min(tb, t1);
  }
  if (ta >= tb) return hit;
  const double top = objects ? max_z_ : terrain_.max_height();
  const Vec3 ps = o + d * ta;
  int i = std::clamp(static_cast<int>(std::floor((ps.x() - gx0) / tile_size_)), 0, tx - 1);
  int j = std::clamp(static_cast<int>(std::floor((ps.y() - gy0) / tile_size_)), 0, ty - 1);
  const int si = d.x() > 0 ? 1 : -1, sj = d.y() > 0 ? 1 : -1;
  const double dtx = d.x() != 0 ? tile_size_ / std::abs(d.x()) : inf;
  const double dty = d.y() != 0 ? tile_size_ / std::abs(d.y()) : inf;
  double tnx = d.x() != 0 ? (gx0 + (i + (si > 0 ? 1 : 0)) * tile_size_ - o.x()) / d.x() : inf;
  double tny = d.y() != 0 ? (gy0 + (j + (sj > 0 ? 1 : 0)) * tile_size_ - o.y()) / d.y() : inf;
  double best = tb;
  double t_cur = ta;
  while (true) {
    const double t_next = std::min(std::min(tnx, tny), tb);
    const double z0 = o.z() + d.z() * t_cur, z1 = o.z() + d.z() * std::min(t_next, best);
    if (d.z() >= 0 && z0 > top) break;  // rising above everything: sky
    // Primitives listed in this tile.
    if (objects) {
      const std::size_t tile = static_cast<std::size_t>(j) * tx + i;
      for (std::uint32_t k = tile_begin_[tile]; k < tile_begin_[tile + 1]; ++k) {
        const Primitive& p = primitives_[tile_items_[k]];
        double t;
        Vec3 n;
        if (intersect(p, o, d, t_min, best, t, n)) {
          best = t;
          hit.t = t;
          hit.normal = n;
          hit.material = p.material;
          hit.object = static_cast<int>(tile_items_[k]);
        }
      }
    }
    // Terrain in this tile (only if the ray's z range overlaps the tile's heights).
    const double seg_end = std::min(t_next, best);
    if (seg_end > t_cur && std::min(z0, z1) <= terrain_.tile_max(i, j)) {
      TerrainHit th;
      if (terrain_.intersect_tile(i, j, o, d, t_cur, seg_end, th) && th.t < best) {
        best = th.t;
        hit.t = th.t;
        hit.normal = th.normal;
        hit.material = Material::kGround;
        hit.object = -1;
      }
    }
    if (best <= t_next || t_next >= tb) break;
    if (tnx < tny) {
      i += si;
      t_cur = tnx;
      tnx += dtx;
      if (i < 0 || i >= tx) break;
    } else {
      j += sj;
      t_cur = tny;
      tny += dty;
      if (j < 0 || j >= ty) break;
    }
  }
  if (hit.valid()) hit.point = o + d * hit.t;
  return hit;
}

}  // namespace galibr::sim
