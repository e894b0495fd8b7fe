// Degraded simulator data (core/sim/degradation): each option does what it says — dropped frames
// follow the pattern and rate, a bump changes the true extrinsic at its time and only then, motion
// blur keeps the light and removes sharpness in proportion to the exposure, extra noise and gain
// show in the rendered pixels.
#include "core/geometry/se3.hpp"
#include "core/sim/camera.hpp"
#include "core/sim/degradation.hpp"
#include "core/sim/presets.hpp"
#include "core/sim/scenario.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace galibr::sim {
namespace {

// A quarter-size camera keeps the renders fast; the geometry is unchanged.
void shrink_camera(Scenario& s) {
  CameraIntrinsics& K = s.camera.intrinsics;
  K.width /= 4;
  K.height /= 4;
  K.fx /= 4;
  K.fy /= 4;
  K.cx /= 4;
  K.cy /= 4;
}

cv::Mat grey(const cv::Mat& bgr) {
  cv::Mat g;
  cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  g.convertTo(g, CV_64F);
  return g;
}

// Mean squared gradient: a step spread over L pixels keeps its total |gradient| but its squared
// gradient falls as 1/L, so this measures the blur length.
double sharpness(const cv::Mat& bgr) {
  cv::Mat gx, gy;
  const cv::Mat g = grey(bgr);
  cv::Sobel(g, gx, CV_64F, 1, 0);
  cv::Sobel(g, gy, CV_64F, 0, 1);
  return cv::mean(gx.mul(gx) + gy.mul(gy))[0];
}

TEST(SimDegradation, DropEveryAndDropRateFollowTheirPattern) {
  Degradation d;
  d.drop_every = 4;
  EXPECT_FALSE(frame_dropped(d, 1, 0, 0));
  EXPECT_FALSE(frame_dropped(d, 1, 0, 2));
  EXPECT_TRUE(frame_dropped(d, 1, 0, 3));
  EXPECT_TRUE(frame_dropped(d, 1, 0, 7));
  EXPECT_FALSE(frame_dropped(d, 1, 0, 8));

  Degradation r;
  r.drop_rate = 0.25;
  int dropped = 0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) dropped += frame_dropped(r, 7, 0, static_cast<std::size_t>(k)) ? 1 : 0;
  EXPECT_NEAR(static_cast<double>(dropped) / n, 0.25, 0.03);
  EXPECT_EQ(frame_dropped(r, 7, 0, 11), frame_dropped(r, 7, 0, 11));  // deterministic
  int same = 0;
  for (int k = 0; k < 200; ++k)
    same += frame_dropped(r, 7, 0, static_cast<std::size_t>(k)) == frame_dropped(r, 8, 0, static_cast<std::size_t>(k));
  EXPECT_LT(same, 190) << "another seed must give another pattern";
}

TEST(SimDegradation, ScenarioDropsKittiImagesAndRecordingFrames) {
  const SimPreset p = make_preset("quadruped_forest");
  const auto clean = make_scenario(p, 3, 40);
  Degradation d;
  d.drop_every = 5;
  const auto s = make_scenario(p, 3, 40, d);
  ASSERT_EQ(s->image_dropped.size(), 40u);
  for (std::size_t k = 0; k < 40; ++k) EXPECT_EQ(s->image_dropped[k], (k + 1) % 5 == 0) << k;
  EXPECT_EQ(s->scan_stamps_ns, clean->scan_stamps_ns);  // the LiDAR is untouched
  const std::size_t all = clean->frame_stamps_ns.size();
  EXPECT_EQ(s->frame_stamps_ns.size(), all - all / 5);
  // The kept recording frames keep their own stamps (a gap where a frame was dropped).
  EXPECT_EQ(s->frame_stamps_ns[4], clean->frame_stamps_ns[5]);
  for (bool dropped : clean->image_dropped) EXPECT_FALSE(dropped);
}

