// Keyframe chords and the metric scale of the camera path from the LiDAR odometry.
#include "core/gpinit/keyframe_chords.hpp"
#include "core/gpinit/metric_scale.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace galibr;
using namespace galibr::gpinit;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kStepNs = 100'000'000;  // keyframes at 10 Hz

// A walking robot at ~0.6 m/s on a gentle curve; the SfM path is the true path / sfm_scale (camera
// and LiDAR at one place: lever arms are not what this is about), the odometry adds a vertical
// gait-periodic error of `gait_amplitude_m` at 1.8 Hz (zero mean; sim quadruped_forest +-3-5 cm).
std::vector<ScaleKeyframe> walk(int n, double sfm_scale, double gait_amplitude_m) {
  std::vector<ScaleKeyframe> out;
  double x = 0, y = 0, yaw = 0;
  for (int k = 0; k < n; ++k) {
    const double t = 0.1 * k;
    ScaleKeyframe s;
    s.key = ChordKeyframe{k * kStepNs, 1, true};
    const Vec3 p(x, y, 0.4 + 0.01 * std::sin(2 * kPi * 1.8 * t));  // the body bobs for real too
    s.p_camera = p / sfm_scale;
    s.p_lidar = p + Vec3(0, 0, gait_amplitude_m * std::sin(2 * kPi * 1.8 * t + 0.7));
    out.push_back(s);
    const double step = 0.06 + 0.01 * std::sin(0.3 * k);
    x += std::cos(yaw) * step;
    y += std::sin(yaw) * step;
    yaw += 0.02 * std::sin(0.1 * k);
  }
  return out;
}

}  // namespace

TEST(KeyframeChords, EndAtTheFirstKeyframeChordLaterAndNeverCrossASegmentOrAnUnusableStep) {
  std::vector<ChordKeyframe> k;
  for (int i = 0; i < 30; ++i) k.push_back(ChordKeyframe{i * kStepNs, i < 20 ? 1 : 2, i != 12});
  const auto chords = keyframe_chords(k, 0.5);
  ASSERT_FALSE(chords.empty());
  for (const auto& c : chords) {
    EXPECT_GT(c.last, c.first);
    for (int i = c.first + 1; i <= c.last; ++i) {
      EXPECT_TRUE(k[i].step_ok) << c.first << "-" << c.last;
      EXPECT_EQ(k[i].segment, k[c.first].segment) << c.first << "-" << c.last;
    }
    if (!c.whole_run) {
      EXPECT_EQ(c.steps(), 5) << c.first;  // 0.5 s at 10 Hz
    }
  }
  // Keyframes 0-11: chords from 0 to 6 (each five steps); 12-19 (after the unusable step 12, eight
  // keyframes): from 12 to 14; segment 2 (20-29): from 20 to 24. None shorter except whole runs.
  EXPECT_EQ(chords.size(), 7u + 3u + 5u);
  // A run shorter than the chord gives one chord over the whole run.
  std::vector<ChordKeyframe> shortrun;
  for (int i = 0; i < 4; ++i) shortrun.push_back(ChordKeyframe{i * kStepNs, 1, true});
  const auto one = keyframe_chords(shortrun, 1.0);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].first, 0);
  EXPECT_EQ(one[0].last, 3);
  EXPECT_TRUE(one[0].whole_run);
  // chord_s = 0: every usable step.
  EXPECT_EQ(keyframe_chords(k, 0).size(), 30u - 2u - 1u);  // minus the unusable step and the segment change
}

TEST(MetricScale, GaitPeriodicOdometryErrorDoesNotLengthenTheChordScale) {
  const double truth = 3.7;
  const auto kfs = walk(60, truth, 0.02);
  MetricScaleConfig per_step;
  per_step.chord_s = 0;
  const auto s0 = segment_scales(kfs, per_step);
  const auto s1 = segment_scales(kfs, MetricScaleConfig{});
  ASSERT_EQ(s0.count(1), 1u);
  ASSERT_EQ(s1.count(1), 1u);
  // The per-step rule counts the odometry's zig-zag as path (the cause on the quadruped) ...
  EXPECT_GT(s0.at(1) / truth - 1, 0.02);
  // ... 1 s chords average it out.
  EXPECT_LT(std::abs(s1.at(1) / truth - 1), 0.005);
  // Without the odometry error both rules give the truth (the real bob is in both sensors).
  const auto clean = walk(60, truth, 0.0);
  EXPECT_LT(std::abs(segment_scales(clean, per_step).at(1) / truth - 1), 0.002);
  EXPECT_LT(std::abs(segment_scales(clean, MetricScaleConfig{}).at(1) / truth - 1), 0.002);
}

TEST(MetricScale, UnusableStepsAndShortSegments) {
  const double truth = 2.0;
  auto kfs = walk(40, truth, 0.0);
  // A degenerate LiDAR step (odometry along an unconstrained direction): 1 m of drift from keyframe 20 on.
  for (int k = 20; k < 40; ++k) kfs[k].p_lidar.x() += 1.0;
  kfs[20].key.step_ok = false;
  const auto s = segment_scales(kfs, MetricScaleConfig{});
  ASSERT_EQ(s.count(1), 1u);
  EXPECT_LT(std::abs(s.at(1) / truth - 1), 0.002);
  // A segment shorter than the chord is scaled from its whole run; one with a single step is not.
  std::vector<ScaleKeyframe> segs = walk(6, truth, 0.0);
  for (auto& k : segs) k.key.segment = 3;
  auto lone = walk(2, truth, 0.0);
  for (auto& k : lone) {
    k.key.segment = 4;
    k.key.stamp_ns += 10 * kStepNs;
    segs.push_back(k);
  }
  const auto s2 = segment_scales(segs, MetricScaleConfig{});
  ASSERT_EQ(s2.count(3), 1u);
  EXPECT_LT(std::abs(s2.at(3) / truth - 1), 0.002);
  EXPECT_EQ(s2.count(4), 0u);
}
