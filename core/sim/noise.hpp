#pragma once
// Procedural value noise (deterministic lattice hashing), the source of terrain relief and of
// every texture. Functions of world coordinates only, so one surface point looks the same from
// every view; `footprint` (metres covered by one pixel) fades out octaves finer than the pixel,
// a cheap mip-mapping that keeps far ground from aliasing into flicker.
#include <cstdint>

namespace galibr::sim {

// Lattice value in [-1, 1].
double lattice2(std::int64_t ix, std::int64_t iy, std::uint32_t seed);
double lattice3(std::int64_t ix, std::int64_t iy, std::int64_t iz, std::uint32_t seed);
// Smoothly interpolated (quintic) value noise in [-1, 1] with unit lattice spacing.
double value_noise2(double x, double y, std::uint32_t seed);
double value_noise3(double x, double y, double z, std::uint32_t seed);

struct Fbm {
  double wavelength = 1.0;  // of the coarsest octave (m)
  int octaves = 4;
  double gain = 0.5;        // amplitude ratio between octaves
  double lacunarity = 2.0;  // wavelength ratio between octaves
};
// Sum of octaves, amplitude 1 for the coarsest; octaves with wavelength < 2 * footprint fade to 0.
double fbm2(const Fbm& f, double x, double y, std::uint32_t seed, double footprint = 0.0);
double fbm3(const Fbm& f, double x, double y, double z, std::uint32_t seed, double footprint = 0.0);

}  // namespace galibr::sim
