#pragma once
// Surface appearance: albedo (RGB) and LiDAR reflectivity of a hit, all functions of the hit's
// world position (plus the hit object's own frame for bark and facades), so a surface point
// looks the same from every view. Ground: multi-scale noise over grass/soil/gravel patches, or
// asphalt with lane lines and concrete sidewalks near the road; bark stripes; foliage and rock
// noise; facade windows; cars with dark glass.
#include "core/sim/world.hpp"
#include "core/types.hpp"

namespace galibr::sim {

struct Style {
  double road_half_width = 0;   // 0 = no road (ground texture everywhere)
  double sidewalk_from = 1e9;   // lateral distance where the concrete sidewalk starts
  double grass_fraction = 0.5;  // share of grass vs soil/gravel patches
  double ground_contrast = 0.55;
  Vec3 sun_direction = Vec3(0.4, 0.2, 0.9).normalized();  // towards the sun (world)
  double ambient = 0.45;
};

struct Surface {
  Vec3 albedo = Vec3::Zero();  // linear RGB, 0..1
  double reflectivity = 0;     // LiDAR (NIR) reflectivity, 0..1
};

// `footprint`: metres of surface one pixel covers (0 = full detail).
Surface surface_at(const World& world, const Hit& hit, const Style& style, double footprint);
// Lit colour of a hit as the camera sees it (RGB 0..1), and the sky colour along a ray.
Vec3 shade(const Surface& s, const Hit& hit, const Style& style);
Vec3 sky_colour(const Vec3& direction_world);

}  // namespace galibr::sim
