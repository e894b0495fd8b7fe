// The calibrator's online policy (galibrd, `galibr calibrate --online`): data never ends on a
// robot, so with pipeline.conclude_online it refines and concludes by itself once GP-init holds,
// enough refinement keyframes are held and the rig has travelled far enough — and not before.
#include "core/pipeline/calibrator.hpp"
#include "tests/core/test_camera_scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace galibr;
using namespace galibr::test_scene;

namespace {

// One input of a recorded run: a LiDAR sample or a camera frame.
struct Input {
  bool lidar = false;
  std::int64_t stamp_ns = 0;
  LidarGroundSample sample;
  CameraFrame frame;
};

// The street drive of the tests below, recorded once (rendering is the slow part).
std::vector<Input> record_drive(const CameraIntrinsics& K, double duration_s) {
  const Scene scene = street_scene();
  const auto pose = [](double t) { return pose_at(1.2 * t, 0, 1.4, 0.0, 0.01 * std::sin(3 * t)); };
  const Isometry3 T_l_c = kStreetRig.inverse();
  std::vector<Input> in;
  for (int li = 0; 0.013 + li / 10.0 <= duration_s; ++li) {
    const double t = 0.013 + li / 10.0;
    Input x;
    x.lidar = true;
    x.stamp_ns = static_cast<std::int64_t>(t * 1e9);
    x.sample = lidar_sample(x.stamp_ns, pose(t), scene.ground);
    in.push_back(std::move(x));
  }
  for (int ci = 0; ci / 30.0 <= duration_s; ++ci) {
    Input x;
    x.stamp_ns = static_cast<std::int64_t>(ci / 30.0 * 1e9);
    x.frame.stamp_ns = x.stamp_ns;
    x.frame.index = static_cast<std::uint32_t>(ci);
    x.frame.image = render(scene, K, pose(ci / 30.0) * T_l_c);
    in.push_back(std::move(x));
  }
  return in;
}

// Feeds `in` with each LiDAR sample delivered `lidar_delay_s` late (the daemon's front-end thread
// hands a scan over after it ends and is processed), calling step() after every `batch` inputs.
void feed(Calibrator& cal, std::vector<Input> in, double lidar_delay_s, int batch) {
  const auto delay = static_cast<std::int64_t>(lidar_delay_s * 1e9);
  std::stable_sort(in.begin(), in.end(), [&](const Input& a, const Input& b) {
    return a.stamp_ns + (a.lidar ? delay : 0) < b.stamp_ns + (b.lidar ? delay : 0);
  });
  int since_step = 0;
  for (const Input& x : in) {
    if (x.lidar) cal.add_lidar_sample(x.sample);
    else cal.add_frame(x.frame);
    if (++since_step == batch) {
      cal.step();
      since_step = 0;
    }
  }
  cal.step();
}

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

// The daemon must conclude exactly as `galibr calibrate --online` does on the same data, although
// its LiDAR samples arrive late (after the front-end thread) and its calibration thread steps the
// calibrator once per drained batch: GP-init reruns and the conclusion are decided per keyframe,
// from the keyframes ready so far, never from how much data happens to have arrived.
TEST(CalibratorOnline, SameDecisionsWhateverTheArrivalOrderAndStepCadence) {
  const auto K = vga();
  const std::vector<Input> in = record_drive(K, 7.0);
  CalibratorConfig cfg;
  cfg.pipeline.conclude_online = true;
  cfg.pipeline.online_min_travel_m = 4.0;
  Calibrator offline(cfg, K), daemon_like(cfg, K);
  feed(offline, in, 0.0, 1);
  feed(daemon_like, in, 0.25, 7);
  ASSERT_TRUE(is_concluded(offline.state())) << to_string(offline.state());
  ASSERT_EQ(offline.state(), daemon_like.state());
  const CalibrationResult &a = offline.result(), &b = daemon_like.result();
  EXPECT_EQ(a.reason_code, b.reason_code) << a.reason << " | " << b.reason;
  EXPECT_EQ(a.stage, b.stage);
  ASSERT_EQ(a.has_init, b.has_init);
  EXPECT_EQ(a.camera_frames_used, b.camera_frames_used);
  EXPECT_LT((a.T_camera_lidar_init.matrix() - b.T_camera_lidar_init.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((a.T_camera_lidar.matrix() - b.T_camera_lidar.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  std::printf("[ figure ] offline and daemon-like feeding concluded alike: %s (%s), %d keyframes\n",
              to_string(a.status), a.reason.c_str(), a.camera_frames_used);
}

// On a robot that drives for hours without the ground windows holding, the GP-init history must not
// grow without bound (memory, and every GP-init run's cost): only the newest max_gp_keyframes are
// kept, and GP-init keeps re-running on them.
TEST(CalibratorOnline, GpInitHistoryIsBoundedAndStillReruns) {
  const auto K = vga();
  const std::vector<Input> in = record_drive(K, 7.0);
  CalibratorConfig unbounded_cfg;
  Calibrator unbounded(unbounded_cfg, K);
  feed(unbounded, in, 0.0, 1);
  const int made = unbounded.progress().keyframes;
  CalibratorConfig cfg;
  cfg.pipeline.max_gp_keyframes = cfg.pipeline.min_keyframes + 3;
  ASSERT_GT(made, cfg.pipeline.max_gp_keyframes + cfg.pipeline.rerun_every_keyframes)
      << "the drive must make more keyframes than the bound for this test to mean anything";
  Calibrator bounded(cfg, K);
  int most_held = 0;
  for (const Input& x : in) {
    if (x.lidar) bounded.add_lidar_sample(x.sample);
    else bounded.add_frame(x.frame);
    bounded.step();
    most_held = std::max(most_held, bounded.progress().keyframes);
  }
  std::printf("[ figure ] %d keyframes made, at most %d held (bound %d)\n", made, most_held,
              cfg.pipeline.max_gp_keyframes);
  EXPECT_EQ(most_held, cfg.pipeline.max_gp_keyframes);
  // GP-init ran on the newest keyframes after the bound was reached: it used exactly the held ones.
  EXPECT_EQ(bounded.result().camera_frames_used, cfg.pipeline.max_gp_keyframes) << bounded.result().reason;
  EXPECT_TRUE(bounded.result().has_init) << bounded.result().reason;
}
