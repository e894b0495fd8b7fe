#pragma once
// Simulator presets: a world, a rig (LiDAR, camera, mount) and a motion, as plain structs.
//   quadruped_forest  OS0-128-like LiDAR + D435i-like camera on a walking robot among trees
//   quadruped_rough   the same rig on steeper, rougher, rockier ground
//   car_rural         HDL-64-like LiDAR + KITTI-like camera on a country road with trees/poles
//   car_urban         the car rig in a street: facades, parked cars, curbs, poles
#include "core/sim/extrinsic.hpp"
#include "core/sim/lidar.hpp"
#include "core/sim/motion.hpp"
#include "core/sim/terrain.hpp"
#include "core/sim/texture.hpp"
#include "core/sim/world_gen.hpp"
#include "core/types.hpp"

#include <string>
#include <vector>

namespace galibr::sim {

enum class LidarKind { kOusterOs0_128, kVelodyneHdl64 };

struct SimPreset {
  std::string name;
  int frames = 120;                  // LiDAR scans by default
  LidarKind lidar = LidarKind::kOusterOs0_128;
  int lidar_columns = 1024;
  double lidar_rate_hz = 10;
  LidarNoise lidar_noise;
  CameraIntrinsics camera;
  double camera_rate_hz = 15;        // recording frames (own clock phase)
  double camera_noise_sigma = 1.5;
  TerrainConfig terrain;
  WorldConfig world;
  Style style;
  MotionConfig motion;
  MountConfig mount;
  double ground_radius = 4.0;        // ground-truth plane fit radius (m)
};

std::vector<std::string> preset_names();
// Throws std::invalid_argument naming the known presets.
SimPreset make_preset(const std::string& name);

}  // namespace galibr::sim
