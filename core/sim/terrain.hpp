#pragma once
// The ground: a height field sampled on a regular grid and interpolated bilinearly. The bilinear
// surface IS the geometry (LiDAR, camera and ground truth all use it), so intersections are exact:
// inside a cell the height is a + b·u + c·v + d·u·v and a ray meets it at a root of a quadratic.
// Heights come from a sum of noise octaves (relief + roughness) plus a constant slope.
#include "core/sim/noise.hpp"
#include "core/types.hpp"

#include <cstdint>
#include <vector>

namespace galibr::sim {

struct TerrainConfig {
  double resolution = 0.1;       // grid spacing (m)
  double relief_amplitude = 1.0; // m, coarsest relief octave
  Fbm relief{40.0, 4, 0.45, 2.0};
  double roughness_amplitude = 0.03;  // m
  Fbm roughness{1.6, 3, 0.5, 2.0};
  double slope_x = 0.0, slope_y = 0.0;  // dz/dx, dz/dy
};

struct TerrainHit {
  double t = 0;
  Vec3 normal = Vec3::UnitZ();
};

class Terrain {
 public:
  Terrain() = default;
  // Grid covering [x0, x1] x [y0, y1]; tiles of `tile_cells` cells keep min/max heights.
  Terrain(const TerrainConfig& config, std::uint32_t seed, double x0, double y0, double x1, double y1,
          int tile_cells);

  double height(double x, double y) const;  // bilinear; clamped to the grid outside
  Vec3 normal(double x, double y) const;    // of the bilinear patch (unit, up)
  // The analytic relief function the grid was sampled from (no interpolation).
  double sample_function(double x, double y) const;

  double x0() const { return x0_; }
  double y0() const { return y0_; }
  double resolution() const { return res_; }
  int nx() const { return nx_; }  // vertices
  int ny() const { return ny_; }
  int tile_cells() const { return tile_; }
  int tiles_x() const { return tx_; }
  int tiles_y() const { return ty_; }
  float tile_min(int i, int j) const { return tile_min_[static_cast<std::size_t>(j) * tx_ + i]; }
  float tile_max(int i, int j) const { return tile_max_[static_cast<std::size_t>(j) * tx_ + i]; }
  double max_height() const { return max_h_; }
  double min_height() const { return min_h_; }

  // First intersection of o + t·d with the surface for t in [ta, tb], restricted to tile (ti, tj).
  bool intersect_tile(int ti, int tj, const Vec3& o, const Vec3& d, double ta, double tb,
                      TerrainHit& hit) const;

 private:
  float h(int i, int j) const { return heights_[static_cast<std::size_t>(j) * nx_ + i]; }
  bool intersect_cell(int i, int j, const Vec3& o, const Vec3& d, double ta, double tb,
                      TerrainHit& hit) const;

  TerrainConfig cfg_;
  std::uint32_t seed_ = 0;
  double x0_ = 0, y0_ = 0, res_ = 0.1;
  int nx_ = 0, ny_ = 0, tile_ = 8, tx_ = 0, ty_ = 0;
  double max_h_ = 0, min_h_ = 0;
  std::vector<float> heights_;
  std::vector<float> tile_min_, tile_max_;
};

}  // namespace galibr::sim
