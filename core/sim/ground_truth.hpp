#pragma once
// Ground truth of the LiDAR's pose relative to the ground, per scan: the local ground plane is the
// least-squares plane through the terrain sampled on a disc of `radius` around the point below
// the LiDAR; height is the distance from the LiDAR origin to the terrain surface along that
// plane's normal (a ray cast, so it is "the terrain directly below along the local normal").
// roll/pitch: of R_ground_lidar with yaw = 0, R = Ry(pitch)·Rx(roll) (core/geometry rpy order),
// i.e. normal_lidar = (-sin p, cos p sin r, cos p cos r).
#include "core/sim/world.hpp"
#include "core/types.hpp"

namespace galibr::sim {

struct GroundSample {
  double height = 0;                 // m
  Vec3 normal_lidar = Vec3::UnitZ(); // unit, pointing up, LiDAR frame
  Vec3 normal_world = Vec3::UnitZ();
  double roll = 0, pitch = 0;        // rad
};

GroundSample ground_truth(const World& world, const Isometry3& T_world_lidar, double radius);

}  // namespace galibr::sim
