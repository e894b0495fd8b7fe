#pragma once
// Degraded data for the simulator: what goes wrong with real sensors, each off by default, so a
// sweep can check that the calibrator never reports a wrong extrinsic as converged on bad input.
//  - dropped camera frames: every `drop_every`-th frame, and each frame with probability
//    `drop_rate` (seeded per frame, so the pattern does not depend on anything else);
//  - motion blur: the shutter stays open `exposure_s` around each frame stamp; the frame is the
//    mean (in linear light) of renders at sub-instants spread over the exposure, so the blur runs
//    along each pixel's true image motion and its length follows the camera's speed;
//  - a bumped sensor: from trajectory time `bump_time_s` on, the camera sits at
//    T_lidar_camera * T_bump (T_bump = (exp(bump_rotation_rad), bump_translation_m), in the camera
//    frame before the bump); the truth file then states both extrinsics;
//  - a LiDAR-camera time offset: each image is exposed `camera_time_offset_s` after the stamp
//    written for it (times.txt, the recording's frame stamps), as a camera whose clock or trigger
//    is off; the calibrator has to estimate it (the refinement's 7th parameter);
//  - image noise and exposure: extra Gaussian noise, a gain on linear light, and a per-frame gain
//    drawn uniformly in [1 - gain_jitter, 1 + gain_jitter].
#include "core/types.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace galibr::sim {

struct Degradation {
  double drop_rate = 0.0;  // probability in [0, 1)
  int drop_every = 0;      // 0 = off; N: frames N-1, 2N-1, ... are dropped
  double exposure_s = 0.0;     // 0 = instantaneous shutter
  int exposure_samples = 0;    // sub-instants per frame; 0 = from the image motion (see below)
  double bump_time_s = -1.0;   // < 0: no bump
  Vec3 bump_rotation_rad = Vec3::Zero();
  Vec3 bump_translation_m = Vec3::Zero();
  double camera_time_offset_s = 0.0;  // images exposed at stamp + this (|offset| <= 0.1 s)
  double extra_noise_sigma = 0.0;  // grey levels (of 255), added to the camera's own noise
  double gain = 1.0;
  double gain_jitter = 0.0;

  bool drops() const { return drop_rate > 0.0 || drop_every > 0; }
  bool blurs() const { return exposure_s > 0.0; }
  bool bumps() const { return bump_time_s >= 0.0; }
  bool offsets_time() const { return camera_time_offset_s != 0.0; }
  bool any() const {
    return drops() || blurs() || bumps() || offsets_time() || extra_noise_sigma > 0.0 || gain != 1.0 || gain_jitter > 0.0;
  }
};

// Empty when the configuration is valid, else what is wrong (names the field).
std::string validate(const Degradation& d);

// Whether camera frame `index` of a stream is dropped (`stream` separates KITTI images from
// recording frames).
bool frame_dropped(const Degradation& d, std::uint64_t seed, std::uint64_t stream, std::size_t index);

// T_camera_lidar after the bump, from the one before it.
Isometry3 bumped_T_camera_lidar(const Degradation& d, const Isometry3& T_camera_lidar);

// Sub-instant offsets (s, relative to the frame stamp) of one exposure, symmetric about 0; {0}
// without blur. With exposure_samples = 0 the count is chosen so that neighbouring sub-instants
// move the image by at most ~2 px: image motion = fx * (|omega| + |v| / 5 m) * exposure, with
// omega, v the camera's angular and linear speed at the stamp (5 m: a near object), 2..8 (the cap
// keeps rendering affordable; beyond it the blur of near objects is a comb of 8 copies).
std::vector<double> exposure_offsets(const Degradation& d, double fx, double speed_m_s, double rate_rad_s);

// Per-frame gain on linear light (gain times the jitter draw of that frame).
double frame_gain(const Degradation& d, std::uint64_t seed, std::uint64_t stream, std::size_t index);

}  // namespace galibr::sim