TEST(SimDegradation, BumpChangesTheExtrinsicAtItsTimeOnly) {
  const SimPreset p = make_preset("car_urban");
  Degradation d;
  d.bump_time_s = 0.35;
  d.bump_rotation_rad = Vec3(0.0, geometry::deg2rad(0.8), geometry::deg2rad(-0.3));
  d.bump_translation_m = Vec3(0.03, -0.01, 0.0);
  const auto s = make_scenario(p, 2, 10, d);
  const std::int64_t before = s->t0_ns + 340'000'000, after = s->t0_ns + 360'000'000;
  EXPECT_TRUE(s->T_camera_lidar_at(before).isApprox(s->T_camera_lidar, 1e-15));
  const Isometry3 Ta = s->T_camera_lidar_at(after);
  EXPECT_FALSE(Ta.isApprox(s->T_camera_lidar, 1e-6));
  // The camera moved by the bump, in its own frame before the bump.
  const Isometry3 rel = s->T_camera_lidar * Ta.inverse();  // T_camera_camera'
  EXPECT_NEAR((rel.translation() - d.bump_translation_m).norm(), 0.0, 1e-12);
  EXPECT_NEAR(geometry::so3_log(rel.linear()).x(), 0.0, 1e-12);
  EXPECT_NEAR(geometry::so3_log(rel.linear()).y(), geometry::deg2rad(0.8), 1e-12);
  EXPECT_NEAR(geometry::so3_log(rel.linear()).z(), geometry::deg2rad(-0.3), 1e-12);
  // The LiDAR's pose does not change with the bump; the camera's does, by exactly the bump.
  const Isometry3 cam = s->sim_T_lidar(after) * s->T_camera_lidar.inverse();
  EXPECT_TRUE((cam.inverse() * s->sim_T_camera(after)).isApprox(rel, 1e-9));
}

TEST(SimDegradation, ExposureOffsetsFollowTheImageMotion) {
  Degradation d;
  EXPECT_EQ(exposure_offsets(d, 700, 5.0, 0.0), std::vector<double>{0.0});
  d.exposure_s = 0.01;
  // 700 px * (5 m/s / 5 m) * 10 ms = 7 px -> steps of <= 2 px: 5 sub-instants.
  const auto o = exposure_offsets(d, 700, 5.0, 0.0);
  ASSERT_EQ(o.size(), 5u);
  EXPECT_NEAR(o.front(), -o.back(), 1e-15);
  EXPECT_NEAR(o.back() - o.front(), 0.01 * 4.0 / 5.0, 1e-12);
  EXPECT_EQ(exposure_offsets(d, 700, 0.0, 0.0).size(), 2u);   // still: the minimum
  EXPECT_EQ(exposure_offsets(d, 700, 50.0, 1.0).size(), 8u);  // fast: the cap
  d.exposure_samples = 3;
  EXPECT_EQ(exposure_offsets(d, 700, 5.0, 0.0).size(), 3u);
}

TEST(SimDegradation, MotionBlurKeepsTheLightAndLosesSharpnessWithExposure) {
  const SimPreset p = make_preset("car_urban");
  double sharp[3], mean[3];
  const double exposures[3] = {0.0, 0.01, 0.03};
  for (int i = 0; i < 3; ++i) {
    Degradation d;
    d.exposure_s = exposures[i];
    const auto s = make_scenario(p, 2, 12, d);
    shrink_camera(*s);
    s->camera.noise_sigma = 0.0;
    const std::int64_t ns = s->image_stamps_ns[10];
    const cv::Mat img = render(s->world, p.style, s->camera, s->sim_T_camera_exposure(ns), 1.0, 1);
    sharp[i] = sharpness(img);
    std::printf("exposure %.3f s: %zu sub-instants, sharpness %.1f\n", exposures[i],
                s->sim_T_camera_exposure(ns).size(), sharp[i]);
    mean[i] = cv::mean(grey(img))[0];
  }
  EXPECT_LT(sharp[1], 0.99 * sharp[0]);  // forward motion: most of the image moves little
  EXPECT_LT(sharp[2], 0.95 * sharp[1]);
  EXPECT_NEAR(mean[1], mean[0], 2.0);
  EXPECT_NEAR(mean[2], mean[0], 3.0);
}

