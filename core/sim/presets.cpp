#include "core/sim/presets.hpp"

#include <stdexcept>

namespace galibr::sim {
namespace {

CameraIntrinsics d435i_colour() {
  CameraIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = 615.0;
  k.fy = 615.0;
  k.cx = 319.5;
  k.cy = 239.5;
  k.distortion = {0, 0, 0, 0, 0};
  return k;
}

CameraIntrinsics kitti_colour() {
  CameraIntrinsics k;
  k.width = 1242;
  k.height = 375;
  k.fx = 721.5377;
  k.fy = 721.5377;
  k.cx = 609.5593;
  k.cy = 172.854;
  k.distortion = {0, 0, 0, 0, 0};
  return k;
}

SimPreset quadruped_base() {
  SimPreset p;
  p.frames = 120;
  p.lidar = LidarKind::kOusterOs0_128;
  p.lidar_columns = 1024;
  p.lidar_noise.range_sigma = 0.015;
  p.lidar_noise.max_range = 60;
  p.camera = d435i_colour();
  p.camera_rate_hz = 15;
  p.terrain.resolution = 0.1;
  p.world.margin = 45;
  p.world.corridor = 1.6;
  p.motion.speed = 0.8;
  p.motion.yaw_rate_amplitude = 0.3;
  p.motion.sensor_height = 0.55;
  p.motion.footprint_length = 0.6;
  p.motion.footprint_width = 0.35;
  p.mount.position = Vec3(0.2, 0.0, -0.15);
  p.mount.position_range = Vec3(0.1, 0.06, 0.1);
  p.mount.tilt = 0.12;
  p.mount.tilt_range = 0.08;
  p.mount.pan_range = 0.08;
  p.mount.roll_range = 0.06;
  p.ground_radius = 4.0;
  return p;
}

SimPreset car_base() {
  SimPreset p;
  p.frames = 100;
  p.lidar = LidarKind::kVelodyneHdl64;
  p.lidar_columns = 2048;
  p.lidar_noise.range_sigma = 0.02;
  p.lidar_noise.max_range = 100;
  p.lidar_noise.min_range = 2.5;  // the car's own roof and body are excluded
  p.camera = kitti_colour();
  p.camera_rate_hz = 15;
  p.terrain.resolution = 0.2;
  p.terrain.relief_amplitude = 1.5;
  p.terrain.relief = {80.0, 3, 0.45, 2.0};
  p.terrain.roughness_amplitude = 0.01;
  p.world.margin = 70;
  p.world.tile_cells = 8;
  p.world.road_half_width = 3.8;
  p.style.road_half_width = 3.8;
  p.motion.speed = 7.5;
  p.motion.speed_variation = 0.2;
  p.motion.speed_period = 12;
  p.motion.yaw_rate_amplitude = 0.06;
  p.motion.yaw_period_min = 8;
  p.motion.yaw_period_max = 20;
  p.motion.footprint_length = 2.7;
  p.motion.footprint_width = 1.6;
  p.motion.sensor_height = 1.73;
  p.motion.gait_roll_amplitude = 0.002;
  p.motion.gait_pitch_amplitude = 0.002;
  p.motion.gait_bob_amplitude = 0.002;
  p.motion.gait_frequency = 1.3;
  p.motion.roll_per_lateral_accel = 0.006;
  // KITTI: camera ~0.27 m ahead of the LiDAR, 0.06 m right, 0.08 m below.
  p.mount.position = Vec3(0.27, -0.06, -0.08);
  p.mount.position_range = Vec3(0.15, 0.15, 0.1);
  p.mount.tilt = 0.0;
  p.mount.tilt_range = 0.06;
  p.mount.pan_range = 0.06;
  p.mount.roll_range = 0.04;
  p.ground_radius = 10.0;
  return p;
}

}  // namespace

std::vector<std::string> preset_names() {
  return {"quadruped_forest", "quadruped_rough", "car_rural", "car_urban", "rover_yard"};
}

SimPreset make_preset(const std::string& name) {
  if (name == "quadruped_forest") {
    SimPreset p = quadruped_base();
    p.name = name;
    p.terrain.relief_amplitude = 0.8;
    p.terrain.relief = {30.0, 4, 0.45, 2.0};
    p.terrain.roughness_amplitude = 0.03;
    p.terrain.slope_x = 0.03;
    p.world.natural.trees_per_100m2 = 1.5;
    p.world.natural.rocks_per_100m2 = 0.8;
    p.world.natural.bushes_per_100m2 = 1.0;
    p.world.natural.poles_per_100m2 = 0.1;
    p.style.grass_fraction = 0.6;
    return p;
  }
  if (name == "quadruped_rough") {
    SimPreset p = quadruped_base();
    p.name = name;
    p.frames = 150;
    p.terrain.relief_amplitude = 1.8;
    p.terrain.relief = {22.0, 5, 0.5, 2.0};
    p.terrain.roughness_amplitude = 0.07;
    p.terrain.slope_y = 0.08;
    p.world.natural.trees_per_100m2 = 0.5;
    p.world.natural.rocks_per_100m2 = 4.0;
    p.world.natural.rock_radius_max = 1.2;
    p.world.natural.bushes_per_100m2 = 1.5;
    p.world.natural.poles_per_100m2 = 0.05;
    p.style.grass_fraction = 0.3;
    p.motion.speed = 0.6;
    p.motion.gait_roll_amplitude = 0.05;
    p.motion.gait_pitch_amplitude = 0.035;
    p.motion.gait_bob_amplitude = 0.02;
    return p;
  }
  if (name == "car_rural") {
    SimPreset p = car_base();
    p.name = name;
    p.world.natural.trees_per_100m2 = 0.5;
    p.world.natural.rocks_per_100m2 = 0.2;
    p.world.natural.bushes_per_100m2 = 0.6;
    p.world.natural.poles_per_100m2 = 0.02;
    p.world.natural.pole_spacing_along_road = 30;
    p.style.grass_fraction = 0.7;
    return p;
  }
  if (name == "car_urban") {
    SimPreset p = car_base();
    p.name = name;
    p.terrain.relief_amplitude = 0.3;
    p.terrain.roughness_amplitude = 0.003;
    p.world.road_half_width = 5.0;
    p.style.road_half_width = 5.0;
    p.style.sidewalk_from = 5.25;
    p.world.urban.enabled = true;
    p.motion.speed = 6.0;
    p.motion.yaw_rate_amplitude = 0.04;
    return p;
  }
  if (name == "rover_yard") {
    // A wheeled ground robot: OS0-128 at 0.9 m, D435i, 1.5 m/s on a gently rolling yard with trees,
    // rocks and poles; no gait, only the chassis' small pitch/roll on the terrain.
    SimPreset p = quadruped_base();
    p.name = name;
    p.terrain.relief_amplitude = 0.5;
    p.terrain.relief = {40.0, 3, 0.45, 2.0};
    p.terrain.roughness_amplitude = 0.01;
    p.world.natural.trees_per_100m2 = 0.8;
    p.world.natural.rocks_per_100m2 = 0.6;
    p.world.natural.bushes_per_100m2 = 0.6;
    p.world.natural.poles_per_100m2 = 0.15;
    p.style.grass_fraction = 0.5;
    p.world.corridor = 2.2;
    p.motion.speed = 1.5;
    p.motion.sensor_height = 0.9;
    p.motion.footprint_length = 0.9;
    p.motion.footprint_width = 0.6;
    p.motion.gait_roll_amplitude = 0.0;
    p.motion.gait_pitch_amplitude = 0.0;
    p.motion.gait_bob_amplitude = 0.0;
    return p;
  }
  std::string known;
  for (const auto& n : preset_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown simulator preset '" + name + "' (known: " + known + ")");
}

}  // namespace galibr::sim
