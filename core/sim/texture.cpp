#include "core/sim/texture.hpp"

#include "core/sim/noise.hpp"

#include <algorithm>
#include <cmath>

namespace galibr::sim {
namespace {

double luminance(const Vec3& c) { return 0.3 * c.x() + 0.59 * c.y() + 0.11 * c.z(); }

// Scattered stones on a jittered grid of cell size `cell`: returns a brightness offset in
// [-1, 1] inside a stone (sharp rim: corners for feature trackers), 0 elsewhere. Fades out when
// a pixel covers more than half a cell.
double stones(double x, double y, double cell, std::uint32_t seed, double fp) {
  const double fade = fp <= 0 ? 1.0 : std::clamp(2.0 - 4.0 * fp / cell, 0.0, 1.0);
  if (fade <= 0) return 0.0;
  const double fx = std::floor(x / cell), fy = std::floor(y / cell);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double present = lattice2(ix, iy, seed);
  if (present < -0.45) return 0.0;
  const double r = cell * (0.22 + 0.12 * lattice2(ix, iy, seed + 3u));
  const double cx = (fx + 0.5 + (0.5 - r / cell) * lattice2(ix, iy, seed + 1u)) * cell;
  const double cy = (fy + 0.5 + (0.5 - r / cell) * lattice2(ix, iy, seed + 2u)) * cell;
  const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
  if (d2 > r * r) return 0.0;
  return fade * lattice2(ix, iy, seed + 4u);
}

Vec3 ground_albedo(const World& world, const Vec3& p, const Style& st, double fp) {
  const double lateral = st.road_half_width > 0 ? world.path_distance().at(p.x(), p.y()) : 1e9;
  if (lateral < st.road_half_width) {
    // Asphalt: fine grain, aggregate chips (a few cm, lighter and darker than the binder) and stains
    // or repairs (tens of cm); solid edge lines 0.3 m inside the road edge. The chips and stains have
    // sharp rims, as real asphalt does: without them the road had no corner a tracker could use
    // (corner scores below its floor), unlike any real road (KITTI's asphalt tracks well), and camera
    // GP-init took its ground points from facade feet 20 m away instead.
    const double grain = fbm2({0.4, 5, 0.6, 2.0}, p.x(), p.y(), 501u, fp);
    const double chips = stones(p.x(), p.y(), 0.05, 503u, fp);
    const double stains = stones(p.x(), p.y(), 0.4, 509u, fp);
    Vec3 c = Vec3(0.22, 0.22, 0.23) * (1.0 + 0.22 * grain + 0.3 * chips + 0.2 * stains);
    const double line = std::abs(lateral - (st.road_half_width - 0.35));
    if (line < 0.08) c = Vec3(0.85, 0.85, 0.8) * (1.0 + 0.05 * grain);
    return c;
  }
  if (lateral > st.sidewalk_from) {
    // Concrete slabs: 1.2 m grid of dark joints in world axes, stained noise.
    const double s = 1.2;
    const double fx = p.x() / s - std::floor(p.x() / s), fy = p.y() / s - std::floor(p.y() / s);
    const double joint = std::min(std::min(fx, 1 - fx), std::min(fy, 1 - fy)) * s;
    const double stain = fbm2({1.5, 5, 0.55, 2.0}, p.x(), p.y(), 733u, fp);
    Vec3 c = Vec3(0.55, 0.54, 0.5) * (1.0 + 0.25 * stain);
    if (joint < 0.025 && fp < 0.03) c *= 0.55;
    return c;
  }
  // Natural ground: patches of grass and soil/gravel, each with multi-scale detail.
  const double patch = fbm2({4.0, 3, 0.5, 2.0}, p.x(), p.y(), 211u);
  const double k = std::clamp((patch + (st.grass_fraction - 0.5) * 1.2) * 3.0 + 0.5, 0.0, 1.0);
  const double detail = fbm2({0.9, 6, 0.7, 2.0}, p.x(), p.y(), 307u, fp);
  const double gravel = stones(p.x(), p.y(), 0.07, 401u, fp) * (1.0 - 0.7 * k);
  const double pebble = stones(p.x(), p.y(), 0.3, 409u, fp) * (1.0 - 0.5 * k);
  const Vec3 grass(0.24, 0.36, 0.13), soil(0.46, 0.38, 0.29);
  const Vec3 base = k * grass + (1 - k) * soil;
  const double g = 1.0 + st.ground_contrast * (0.8 * detail + 0.9 * gravel + 0.8 * pebble);
  return base * std::max(0.1, g);
}

}  // namespace

Surface surface_at(const World& world, const Hit& hit, const Style& style, double fp) {
  Surface s;
  const Vec3& p = hit.point;
  const Primitive* prim = hit.object >= 0 ? &world.primitives()[static_cast<std::size_t>(hit.object)] : nullptr;
  const std::uint32_t ts = prim ? prim->texture_seed : 0u;
  double nir_gain = 1.0;
  switch (hit.material) {
    case Material::kGround:
      s.albedo = ground_albedo(world, p, style, fp);
      nir_gain = 1.4;
      break;
    case Material::kBark: {
      const Vec3 r = p - prim->center;
      const double arc = std::atan2(r.y(), r.x()) * prim->half.x();
      const double stripes = fbm2({0.5, 4, 0.55, 2.0}, arc * 6.0, p.z() * 0.5, 601u + ts, fp * 6.0);
      s.albedo = Vec3(0.2, 0.145, 0.1) * (0.85 + 0.3 * stripes);
      break;
    }
    case Material::kFoliage: {
      const double n = fbm3({0.6, 4, 0.55, 2.0}, p.x(), p.y(), p.z(), 701u + ts, fp);
      s.albedo = Vec3(0.16, 0.34, 0.1) * (0.85 + 0.5 * n) + prim->tint * 0.05;
      nir_gain = 3.0;  // vegetation is bright in the near infrared
      break;
    }
    case Material::kRock: {
      const double n = fbm3({0.35, 5, 0.55, 2.0}, p.x(), p.y(), p.z(), 801u + ts, fp);
      s.albedo = prim->tint * (0.85 + 0.5 * n);
      break;
    }
    case Material::kPole: {
      const double band = std::fmod(std::abs(p.z()), 1.0) < 0.1 ? 0.6 : 1.0;
      s.albedo = prim->tint * band;
      break;
    }
    case Material::kFacade: {
      // Face-local coordinates: u along the face, z up.
      const Vec3 r = p - prim->center;
      const double lx = prim->cos_yaw * r.x() + prim->sin_yaw * r.y();
      const double ly = -prim->sin_yaw * r.x() + prim->cos_yaw * r.y();
      const double nlx = prim->cos_yaw * hit.normal.x() + prim->sin_yaw * hit.normal.y();
      const double u = std::abs(nlx) > 0.5 ? ly : lx;
      const double z = p.z() - (prim->center.z() - prim->half.z());
      const double wall = fbm2({2.0, 5, 0.5, 2.0}, u, z, 901u + ts, fp);
      s.albedo = prim->tint * (0.9 + 0.25 * wall);
      const double bay = 3.0, floor_h = 3.2;
      const double fu = u / bay - std::floor(u / bay), fz = z / floor_h - std::floor(z / floor_h);
      if (z > 1.0 && std::abs(fu - 0.5) < 0.24 && fz > 0.3 && fz < 0.8)
        s.albedo = Vec3(0.08, 0.1, 0.13) * (1.0 + 0.3 * wall);
      break;
    }
    case Material::kCarBody: {
      const double n = fbm3({1.0, 3, 0.5, 2.0}, p.x(), p.y(), p.z(), 1001u + ts, fp);
      s.albedo = prim->tint * (0.92 + 0.12 * n);
      break;
    }
    case Material::kCarGlass:
      s.albedo = Vec3(0.06, 0.07, 0.09);
      nir_gain = 0.5;
      break;
    case Material::kCurb: {
      const double n = fbm2({0.5, 5, 0.55, 2.0}, p.x() + p.z(), p.y(), 1101u, fp);
      s.albedo = Vec3(0.62, 0.61, 0.58) * (0.9 + 0.2 * n);
      break;
    }
    case Material::kSky:
      break;
  }
  s.albedo = s.albedo.cwiseMax(0.0).cwiseMin(1.0);
  s.reflectivity = std::clamp(luminance(s.albedo) * nir_gain, 0.0, 1.0);
  return s;
}

Vec3 shade(const Surface& s, const Hit& hit, const Style& style) {
  const double diffuse = std::max(0.0, hit.normal.dot(style.sun_direction));
  return (s.albedo * (style.ambient + (1.0 - style.ambient) * 1.6 * diffuse)).cwiseMin(1.0);
}

Vec3 sky_colour(const Vec3& d) {
  const double e = std::clamp(d.z(), 0.0, 1.0);
  return Vec3(0.86, 0.88, 0.9) * (1 - e) + Vec3(0.5, 0.64, 0.86) * e;
}

}  // namespace galibr::sim
