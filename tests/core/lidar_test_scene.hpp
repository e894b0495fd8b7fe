#pragma once
// Synthetic scenes and a spinning-LiDAR ray caster for the LiDAR GP-init tests (test-only helper).
// A scene is a set of planes (optionally half-bounded), axis-aligned boxes and vertical cylinders.
// The sensor sweeps columns in time order (column c measured at c/columns * period); each column fires
// all rings. Poses come from a callback T_world_lidar(t).
#include "core/geometry/se3.hpp"
#include "core/types.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

namespace galibr::test {

struct ScenePlane {
  Vec3 n = Vec3::UnitZ();  // unit normal
  double c = 0;            // n.x = c
  // Optional bound: the plane only exists where bound_dir.x >= bound_off (bound_dir zero = infinite).
  Vec3 bound_dir = Vec3::Zero();
  double bound_off = 0;
};
struct SceneBox {
  Vec3 lo, hi;
};
struct SceneCylinder {
  double cx = 0, cy = 0, r = 0.2, z0 = 0, z1 = 3;
};

struct Scene {
  std::vector<ScenePlane> planes;
  std::vector<SceneBox> boxes;
  std::vector<SceneCylinder> cylinders;

  // Distance along the unit ray (o, d) to the first hit, infinity if none. `kind`: 0 plane (index in
  // `which`), 1 box, 2 cylinder.
  double cast(const Vec3& o, const Vec3& d, int* kind = nullptr, int* which = nullptr) const {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < planes.size(); ++i) {
      const auto& p = planes[i];
      const double den = p.n.dot(d);
      if (std::abs(den) < 1e-9) continue;
      const double t = (p.c - p.n.dot(o)) / den;
      if (t <= 1e-6 || t >= best) continue;
      if (p.bound_dir.squaredNorm() > 0 && p.bound_dir.dot(o + t * d) < p.bound_off) continue;
      best = t;
      if (kind) *kind = 0;
      if (which) *which = static_cast<int>(i);
    }
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const auto& b = boxes[i];
      double t0 = 0, t1 = best;
      bool hit = true;
      for (int a = 0; a < 3 && hit; ++a) {
        if (std::abs(d(a)) < 1e-12) {
          if (o(a) < b.lo(a) || o(a) > b.hi(a)) hit = false;
          continue;
        }
        double ta = (b.lo(a) - o(a)) / d(a), tb = (b.hi(a) - o(a)) / d(a);
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) hit = false;
      }
      if (hit && t0 > 1e-6 && t0 < best) {
        best = t0;
        if (kind) *kind = 1;
        if (which) *which = static_cast<int>(i);
      }
    }
    for (std::size_t i = 0; i < cylinders.size(); ++i) {
      const auto& c = cylinders[i];
      const double ox = o.x() - c.cx, oy = o.y() - c.cy;
      const double A = d.x() * d.x() + d.y() * d.y();
      if (A < 1e-12) continue;
      const double B = 2 * (ox * d.x() + oy * d.y());
      const double C = ox * ox + oy * oy - c.r * c.r;
      const double disc = B * B - 4 * A * C;
      if (disc < 0) continue;
      const double t = (-B - std::sqrt(disc)) / (2 * A);
      if (t <= 1e-6 || t >= best) continue;
      const double z = o.z() + t * d.z();
      if (z < c.z0 || z > c.z1) continue;
      best = t;
      if (kind) *kind = 2;
      if (which) *which = static_cast<int>(i);
    }
    return best;
  }
};

struct SpinningLidar {
  int rings = 32;
  int columns = 1024;
  double min_elevation_deg = -25, max_elevation_deg = 3;
  double period_s = 0.1;
  double max_range = 100;
  double range_noise = 0.0;  // m, gaussian
};

using PoseFn = std::function<Isometry3(double)>;

// Constant velocity, no rotation: the sensor at `start + velocity * t`.
inline PoseFn straight_line(const Vec3& start, const Vec3& velocity) {
  return [start, velocity](double t) {
    Isometry3 T = Isometry3::Identity();
    T.translation() = start + velocity * t;
    return T;
  };
}

// One sweep starting at t0 (s). Points are in the LiDAR frame at their own measurement time.
// Column c points at azimuth pi - 2 pi c / columns (clockwise from behind, like a Velodyne).
inline LidarScan simulate_scan(const Scene& scene, const SpinningLidar& s, const PoseFn& pose, double t0,
                               std::uint32_t frame_id, std::mt19937* rng = nullptr,
                               std::vector<int>* hit_kind = nullptr, std::vector<int>* hit_which = nullptr) {
  LidarScan scan;
  scan.stamp_ns = static_cast<std::int64_t>(std::llround(t0 * 1e9));
  scan.frame_id = frame_id;
  scan.rings = s.rings;
  scan.columns = s.columns;
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int c = 0; c < s.columns; ++c) {
    const double tc = s.period_s * c / s.columns;
    const Isometry3 T = pose(t0 + tc);
    const double az = geometry::kPi - 2 * geometry::kPi * c / s.columns;
    for (int r = 0; r < s.rings; ++r) {
      const double el = geometry::deg2rad(s.min_elevation_deg + (s.max_elevation_deg - s.min_elevation_deg) * r /
                                                                   std::max(1, s.rings - 1));
      const Vec3 dl(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      int kind = -1, which = -1;
      double t = scene.cast(T.translation(), T.linear() * dl, &kind, &which);
      if (!std::isfinite(t) || t > s.max_range) continue;
      if (rng && s.range_noise > 0) t += s.range_noise * noise(*rng);
      const Vec3 p = dl * t;
      LidarPoint q;
      q.x = static_cast<float>(p.x());
      q.y = static_cast<float>(p.y());
      q.z = static_cast<float>(p.z());
      q.time_s = static_cast<float>(tc);
      q.ring = static_cast<std::uint16_t>(r);
      q.column = static_cast<std::uint16_t>(c);
      scan.points.push_back(q);
      if (hit_kind) hit_kind->push_back(kind);
      if (hit_which) hit_which->push_back(which);
    }
  }
  return scan;
}

// An outdoor-like scene: ground z = 0, boxes and trunks scattered around a clear lane along +x
// (|y| < 2.5), walls around the yard.
inline Scene make_yard_scene(unsigned seed = 7) {
  Scene sc;
  sc.planes.push_back({Vec3::UnitZ(), 0.0});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-25, 55), uy(-18, 18), us(0.5, 2.5), uh(0.5, 3.0);
  int boxes = 0, trunks = 0;
  while (boxes < 45) {
    const double x = ux(rng), y = uy(rng);
    if (std::abs(y) < 3.0) continue;  // keep the lane clear
    const double sx = us(rng), sy = us(rng), h = uh(rng);
    sc.boxes.push_back({Vec3(x, y, 0), Vec3(x + sx, y + sy, h)});
    ++boxes;
  }
  while (trunks < 50) {
    const double x = ux(rng), y = uy(rng);
    if (std::abs(y) < 3.0) continue;
    sc.cylinders.push_back({x, y, 0.15 + 0.2 * std::abs(std::sin(trunks * 1.3)), 0.0, 6.0});
    ++trunks;
  }
  sc.planes.push_back({Vec3::UnitX(), 65.0});
  sc.planes.push_back({-Vec3::UnitX(), 35.0});
  sc.planes.push_back({Vec3::UnitY(), 25.0});
  sc.planes.push_back({-Vec3::UnitY(), 25.0});
  return sc;
}

}  // namespace galibr::test
