// The calibrator's online policy (galibrd, `galibr calibrate --online`): data never ends on a
// robot, so with pipeline.conclude_online it refines and concludes by itself once GP-init holds,
// enough refinement keyframes are held and the rig has travelled far enough — and not before.
#include "core/pipeline/calibrator.hpp"
#include "tests/core/test_camera_scene.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace galibr;
using namespace galibr::test_scene;

namespace {


}  // namespace

TEST(CalibratorOnline, ConcludesByItselfOnceGpInitHoldsAndTheRigHasTravelled) {
  const auto K = vga();
  CalibratorConfig cfg;
  cfg.pipeline.conclude_online = true;
  cfg.pipeline.online_min_travel_m = 4.0;
  Calibrator cal(cfg, K);
  // 1.2 m/s for 7 s: 8.4 m, 71 LiDAR samples. The samples carry ground only (no objects).
  drive(cal, street_scene(), K, kStreetRig, [](double t) { return pose_at(1.2 * t, 0, 1.4, 0.0, 0.01 * std::sin(3 * t)); }, 7.0);
  ASSERT_TRUE(is_concluded(cal.state())) << "still " << to_string(cal.state()) << " at the end of the data";
  const CalibrationResult& r = cal.result();
  const int scans_taken = cal.progress().scans;  // a concluded calibrator takes no more data
  std::printf("[ figure ] online conclusion after %d of 71 LiDAR samples: %s (%s)\n", scans_taken,
              to_string(r.status), r.reason.c_str());
  EXPECT_LT(scans_taken, 71) << "concluded only at the end of the data";
  EXPECT_GE(scans_taken, static_cast<int>(4.0 / 1.2 * 10)) << "concluded before travelling online_min_travel_m";
  ASSERT_TRUE(r.has_init) << r.reason;
  EXPECT_EQ(r.stage, "refine");
  // No LiDAR objects in the samples: refinement has no edges and says so, it does not report a guess.
  EXPECT_NE(r.status, CalibrationStatus::kConverged);
  EXPECT_FALSE(r.reason.empty());
}

TEST(CalibratorOnline, OfflineWaitsForTheEndOfData) {
  const auto K = vga();
  Calibrator cal(CalibratorConfig{}, K);  // conclude_online = false
  drive(cal, street_scene(), K, kStreetRig, [](double t) { return pose_at(1.2 * t, 0, 1.4, 0.0, 0.01 * std::sin(3 * t)); }, 7.0);
  EXPECT_FALSE(is_concluded(cal.state())) << to_string(cal.state());
  EXPECT_GE(cal.progress().scans, 70);  // it took every sample
}
