#include "core/sim/degradation.hpp"

#include "core/geometry/se3.hpp"
#include "core/sim/rng.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace galibr::sim {

std::string validate(const Degradation& d) {
  if (!(d.drop_rate >= 0.0 && d.drop_rate < 1.0)) return "drop_rate must be in [0, 1)";
  if (d.drop_every < 0 || d.drop_every == 1) return "drop_every must be 0 (off) or >= 2";
  if (!(d.exposure_s >= 0.0 && d.exposure_s <= 0.5)) return "exposure_s must be in [0, 0.5] s";
  if (d.exposure_samples < 0 || d.exposure_samples > 64) return "exposure_samples must be in [0, 64]";
  if (!d.bump_rotation_rad.allFinite() || d.bump_rotation_rad.norm() > 0.5)
    return "bump_rotation must be finite and below 0.5 rad";
  if (!d.bump_translation_m.allFinite() || d.bump_translation_m.norm() > 1.0)
    return "bump_translation must be finite and below 1 m";
  if (!(std::abs(d.camera_time_offset_s) <= 0.1)) return "camera_time_offset_s must be in [-0.1, 0.1] s";
  if (!(d.extra_noise_sigma >= 0.0 && d.extra_noise_sigma <= 100.0)) return "extra_noise_sigma must be in [0, 100]";
  if (!(d.gain > 0.0 && d.gain <= 10.0)) return "gain must be in (0, 10]";
  if (!(d.gain_jitter >= 0.0 && d.gain_jitter < 1.0)) return "gain_jitter must be in [0, 1)";
  return {};
}

bool frame_dropped(const Degradation& d, std::uint64_t seed, std::uint64_t stream, std::size_t index) {
  if (d.drop_every > 0 && (index + 1) % static_cast<std::size_t>(d.drop_every) == 0) return true;
  if (d.drop_rate <= 0.0) return false;
  Rng rng(stream_id(seed, 0xD409 + stream, index));
  return rng.bernoulli(d.drop_rate);
}

Isometry3 bumped_T_camera_lidar(const Degradation& d, const Isometry3& T_camera_lidar) {
  Isometry3 T_bump = Isometry3::Identity();
  T_bump.linear() = geometry::so3_exp(d.bump_rotation_rad);
  T_bump.translation() = d.bump_translation_m;
  // T_lidar_camera' = T_lidar_camera * T_bump  =>  T_camera'_lidar = T_bump^-1 * T_camera_lidar.
  return T_bump.inverse() * T_camera_lidar;
}

std::vector<double> exposure_offsets(const Degradation& d, double fx, double speed_m_s, double rate_rad_s) {
  if (!d.blurs()) return {0.0};
  int n = d.exposure_samples;
  if (n == 0) {
    const double motion_px = fx * (std::abs(rate_rad_s) + std::abs(speed_m_s) / 5.0) * d.exposure_s;
    n = std::clamp(static_cast<int>(std::ceil(motion_px / 2.0)) + 1, 2, 8);
  }
  std::vector<double> out;
  if (n == 1) return {0.0};
  for (int i = 0; i < n; ++i) out.push_back(d.exposure_s * ((i + 0.5) / n - 0.5));
  return out;
}

double frame_gain(const Degradation& d, std::uint64_t seed, std::uint64_t stream, std::size_t index) {
  if (d.gain_jitter <= 0.0) return d.gain;
  Rng rng(stream_id(seed, 0x6A17 + stream, index));
  return d.gain * rng.uniform(1.0 - d.gain_jitter, 1.0 + d.gain_jitter);
}

}  // namespace galibr::sim
