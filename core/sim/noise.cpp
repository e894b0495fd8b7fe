#include "core/sim/noise.hpp"

#include "core/sim/rng.hpp"

#include <cmath>

namespace galibr::sim {
namespace {

inline double to_unit(std::uint64_t h) {
  return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}
inline double quintic(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
inline double lerp(double a, double b, double t) { return a + (b - a) * t; }

// Weight of an octave of wavelength w seen with a pixel footprint f: 1 when w >= 4f, 0 below 2f.
inline double octave_weight(double w, double footprint) {
  if (footprint <= 0.0) return 1.0;
  const double r = w / footprint;
  if (r >= 4.0) return 1.0;
  if (r <= 2.0) return 0.0;
  return (r - 2.0) * 0.5;
}

}  // namespace

double lattice2(std::int64_t ix, std::int64_t iy, std::uint32_t seed) {
  const std::uint64_t h = mix64(static_cast<std::uint64_t>(ix) * 0x9E3779B97F4A7C15ull ^
                                mix64(static_cast<std::uint64_t>(iy) + (static_cast<std::uint64_t>(seed) << 32)));
  return to_unit(h);
}

double lattice3(std::int64_t ix, std::int64_t iy, std::int64_t iz, std::uint32_t seed) {
  const std::uint64_t h =
      mix64(static_cast<std::uint64_t>(ix) * 0x9E3779B97F4A7C15ull ^
            mix64(static_cast<std::uint64_t>(iy) * 0xC2B2AE3D27D4EB4Full ^
                  mix64(static_cast<std::uint64_t>(iz) + (static_cast<std::uint64_t>(seed) << 32))));
  return to_unit(h);
}

double value_noise2(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = quintic(x - fx), ty = quintic(y - fy);
  const double a = lerp(lattice2(ix, iy, seed), lattice2(ix + 1, iy, seed), tx);
  const double b = lerp(lattice2(ix, iy + 1, seed), lattice2(ix + 1, iy + 1, seed), tx);
  return lerp(a, b, ty);
}

double value_noise3(double x, double y, double z, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy),
             iz = static_cast<std::int64_t>(fz);
  const double tx = quintic(x - fx), ty = quintic(y - fy), tz = quintic(z - fz);
  double c[2];
  for (int k = 0; k < 2; ++k) {
    const double a = lerp(lattice3(ix, iy, iz + k, seed), lattice3(ix + 1, iy, iz + k, seed), tx);
    const double b = lerp(lattice3(ix, iy + 1, iz + k, seed), lattice3(ix + 1, iy + 1, iz + k, seed), tx);
    c[k] = lerp(a, b, ty);
  }
  return lerp(c[0], c[1], tz);
}

double fbm2(const Fbm& f, double x, double y, std::uint32_t seed, double footprint) {
  double sum = 0.0, amp = 1.0, w = f.wavelength;
  for (int o = 0; o < f.octaves; ++o) {
    const double k = octave_weight(w, footprint);
    if (k <= 0.0) break;
    sum += k * amp * value_noise2(x / w, y / w, seed + 7919u * static_cast<std::uint32_t>(o));
    amp *= f.gain;
    w /= f.lacunarity;
  }
  return sum;
}

double fbm3(const Fbm& f, double x, double y, double z, std::uint32_t seed, double footprint) {
  double sum = 0.0, amp = 1.0, w = f.wavelength;
  for (int o = 0; o < f.octaves; ++o) {
    const double k = octave_weight(w, footprint);
    if (k <= 0.0) break;
    sum += k * amp * value_noise3(x / w, y / w, z / w, seed + 7919u * static_cast<std::uint32_t>(o));
    amp *= f.gain;
    w /= f.lacunarity;
  }
  return sum;
}

}  // namespace galibr::sim
