#pragma once
// Analytic solids standing on the terrain: vertical cylinders (trunks, poles), axis-aligned
// ellipsoids (crowns, bushes, rocks) and yaw-rotated boxes (facades, cars, curbs). Exact
// ray intersections give the clean silhouettes edge refinement is measured on.
#include "core/types.hpp"

#include <cstdint>

namespace galibr::sim {

enum class Shape : std::uint8_t { kCylinder, kEllipsoid, kBox };

enum class Material : std::uint8_t {
  kGround, kBark, kFoliage, kRock, kPole, kFacade, kCarBody, kCarGlass, kCurb, kSky,
};

struct Primitive {
  Shape shape = Shape::kBox;
  Material material = Material::kRock;
  Vec3 center = Vec3::Zero();
  Vec3 half = Vec3::Ones();  // cylinder: (radius, radius, half height); ellipsoid radii; box half extents
  double yaw = 0;            // boxes only: rotation about z
  double cos_yaw = 1, sin_yaw = 0;
  std::uint32_t texture_seed = 0;
  Vec3 tint = Vec3(0.5, 0.5, 0.5);  // base colour (RGB, 0..1)

  double bounding_radius_xy() const;
  double top() const { return center.z() + half.z(); }
};

Primitive make_cylinder(const Vec3& base, double radius, double height, Material m);
Primitive make_ellipsoid(const Vec3& center, const Vec3& radii, Material m);
Primitive make_box(const Vec3& center, const Vec3& half, double yaw, Material m);

// Nearest t in (t_min, t_max) where o + t·d enters the primitive; writes the outward normal.
bool intersect(const Primitive& p, const Vec3& o, const Vec3& d, double t_min, double t_max,
               double& t, Vec3& normal);

}  // namespace galibr::sim