TEST(SimDegradation, ExtraNoiseAndGainShowInThePixels) {
  const SimPreset p = make_preset("quadruped_forest");
  auto noise_of = [&](const Degradation& d) {
    const auto s = make_scenario(p, 3, 2, d);
    shrink_camera(*s);
    const std::int64_t ns = s->image_stamps_ns[1];
    const cv::Mat a = render(s->world, p.style, s->camera, s->sim_T_camera_exposure(ns), 1.0, 11);
    const cv::Mat b = render(s->world, p.style, s->camera, s->sim_T_camera_exposure(ns), 1.0, 12);
    cv::Mat fa, fb;
    a.convertTo(fa, CV_64F);
    b.convertTo(fb, CV_64F);
    const cv::Mat diff = fa - fb;
    cv::Scalar m, sd;
    cv::meanStdDev(diff.reshape(1), m, sd);
    return sd[0] / std::sqrt(2.0);
  };
  Degradation noisy;
  noisy.extra_noise_sigma = 8.0;
  const double base = noise_of({}), extra = noise_of(noisy);
  EXPECT_NEAR(extra, std::hypot(base, 8.0), 0.15 * std::hypot(base, 8.0)) << "base " << base;

  const auto s = make_scenario(p, 3, 2);
  shrink_camera(*s);
  const std::int64_t ns = s->image_stamps_ns[1];
  const double bright = cv::mean(grey(render(s->world, p.style, s->camera, s->sim_T_camera_exposure(ns), 1.0, 5)))[0];
  const double dark = cv::mean(grey(render(s->world, p.style, s->camera, s->sim_T_camera_exposure(ns), 0.5, 5)))[0];
  EXPECT_GT(dark / bright, 0.6);   // gamma 2.2: half the light is ~0.73 of the grey level
  EXPECT_LT(dark / bright, 0.85);

  Degradation j;
  j.gain = 0.8;
  j.gain_jitter = 0.25;
  double lo = 10, hi = 0;
  for (std::size_t k = 0; k < 500; ++k) {
    const double g = frame_gain(j, 3, 0, k);
    lo = std::min(lo, g);
    hi = std::max(hi, g);
  }
  EXPECT_GE(lo, 0.8 * 0.75);
  EXPECT_LE(hi, 0.8 * 1.25);
  EXPECT_LT(lo, 0.8 * 0.8);
  EXPECT_GT(hi, 0.8 * 1.2);
  EXPECT_DOUBLE_EQ(frame_gain(Degradation{}, 3, 0, 4), 1.0);
}

TEST(SimDegradation, TimeOffsetExposesImagesAfterTheirStamps) {
  const SimPreset p = make_preset("car_urban");
  Degradation d;
  d.camera_time_offset_s = 0.008;
  const auto s = make_scenario(p, 2, 10, d), clean = make_scenario(p, 2, 10);
  ASSERT_EQ(s->image_stamps_ns, clean->image_stamps_ns);  // the written stamps do not move
  const std::int64_t ns = s->image_stamps_ns[4];
  const auto poses = s->sim_T_camera_exposure(ns);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_TRUE(poses[0].isApprox(s->sim_T_camera(ns + 8'000'000), 1e-12));
  // At car speed 8 ms is centimetres: the exposed pose is not the one at the stamp.
  EXPECT_GT((poses[0].translation() - s->sim_T_camera(ns).translation()).norm(), 0.03);
  d.camera_time_offset_s = 0.5;
  EXPECT_NE(validate(d).find("camera_time_offset_s"), std::string::npos);
}

TEST(SimDegradation, InvalidOptionsAreRefusedByName) {
  Degradation d;
  d.drop_rate = 1.5;
  EXPECT_NE(validate(d).find("drop_rate"), std::string::npos);
  d = {};
  d.drop_every = 1;
  EXPECT_NE(validate(d).find("drop_every"), std::string::npos);
  d = {};
  d.exposure_s = -0.1;
  EXPECT_NE(validate(d).find("exposure_s"), std::string::npos);
  d = {};
  d.gain = 0.0;
  EXPECT_NE(validate(d).find("gain"), std::string::npos);
  EXPECT_THROW(make_scenario(make_preset("car_urban"), 1, 2, d), std::invalid_argument);
  EXPECT_TRUE(validate(Degradation{}).empty());
}

}  // namespace
}  // namespace galibr::sim
