#pragma once
// Mean motion direction of a sensor at one pose of its path, for the paper's "the sensor moves
// parallel to the ground" check. A single keyframe step follows a legged robot's bob and sway
// (at 0.6 m/s with a 2 cm bob at 2 Hz the step direction swings ~±20° about the ground); the
// chord between the poses furthest within ± half_span of the pose is the mean velocity direction
// over that span, and the centred chord of a smooth path is parallel to its tangent at the middle.
#include "core/types.hpp"

#include <cstdint>
#include <vector>

namespace galibr::gpinit {

struct PathPose {
  std::int64_t stamp_ns = 0;
  int segment = 0;  // poses of one segment share a frame and a scale; chords never cross segments
  Isometry3 T_world_sensor = Isometry3::Identity();
};

// Unit direction in the sensor frame of path[i]. With no pose of the same segment within the span
// on either side, the nearest neighbour of the segment is used (one step); zero when path[i] has no
// neighbour in its segment. `path` is ordered by time.
Vec3 mean_motion_direction(const std::vector<PathPose>& path, std::size_t i, double half_span_s);

}  // namespace galibr::gpinit
