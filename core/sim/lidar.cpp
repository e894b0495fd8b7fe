#include "core/sim/lidar.hpp"

#include "core/sim/rng.hpp"

#include <algorithm>
#include <cmath>

namespace galibr::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

SimScan simulate_scan(const World& world, const Trajectory& trajectory, const LidarRays& rays,
                      const LidarNoise& noise, const Style& style, std::int64_t stamp_ns,
                      std::int64_t t0_ns, std::uint64_t seed) {
  SimScan scan;
  scan.rows = rays.rows;
  scan.columns = rays.columns;
  scan.stamp_ns = stamp_ns;
  const std::size_t n = static_cast<std::size_t>(rays.rows) * rays.columns;
  scan.range_mm.assign(n, 0);
  scan.reflectivity.assign(n, 0);
  scan.signal.assign(n, 0);
  scan.near_ir.assign(n, 0);
  scan.object.assign(n, -2);
  Rng rng(seed);
  for (int m = 0; m < rays.columns; ++m) {
    const double t = static_cast<double>(stamp_ns + rays.column_offset_ns(m) - t0_ns) * 1e-9;
    const Isometry3 T = trajectory.pose(t);
    const Mat3 R = T.linear();
    // Each column draws a fixed number of random values so streams stay aligned.
    for (int u = 0; u < rays.rows; ++u) {
      const std::size_t k = rays.index(u, m);
      const double g = rng.gaussian();
      const double drop = rng.uniform();
      const double nir_noise = rng.uniform();
      const Vec3 o = T * rays.origin[k];
      const Vec3 d = R * rays.direction[k];
      const Hit hit = world.raycast(o, d, noise.min_range, noise.max_range);
      if (!hit.valid()) continue;
      const double cos_inc = std::abs(hit.normal.dot(d));
      if (std::acos(std::min(1.0, cos_inc)) > noise.max_incidence) continue;
      const Surface s = surface_at(world, hit, style, 0.002 * hit.t);
      const double p_dark = noise.dark_dropout * std::pow(1.0 - s.reflectivity, 4) * (hit.t / noise.max_range);
      if (drop < noise.dropout + p_dark) continue;
      const double r = hit.t + noise.range_sigma * g;
      if (r <= noise.min_range || r >= noise.max_range) continue;
      scan.range_mm[k] = static_cast<std::uint32_t>(std::lround(r * 1000.0));
      scan.reflectivity[k] = static_cast<std::uint8_t>(std::lround(255.0 * s.reflectivity));
      const double sig = 3000.0 * s.reflectivity * cos_inc * 25.0 / std::max(1.0, r * r) + 8.0;
      scan.signal[k] = static_cast<std::uint16_t>(std::min(65535.0, std::round(sig)));
      const double ambient = 400.0 * s.reflectivity * (0.3 + 0.7 * std::max(0.0, hit.normal.dot(style.sun_direction)));
      scan.near_ir[k] = static_cast<std::uint16_t>(std::min(65535.0, std::round(ambient + 20.0 * nir_noise)));
      scan.object[k] = hit.object;
    }
  }
  return scan;
}

OusterBeams os0_128_beams(int columns, double fps) {
  OusterBeams b;
  b.columns = columns;
  b.frames_per_second = fps;
  const int H = 128;
  const double stagger[4] = {4.23, 1.41, -1.41, -4.23};
  for (int u = 0; u < H; ++u) {
    // Slightly non-uniform spacing, as a real unit's calibration is.
    const double a = 45.0 - 90.0 * u / (H - 1) + 0.04 * std::sin(0.37 * u);
    b.altitude_deg.push_back(std::round(a * 1000.0) / 1000.0);
    b.azimuth_deg.push_back(stagger[u % 4]);
    b.pixel_shift_by_row.push_back(static_cast<int>(std::lround(stagger[u % 4] * columns / 360.0)));
  }
  b.lidar_to_sensor_mm << -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1;
  return b;
}

LidarRays ouster_rays(const OusterBeams& beams) {
  LidarRays rays;
  rays.rows = static_cast<int>(beams.altitude_deg.size());
  rays.columns = beams.columns;
  rays.scan_period_ns = static_cast<std::int64_t>(std::llround(1e9 / beams.frames_per_second));
  rays.origin.resize(static_cast<std::size_t>(rays.rows) * rays.columns);
  rays.direction.resize(rays.origin.size());
  const Mat3 R = beams.lidar_to_sensor_mm.block<3, 3>(0, 0);
  const Vec3 tt = beams.lidar_to_sensor_mm.block<3, 1>(0, 3);
  const double n = beams.beam_origin_mm;
  for (int u = 0; u < rays.rows; ++u) {
    const double phi = beams.altitude_deg[static_cast<std::size_t>(u)] * kPi / 180.0;
    const double theta_a = -beams.azimuth_deg[static_cast<std::size_t>(u)] * kPi / 180.0;
    for (int m = 0; m < rays.columns; ++m) {
      const double theta_e = 2 * kPi - m * 2 * kPi / rays.columns;
      const Vec3 d(std::cos(theta_e + theta_a) * std::cos(phi), std::sin(theta_e + theta_a) * std::cos(phi),
                   std::sin(phi));
      const Vec3 o(std::cos(theta_e) * n - d.x() * n, std::sin(theta_e) * n - d.y() * n, -d.z() * n);
      const std::size_t k = rays.index(u, m);
      rays.direction[k] = (R * d).normalized();
      rays.origin[k] = 0.001 * (R * o + tt);
    }
  }
  return rays;
}

LidarRays hdl64_rays(int columns, double fps) {
  LidarRays rays;
  rays.rows = 64;
  rays.columns = columns;
  rays.scan_period_ns = static_cast<std::int64_t>(std::llround(1e9 / fps));
  rays.origin.assign(static_cast<std::size_t>(rays.rows) * columns, Vec3::Zero());
  rays.direction.resize(rays.origin.size());
  for (int u = 0; u < rays.rows; ++u) {
    const double phi = (2.0 - 26.8 * u / 63.0) * kPi / 180.0;
    for (int m = 0; m < columns; ++m) {
      const double az = kPi - 2 * kPi * m / columns;
      rays.direction[rays.index(u, m)] = Vec3(std::cos(az) * std::cos(phi), std::sin(az) * std::cos(phi), std::sin(phi));
    }
  }
  return rays;
}

}  // namespace galibr::sim
