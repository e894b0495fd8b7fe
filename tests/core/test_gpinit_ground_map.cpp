// The LiDAR ground accumulated over the keyframe window (core/gpinit/ground_map.*).
#include "core/gpinit/ground_map.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace galibr;
using namespace galibr::gpinit;

namespace {

// A keyframe on flat world ground z = 0 with its LiDAR 1.7 m up at world x = `x`; ground points on
// a 0.5 m grid between `r0` and `r1` m ahead of it, each `bias` m above the true ground.
GpKeyframe keyframe_at(double x, std::int64_t stamp_ns, double r0, double r1, double bias) {
  GpKeyframe kf;
  kf.stamp_ns = stamp_ns;
  kf.T_world_lidar.translation() = Vec3(x, 0, 1.7);
  kf.lidar_plane_ok = true;
  kf.n_l = Vec3::UnitZ();
  kf.d_l = 1.7;
  for (double f = r0; f < r1; f += 0.5)
    for (double y = -2; y <= 2; y += 0.5) kf.lidar_ground.emplace_back(f, y, -1.7 + bias);
  return kf;
}

}  // namespace

TEST(GpinitGroundMap, FarGroundOfAKeyframeIsTheLaterCloseRangeScanOfIt) {
  // Keyframe 0 sees world x = 10..12 m from 10-12 m (biased by 5 cm, as far rings are); keyframe 1,
  // 1 s later at world x = 8 m, sees the same patch from 2-4 m (exact).
  std::vector<GpKeyframe> kfs{keyframe_at(0, 0, 10, 12, 0.05), keyframe_at(8, 1'000'000'000, 2, 4, 0.0)};
  accumulate_ground(kfs);
  int near = 0, far = 0;
  for (const Vec3& p : kfs[0].lidar_ground) {
    if (p.x() >= 10 && p.x() < 12) {
      ++far;
      EXPECT_NEAR(p.z(), -1.7, 1e-9) << p.transpose();  // the close-range one won the cell
    }
    if (p.x() < 10) ++near;  // keyframe 1's points outside keyframe 0's own patch
  }
  EXPECT_EQ(far, 4 * 9);
  EXPECT_EQ(near, 0);  // keyframe 1 covers world 10-12 m only
  // The other way round: keyframe 1 receives keyframe 0's points in its own frame (2-4 m ahead).
  for (const Vec3& p : kfs[1].lidar_ground) {
    EXPECT_GE(p.x(), 2 - 1e-9);
    EXPECT_LT(p.x(), 4);
    EXPECT_NEAR(p.z(), -1.7, 1e-9);
  }
}

TEST(GpinitGroundMap, KeyframesOutsideTheWindowDoNotContribute) {
  std::vector<GpKeyframe> kfs{keyframe_at(0, 0, 10, 12, 0.05), keyframe_at(8, 5'000'000'000, 2, 4, 0.0)};
  GroundMapConfig cfg;
  cfg.window_s = 3.0;
  accumulate_ground(kfs, cfg);
  ASSERT_FALSE(kfs[0].lidar_ground.empty());
  for (const Vec3& p : kfs[0].lidar_ground) EXPECT_NEAR(p.z(), -1.7 + 0.05, 1e-9);  // its own scan only
}
