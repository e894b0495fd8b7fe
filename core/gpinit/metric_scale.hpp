#pragma once
// Metric scale of the monocular camera path from the LiDAR odometry, per scale segment (one SfM
// segment, cut where a step collapsed): the median over keyframe chords (keyframe_chords.hpp) of
// LiDAR chord length / SfM chord length, the LiDAR pose interpolated at the camera keyframe stamps.
// Chords rather than single steps: a walking robot's LiDAR odometry carries a gait-periodic
// error of +-3-5 cm per 0.1 s step (sim quadruped_forest) that is not motion; its per-step path is
// 4-7 % longer than the true one, and the median step ratio carried that into the scale (+2.6 to
// +6.5 % on five seeds). Over a chord of a few gait cycles the error is ~2 x amplitude / chord.
#include "core/gpinit/keyframe_chords.hpp"
#include "core/types.hpp"

#include <map>
#include <vector>

namespace galibr::gpinit {

struct ScaleKeyframe {
  ChordKeyframe key;  // segment = scale segment; step_ok: the LiDAR step from the previous keyframe is usable
  Vec3 p_lidar = Vec3::Zero();   // LiDAR odometry position (world) at the keyframe stamp
  Vec3 p_camera = Vec3::Zero();  // SfM camera position (segment frame and scale)
};

struct MetricScaleConfig {
  double chord_s = 1.0;     // 0: consecutive keyframes (the per-step rule)
  double min_chord_m = 0.05;  // shorter LiDAR chords give no ratio
  int min_steps = 2;        // a segment is scaled when its chords cover this many keyframe steps
};

// Scale per scale segment (segments without enough chords are absent).
std::map<int, double> segment_scales(const std::vector<ScaleKeyframe>& keyframes, const MetricScaleConfig& config);

}  // namespace galibr::gpinit
