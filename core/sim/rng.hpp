#pragma once
// Deterministic random numbers for the simulator: SplitMix64 with our own uniform/Gaussian
// transforms (std:: distributions differ between standard libraries; ours give byte-identical
// output everywhere). Streams are derived from (seed, purpose, index) so results never depend on
// the order in which frames are generated.
#include <cmath>
#include <cstdint>

namespace galibr::sim {

constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A stream id from a seed and up to two integers (e.g. purpose tag, frame index).
constexpr std::uint64_t stream_id(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0) {
  return mix64(mix64(mix64(seed + 0x9E3779B97F4A7C15ull) ^ (a * 0xD1B54A32D192ED03ull)) ^
               (b * 0x8CB92BA72F3D8DD7ull));
}

class Rng {
 public:
  explicit Rng(std::uint64_t state) : state_(state) {}
  std::uint64_t next() {
    state_ += 0x9E3779B97F4A7C15ull;
    return mix64(state_);
  }
  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int uniform_int(int lo, int hi_inclusive) {
    return lo + static_cast<int>(uniform() * (hi_inclusive - lo + 1));
  }
  bool bernoulli(double p) { return uniform() < p; }
  // Standard normal (Box-Muller, both values used).
  double gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    if (u1 < 1e-300) u1 = 1e-300;
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(6.283185307179586 * u2);
    has_spare_ = true;
    return r * std::cos(6.283185307179586 * u2);
  }
  double gaussian(double sigma) { return sigma * gaussian(); }

 private:
  std::uint64_t state_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace galibr::sim
