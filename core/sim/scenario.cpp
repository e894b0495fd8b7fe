#include "core/sim/scenario.hpp"

#include "core/sim/extrinsic.hpp"
#include "core/sim/rng.hpp"
#include "core/sim/world_gen.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace galibr::sim {

std::uint64_t Scenario::scan_seed(std::size_t k) const { return stream_id(seed, 0x5CA9, k); }
std::uint64_t Scenario::image_seed(std::size_t k) const { return stream_id(seed, 0x1A6E, k); }
std::uint64_t Scenario::frame_seed(std::size_t k) const { return stream_id(seed, 0xF7A3, k); }

Isometry3 Scenario::T_camera_lidar_at(std::int64_t ns) const {
  return bumped_at(ns) ? bumped_T_camera_lidar(degradation, T_camera_lidar) : T_camera_lidar;
}

std::vector<Isometry3> Scenario::sim_T_camera_exposure(std::int64_t stamp_ns) const {
  const std::int64_t ns = stamp_ns + static_cast<std::int64_t>(std::llround(degradation.camera_time_offset_s * 1e9));
  if (!degradation.blurs()) return {sim_T_camera(ns)};
  // The camera's speed and turn rate at the stamp (central difference over 10 ms).
  constexpr std::int64_t h = 5'000'000;
  const Isometry3 a = sim_T_camera(ns - h), b = sim_T_camera(ns + h);
  const double speed = (b.translation() - a.translation()).norm() / 0.01;
  const double rate = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() / 0.01;
  std::vector<Isometry3> poses;
  for (const double dt : exposure_offsets(degradation, camera.intrinsics.fx, speed, rate))
    poses.push_back(sim_T_camera(ns + static_cast<std::int64_t>(std::llround(dt * 1e9))));
  return poses;
}

std::unique_ptr<Scenario> make_scenario(const SimPreset& preset, std::uint64_t seed, int frames,
                                        const Degradation& degradation) {
  if (const std::string why = validate(degradation); !why.empty())
    throw std::invalid_argument("sim degradation: " + why);
  auto s = std::make_unique<Scenario>();
  s->degradation = degradation;
  s->preset = preset;
  s->seed = seed;
  const int n = frames > 0 ? frames : preset.frames;
  const auto period = static_cast<std::int64_t>(std::llround(1e9 / preset.lidar_rate_hz));
  for (int k = 0; k < n; ++k) s->scan_stamps_ns.push_back(s->t0_ns + k * period);
  // KITTI's camera is triggered when the spinning LiDAR faces forward, half a rotation after the
  // scan's first column (at the rear); the KITTI readers rely on that (scan start = image - period/2).
  for (const std::int64_t t : s->scan_stamps_ns) s->image_stamps_ns.push_back(t + period / 2);
  for (std::size_t k = 0; k < s->image_stamps_ns.size(); ++k)
    s->image_dropped.push_back(frame_dropped(degradation, seed, 0, k));
  Rng rng(stream_id(seed, 0x7133));
  const auto cam_period = static_cast<std::int64_t>(std::llround(1e9 / preset.camera_rate_hz));
  const auto phase = static_cast<std::int64_t>(rng.uniform(0.1, 0.9) * static_cast<double>(cam_period));
  const std::int64_t end = s->t0_ns + n * period;
  std::size_t frame_index = 0;
  for (std::int64_t t = s->t0_ns + phase; t < end; t += cam_period, ++frame_index)
    if (!frame_dropped(degradation, seed, 1, frame_index)) s->frame_stamps_ns.push_back(t);

  const double duration = static_cast<double>(n) * 1e-9 * static_cast<double>(period);
  PlanarPath path(preset.motion, seed, -1.0, duration + 1.0);
  s->world = build_world(preset.world, preset.terrain, path, seed);
  s->trajectory = Trajectory(preset.motion, path, &s->world.terrain(), seed);
  if (preset.lidar == LidarKind::kOusterOs0_128) {
    s->beams = os0_128_beams(preset.lidar_columns, preset.lidar_rate_hz);
    s->rays = ouster_rays(s->beams);
  } else {
    s->rays = hdl64_rays(preset.lidar_columns, preset.lidar_rate_hz);
  }
  s->camera.intrinsics = preset.camera;
  s->camera.noise_sigma = std::hypot(preset.camera_noise_sigma, degradation.extra_noise_sigma);
  // The camera is mounted on the body (drawn relative to a level LiDAR); a tilted LiDAR mount
  // (MotionConfig::lidar_pitch / lidar_roll) enters the extrinsic: T_camera_lidar = T_camera_body * R_body_lidar.
  Isometry3 T_body_lidar = Isometry3::Identity();
  T_body_lidar.linear() = lidar_mount_rotation(preset.motion);
  s->T_camera_lidar = draw_extrinsic(preset.mount, seed) * T_body_lidar;
  s->T_origin = s->sim_T_lidar(s->scan_stamps_ns.front());
  return s;
}

}  // namespace galibr::sim
