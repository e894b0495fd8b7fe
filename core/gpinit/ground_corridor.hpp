#pragma once
// Camera ground candidates from the ground the vehicle drives over. The LiDAR plane measures the
// ground under the sensor; the camera plane must measure the same surface, not a sidewalk, a verge
// or the foot of a facade 10 m to the side (simulated car_urban: camera inliers 20 m ahead and
// 9.5 m to the side, 9 cm above the terrain on average, gave camera heights 6-11 cm short). The
// corridor is the camera's own path from this keyframe on (SfM keyframe centres, metric, in this
// keyframe's camera frame), extended straight along its last direction; a point is a candidate when
// its distance to that path, measured across the up axis, is within half_width_m.
#include "core/types.hpp"

#include <vector>

namespace galibr::gpinit {

struct GroundCorridorConfig {
  // Off by default: on the simulator the road has no corner above the tracker's floor, so the
  // corridor is left with nothing, or with a vehicle ahead (car_urban seed 2: a plane through a car
  // roof, 1.35 m off, that passed every rotation check). Off until the ground under the vehicle is
  // known to carry features (and a raised plane in the corridor is caught).
  bool enabled = false;
  // Half-width of the driven strip: a vehicle half-width (0.3-1 m) plus 2 m for the neighbouring
  // lane's part, the path's lateral error and a curved path's straight extension. (KITTI: the
  // camera's ground candidates lie 1-4 m to the side, most at 2-3 m.)
  double half_width_m = 3.0;
  double extension_chord_m = 1.0;  // the extension follows the chord over the path's last metre
};

// `path_camera`: camera centres from this keyframe on (the first is the origin), in order, this
// keyframe's camera frame, metric. `forward`: unit motion direction at the path's end (same frame)
// for the straight extension; `up`: unit up in this camera frame (the camera's -y is close enough:
// a few degrees of tilt move a point's lateral distance by height x tilt, centimetres). With no path
// and no forward direction there is no corridor and nothing is returned. Disabled: all points.
std::vector<Vec3> corridor_points(const std::vector<Vec3>& points_camera, const std::vector<Vec3>& path_camera,
                                  const Vec3& forward, const Vec3& up, const GroundCorridorConfig& config);

}  // namespace galibr::gpinit
