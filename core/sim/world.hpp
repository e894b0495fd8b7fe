#pragma once
// The simulated world: terrain + primitives + an acceleration grid (the terrain's tiles, each
// listing the primitives whose footprint overlaps it), and a coarse distance-to-path raster that
// textures use for roads and that world generation uses to keep the robot's corridor free.
// raycast() walks the tiles along the ray (2D DDA) and stops at the first tile holding a hit.
#include "core/sim/primitives.hpp"
#include "core/sim/terrain.hpp"
#include "core/types.hpp"

#include <cstdint>
#include <vector>

namespace galibr::sim {

struct Hit {
  double t = 0;
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  Material material = Material::kSky;
  int object = -1;  // primitive index, -1 = terrain (or nothing)
  bool valid() const { return material != Material::kSky; }
};

struct DistanceRaster {
  double x0 = 0, y0 = 0, res = 0.5;
  int nx = 0, ny = 0;
  std::vector<float> d;  // metres to the nearest path sample (capped)
  double at(double x, double y) const;  // bilinear; cap outside
  float cap = 1e3f;
};

class World {
 public:
  World() = default;
  World(Terrain terrain, std::vector<Primitive> primitives, DistanceRaster path_distance);

  const Terrain& terrain() const { return terrain_; }
  const std::vector<Primitive>& primitives() const { return primitives_; }
  const DistanceRaster& path_distance() const { return path_distance_; }

  // First hit of o + t·d (|d| = 1) for t in (t_min, t_max); invalid Hit (kSky) when nothing.
  Hit raycast(const Vec3& o, const Vec3& d, double t_min, double t_max) const;
  // The terrain only (ground truth queries).
  Hit raycast_terrain(const Vec3& o, const Vec3& d, double t_min, double t_max) const;

 private:
  Hit cast(const Vec3& o, const Vec3& d, double t_min, double t_max, bool objects) const;

  Terrain terrain_;
  std::vector<Primitive> primitives_;
  DistanceRaster path_distance_;
  std::vector<std::uint32_t> tile_begin_;  // CSR lists of primitive ids per tile
  std::vector<std::uint32_t> tile_items_;
  double max_z_ = 0;  // highest point of anything
  double tile_size_ = 0;
};

}  // namespace galibr::sim
