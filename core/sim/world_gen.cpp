#include "core/sim/world_gen.hpp"

#include "core/sim/rng.hpp"

#include <algorithm>
#include <cmath>

namespace galibr::sim {
namespace {


DistanceRaster distance_to_path(const std::vector<PlanarPath::State>& samples, double x0, double y0,
                                double x1, double y1) {
  DistanceRaster r;
  r.res = 0.5;
  r.x0 = x0;
  r.y0 = y0;
  r.nx = static_cast<int>(std::ceil((x1 - x0) / r.res)) + 1;
  r.ny = static_cast<int>(std::ceil((y1 - y0) / r.res)) + 1;
  const float cap = 40.0f;
  r.cap = cap;
  r.d.assign(static_cast<std::size_t>(r.nx) * r.ny, cap);
  const int reach = static_cast<int>(cap / r.res) + 1;
  for (const auto& s : samples) {
    const int ci = static_cast<int>(std::lround((s.x - x0) / r.res)), cj = static_cast<int>(std::lround((s.y - y0) / r.res));
    for (int j = std::max(0, cj - reach); j <= std::min(r.ny - 1, cj + reach); ++j)
      for (int i = std::max(0, ci - reach); i <= std::min(r.nx - 1, ci + reach); ++i) {
        const float d = static_cast<float>(std::hypot(x0 + i * r.res - s.x, y0 + j * r.res - s.y));
        float& cell = r.d[static_cast<std::size_t>(j) * r.nx + i];
        cell = std::min(cell, d);
      }
  }
  return r;
}

Vec3 random_tint(Rng& rng, const Vec3& base, double spread) {
  return (base + Vec3(rng.uniform(-spread, spread), rng.uniform(-spread, spread), rng.uniform(-spread, spread)))
      .cwiseMax(0.02)
      .cwiseMin(0.95);
}

void scatter_natural(const NaturalObjects& cfg, double min_clear, const Terrain& terrain,
                     const DistanceRaster& dist, double x0, double y0, double x1, double y1, Rng& rng,
                     std::vector<Primitive>& out) {
  const double area = (x1 - x0) * (y1 - y0) / 100.0;
  auto place = [&](double density, double radius_hint, auto&& make) {
    const int n = static_cast<int>(std::lround(density * area));
    for (int k = 0; k < n; ++k) {
      const double x = rng.uniform(x0, x1), y = rng.uniform(y0, y1);
      const double r = rng.uniform();  // size parameter
      const double rh = radius_hint * (0.5 + 0.5 * r);
      if (dist.at(x, y) < min_clear + rh) continue;
      make(x, y, terrain.height(x, y), r);
    }
  };
  const auto& c = cfg;
  place(c.trees_per_100m2, c.trunk_radius_max, [&](double x, double y, double z, double r) {
    const double radius = c.trunk_radius_min + r * (c.trunk_radius_max - c.trunk_radius_min);
    const double height = rng.uniform(c.tree_height_min, c.tree_height_max);
    Primitive trunk = make_cylinder(Vec3(x, y, z - 0.5), radius, height + 0.5, Material::kBark);
    trunk.texture_seed = static_cast<std::uint32_t>(rng.next());
    out.push_back(trunk);
    const double cr = rng.uniform(c.crown_radius_min, c.crown_radius_max);
    const double cz = z + std::max(height - 0.6 * cr, 3.0 + 1.2 * cr);
    Primitive crown = make_ellipsoid(Vec3(x, y, cz), Vec3(cr, cr * rng.uniform(0.8, 1.0), 1.3 * cr), Material::kFoliage);
    crown.texture_seed = static_cast<std::uint32_t>(rng.next());
    crown.tint = random_tint(rng, Vec3(0.2, 0.4, 0.1), 0.1);
    out.push_back(crown);
  });
  place(c.rocks_per_100m2, c.rock_radius_max, [&](double x, double y, double z, double r) {
    const double rr = c.rock_radius_min + r * r * (c.rock_radius_max - c.rock_radius_min);
    Primitive rock = make_ellipsoid(Vec3(x, y, z + 0.1 * rr), Vec3(rr * rng.uniform(0.8, 1.3), rr * rng.uniform(0.8, 1.3), rr * rng.uniform(0.5, 0.8)), Material::kRock);
    rock.texture_seed = static_cast<std::uint32_t>(rng.next());
    rock.tint = random_tint(rng, Vec3(0.5, 0.48, 0.45), 0.12);
    out.push_back(rock);
  });
  place(c.bushes_per_100m2, c.bush_radius_max, [&](double x, double y, double z, double r) {
    const double br = c.bush_radius_min + r * (c.bush_radius_max - c.bush_radius_min);
    Primitive bush = make_ellipsoid(Vec3(x, y, z + 0.5 * br), Vec3(br, br * rng.uniform(0.7, 1.0), br * rng.uniform(0.7, 1.0)), Material::kFoliage);
    bush.texture_seed = static_cast<std::uint32_t>(rng.next());
    bush.tint = random_tint(rng, Vec3(0.25, 0.35, 0.1), 0.1);
    out.push_back(bush);
  });
  place(c.poles_per_100m2, 0.1, [&](double x, double y, double z, double r) {
    Primitive pole = make_cylinder(Vec3(x, y, z - 0.3), 0.05 + 0.06 * r, rng.uniform(2.0, 4.0), Material::kPole);
    pole.tint = random_tint(rng, Vec3(0.55, 0.55, 0.55), 0.15);
    out.push_back(pole);
  });
}

// Walks the path by arc length and calls f(state, normal) at positions s (m) on request.
struct ArcWalker {
  const std::vector<PlanarPath::State>& samples;
  double spacing;
  PlanarPath::State at(double s) const {
    const auto k = static_cast<std::size_t>(std::clamp(s / spacing, 0.0, static_cast<double>(samples.size() - 1)));
    return samples[k];
  }
  double length() const { return spacing * static_cast<double>(samples.size() - 1); }
};

void build_urban(const WorldConfig& cfg, const Terrain& terrain, const ArcWalker& walk, Rng& rng,
                 std::vector<Primitive>& out) {
  const UrbanObjects& u = cfg.urban;
  const double road = cfg.road_half_width;
  auto frame = [&](double s, double lateral, double& x, double& y, double& yaw) {
    const auto st = walk.at(s);
    yaw = st.yaw;
    x = st.x - std::sin(st.yaw) * lateral;
    y = st.y + std::cos(st.yaw) * lateral;
  };
  const double L = walk.length();
  for (int side : {1, -1}) {
    // Curbs in 2 m segments.
    for (double s = 0; s < L; s += 2.0) {
      double x, y, yaw;
      frame(s + 1.0, side * (road + 0.5 * u.curb_width), x, y, yaw);
      const double z = terrain.height(x, y);
      Primitive curb = make_box(Vec3(x, y, z + u.curb_height - 0.25), Vec3(1.02, 0.5 * u.curb_width, 0.25), yaw, Material::kCurb);
      out.push_back(curb);
    }
    // Parked cars just inside the curb.
    for (double s = 3; s < L; s += 6.5) {
      if (!rng.bernoulli(u.parked_car_probability)) continue;
      double x, y, yaw;
      frame(s, side * (road - 1.1), x, y, yaw);
      const double z = terrain.height(x, y);
      const Vec3 tint = random_tint(rng, Vec3(0.45, 0.45, 0.5), 0.35);
      Primitive body = make_box(Vec3(x, y, z + 0.25 + 0.4), Vec3(2.2, 0.88, 0.4), yaw, Material::kCarBody);
      body.tint = tint;
      body.texture_seed = static_cast<std::uint32_t>(rng.next());
      Primitive cabin = make_box(Vec3(x - 0.2 * std::cos(yaw), y - 0.2 * std::sin(yaw), z + 1.05 + 0.32), Vec3(1.2, 0.8, 0.32), yaw, Material::kCarGlass);
      out.push_back(body);
      out.push_back(cabin);
    }
    // Poles on the sidewalk.
    for (double s = rng.uniform(0, u.pole_spacing); s < L; s += u.pole_spacing * rng.uniform(0.8, 1.2)) {
      double x, y, yaw;
      frame(s, side * (road + 1.0), x, y, yaw);
      Primitive pole = make_cylinder(Vec3(x, y, terrain.height(x, y) - 0.3), 0.08, 6.5, Material::kPole);
      pole.tint = Vec3(0.45, 0.47, 0.5);
      out.push_back(pole);
    }
    // Facades with gaps.
    for (double s = -20 + rng.uniform(0, 5); s < L + 20;) {
      const double len = rng.uniform(u.facade_length_min, u.facade_length_max);
      const double depth = 8.0;
      const double off = road + u.curb_width + rng.uniform(u.facade_offset_min, u.facade_offset_max);
      double x, y, yaw;
      frame(std::clamp(s + 0.5 * len, 0.0, L), side * (off + 0.5 * depth), x, y, yaw);
      if (s + 0.5 * len < 0 || s + 0.5 * len > L) {  // extend straight beyond the path ends
        const double extra = s + 0.5 * len < 0 ? s + 0.5 * len : s + 0.5 * len - L;
        x += std::cos(yaw) * extra;
        y += std::sin(yaw) * extra;
      }
      const double h = rng.uniform(u.facade_height_min, u.facade_height_max);
      const double z = terrain.height(x, y);
      Primitive f = make_box(Vec3(x, y, z - 1.0 + 0.5 * (h + 1.0)), Vec3(0.5 * len, 0.5 * depth, 0.5 * (h + 1.0)), yaw, Material::kFacade);
      f.tint = random_tint(rng, Vec3(0.6, 0.55, 0.5), 0.2);
      f.texture_seed = static_cast<std::uint32_t>(rng.next());
      out.push_back(f);
      s += len + rng.uniform(0.0, u.facade_gap_max);
    }
  }
}

}  // namespace

World build_world(const WorldConfig& cfg, const TerrainConfig& tc, const PlanarPath& path, std::uint64_t seed) {
  const double spacing = 0.5;
  const auto samples = path.samples_by_distance(spacing);
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  for (const auto& s : samples) {
    x0 = std::min(x0, s.x);
    y0 = std::min(y0, s.y);
    x1 = std::max(x1, s.x);
    y1 = std::max(y1, s.y);
  }
  x0 -= cfg.margin;
  y0 -= cfg.margin;
  x1 += cfg.margin;
  y1 += cfg.margin;
  Terrain terrain(tc, static_cast<std::uint32_t>(stream_id(seed, 0x7E44)), x0, y0, x1, y1, cfg.tile_cells);
  DistanceRaster dist = distance_to_path(samples, x0, y0, x1, y1);
  Rng rng(stream_id(seed, 0x0B1E));
  std::vector<Primitive> prims;
  const double clear = std::max(cfg.corridor, cfg.road_half_width + 1.5);
  if (cfg.urban.enabled) {
    build_urban(cfg, terrain, ArcWalker{samples, spacing}, rng, prims);
  } else {
    scatter_natural(cfg.natural, clear, terrain, dist, x0, y0, x1, y1, rng, prims);
    if (cfg.natural.pole_spacing_along_road > 0) {
      const ArcWalker walk{samples, spacing};
      for (double s = 5; s < walk.length(); s += cfg.natural.pole_spacing_along_road) {
        const auto st = walk.at(s);
        const double lat = cfg.road_half_width + 2.5;
        const double x = st.x - std::sin(st.yaw) * lat, y = st.y + std::cos(st.yaw) * lat;
        Primitive pole = make_cylinder(Vec3(x, y, terrain.height(x, y) - 0.3), 0.12, 8.0, Material::kPole);
        pole.tint = Vec3(0.4, 0.32, 0.25);
        prims.push_back(pole);
      }
    }
  }
  return World(std::move(terrain), std::move(prims), std::move(dist));
}

}  // namespace galibr::sim
