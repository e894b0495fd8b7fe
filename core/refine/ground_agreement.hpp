#pragma once
// Does a refined extrinsic agree with the ground?
//
// GP-init measures three of the six degrees of freedom from the ground plane, independently of the
// edges: the camera's height above the ground and its tilt against the ground normal (both sensors
// see the plane). The edge refinement estimates all six. When the two disagree on those three by more
// than GP-init's accuracy, one of them is wrong, and a refinement whose halves agree can still share a
// bias (simulated rover_yard seed 7, 200 scans: both halves and the full solution 6.6-7.1 cm off the
// true camera height with a 0.2 cm sigma, while GP-init was 1.0 cm off it). Such a refinement is not
// converged.
#include "core/types.hpp"

namespace galibr::refine {

struct GroundAgreement {
  // Camera centre of `refined` minus that of `reference`, along the ground normal (LiDAR frame), m.
  double height_m = 0;
  // Angle between the ground normal seen in the camera frame by `reference` and by `refined` (rad):
  // the camera's tilt against the ground; a rotation about the normal (heading) does not count.
  double tilt_rad = 0;
};

// ground_normal_lidar: the ground's unit normal in the LiDAR frame (pointing up, any sign works for
// the tilt; the height's sign follows it). Both extrinsics are T_camera_lidar.
GroundAgreement ground_agreement(const Isometry3& reference, const Isometry3& refined, const Vec3& ground_normal_lidar);

}  // namespace galibr::refine
