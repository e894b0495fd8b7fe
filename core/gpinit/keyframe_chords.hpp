#pragma once
// Chords over keyframes: from every keyframe to the first later one of its segment at least
// chord_s later, every step of it usable. Over a single 0.1 s step a walking robot's LiDAR odometry
// carries a gait-periodic error of cm (sim quadruped_forest: +-3-5 cm vertical per step, `galibr
// gpdiag` motion split) that averages out over a chord of a few gait cycles. Used by the motion
// rows of GP-init (directions, lever arm, turns) and by the metric scale of the camera path.
#include <cstdint>
#include <vector>

namespace galibr::gpinit {

struct ChordKeyframe {
  std::int64_t stamp_ns = 0;
  int segment = 0;       // chords never cross segments
  bool step_ok = true;   // the step from the previous keyframe (same segment) is usable
};

struct KeyframeChord {
  int first = 0, last = 0;  // keyframe indices, last > first
  // The chord is shorter than chord_s: a whole run of usable steps shorter than the chord (from the
  // run's first keyframe; stretches between unusable steps keep one chord).
  bool whole_run = false;
  int steps() const { return last - first; }
};

// keyframes ordered by time; chord_s <= 0: every usable step is a chord. A chord cut short by the
// segment's end or by an unusable step is not returned, except the whole-run chord above.
std::vector<KeyframeChord> keyframe_chords(const std::vector<ChordKeyframe>& keyframes, double chord_s);

}  // namespace galibr::gpinit
