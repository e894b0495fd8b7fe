#pragma once
// Builds a World around a planned path, deterministically from a seed: terrain covering the
// path's bounding box plus a margin, then objects. Natural worlds: trees (trunk cylinder + crown
// ellipsoid), rocks, bushes, poles, scattered off a free corridor around the path. Urban worlds:
// facades (boxes) with gaps, parked cars (body + glass cabin), curbs and poles lining the road.
#include "core/sim/motion.hpp"
#include "core/sim/terrain.hpp"
#include "core/sim/world.hpp"

#include <cstdint>

namespace galibr::sim {

struct NaturalObjects {
  double trees_per_100m2 = 1.2;
  double trunk_radius_min = 0.1, trunk_radius_max = 0.3;
  double tree_height_min = 5, tree_height_max = 12;
  double crown_radius_min = 1.2, crown_radius_max = 2.8;
  double rocks_per_100m2 = 1.0;
  double rock_radius_min = 0.15, rock_radius_max = 0.7;
  double bushes_per_100m2 = 0.8;
  double bush_radius_min = 0.3, bush_radius_max = 0.9;
  double poles_per_100m2 = 0.1;
  double pole_spacing_along_road = 0;  // > 0: utility poles along the road every ~this (m)
};

struct UrbanObjects {
  bool enabled = false;
  double facade_offset_min = 3.0, facade_offset_max = 7.0;  // beyond the curb (m)
  double facade_length_min = 8, facade_length_max = 22;
  double facade_height_min = 6, facade_height_max = 20;
  double facade_gap_max = 5;
  double parked_car_probability = 0.5;  // per 6.5 m slot and side
  double curb_height = 0.12, curb_width = 0.25;
  double pole_spacing = 18;
};

struct WorldConfig {
  double margin = 45;      // m beyond the path's bounding box
  int tile_cells = 8;
  double corridor = 1.8;   // free half-width around the path (m)
  double road_half_width = 0;  // > 0: a road of this half-width along the path
  NaturalObjects natural;
  UrbanObjects urban;
};

World build_world(const WorldConfig& config, const TerrainConfig& terrain, const PlanarPath& path,
                  std::uint64_t seed);

}  // namespace galibr::sim
