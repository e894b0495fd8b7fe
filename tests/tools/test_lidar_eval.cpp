// KITTI-style segment errors of `galibr odometry --truth`: known trajectory errors (a scale error, a
// constant rotation rate error, an attitude oscillation) give the expected per-length figures.
#include "core/geometry/se3.hpp"
#include "tools/galibr/lib/lidar_eval.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace galibr::tools {
namespace {

// Poses 0.125 m apart along x (exact in binary, so segment ends fall on exact scans); 81 = 10 m.
std::vector<Isometry3> straight_line(int count = 81) {
  std::vector<Isometry3> poses;
  for (int k = 0; k < count; ++k) {
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(0.125 * k, 0, 0);
    poses.push_back(T);
  }
  return poses;
}

Isometry3 rotation_about(const Vec3& axis, double deg) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(geometry::deg2rad(deg), axis.normalized()).toRotationMatrix();
  return T;
}

TEST(SegmentErrors, IdenticalTrajectoriesGiveZeroAndCountEverySegmentThatFits) {
  const auto ref = straight_line();
  const auto s = segment_errors(ref, ref, {2.0, 4.0, 8.0, 20.0});
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s[0].count, 65);  // start scans 0..64 (16 steps of 0.125 m)
  EXPECT_EQ(s[1].count, 49);
  EXPECT_EQ(s[2].count, 17);
  EXPECT_EQ(s[3].count, 0);  // longer than the path
  EXPECT_EQ(s[4].count, 65 + 49 + 17);
  EXPECT_DOUBLE_EQ(s[4].length_m, 0.0);
  for (const auto& e : s) {
    EXPECT_NEAR(e.translation_percent, 0.0, 1e-9);
    EXPECT_NEAR(e.rotation_deg_per_m, 0.0, 1e-9);
  }
}

TEST(SegmentErrors, ScaleErrorIsItsPercentOnEveryLength) {
  const auto ref = straight_line();
  auto est = ref;
  for (auto& T : est) T.translation() *= 1.01;
  const auto s = segment_errors(est, ref, {2.0, 4.0, 8.0});
  for (const auto& e : s) {
    EXPECT_NEAR(e.translation_percent, 1.0, 1e-9);
    EXPECT_NEAR(e.rotation_deg_per_m, 0.0, 1e-9);
  }
}

TEST(SegmentErrors, ConstantRotationRateErrorIsItsDegreesPerMetre) {
  const auto ref = straight_line();
  auto est = ref;
  const double per_step_deg = 0.001;  // 0.008 deg per m at 0.125 m per step
  for (std::size_t k = 0; k < est.size(); ++k)
    est[k] = ref[k] * rotation_about(Vec3(0.3, -0.5, 1.0), per_step_deg * static_cast<double>(k));
  const auto s = segment_errors(est, ref, {2.0, 4.0, 8.0});
  for (const auto& e : s) EXPECT_NEAR(e.rotation_deg_per_m, 0.008, 1e-9);
}

// The case the metric is for: a per-scan attitude error that does not accumulate (a gait's wobble). A
// segment's rotation error then does not grow with its length, so the figure in deg/m halves per
// doubling of the length, while a drift (the test above) stays the same on every length.
TEST(SegmentErrors, AttitudeJitterWithoutDriftFallsAsOneOverLength) {
  const auto ref = straight_line(321);  // 40 m
  auto est = ref;
  std::mt19937 rng(7);
  std::normal_distribution<double> jitter_deg(0.0, 0.1);
  for (std::size_t k = 0; k < est.size(); ++k) est[k] = ref[k] * rotation_about(Vec3::UnitX(), jitter_deg(rng));
  const auto s = segment_errors(est, ref, {2.0, 4.0, 8.0});
  for (int l = 0; l < 2; ++l) {
    const double ratio = s[l].rotation_deg_per_m / s[l + 1].rotation_deg_per_m;
    EXPECT_GT(ratio, 1.6) << s[l].length_m << " m vs " << s[l + 1].length_m << " m";
    EXPECT_LT(ratio, 2.5) << s[l].length_m << " m vs " << s[l + 1].length_m << " m";
  }
}

TEST(SegmentErrors, TooFewPosesGiveNoSegments) {
  const std::vector<Isometry3> one(1, Isometry3::Identity());
  const auto s = segment_errors(one, one, {2.0});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].count, 0);
  EXPECT_EQ(s[1].count, 0);
}

}  // namespace
}  // namespace galibr::tools
