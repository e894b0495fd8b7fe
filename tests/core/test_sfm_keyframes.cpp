// Keyframes by parallax: rotation alone (a legged robot's gait on the spot) gives no baseline and
// must not make keyframes; translation must.
#include "core/camera/monocular_sfm.hpp"
#include "test_camera_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace galibr;
using namespace galibr::test_scene;

namespace {
// LiDAR pose at time t: standing at x0 + speed*t, swaying ±3° in roll and ±2° in pitch at 2 Hz.
Isometry3 swaying(double t, double speed) {
  const double w = 2 * M_PI * 2.0 * t;
  return pose_at(speed * t, 0, 1.2, 0, geometry::deg2rad(2.0) * std::sin(w + 0.5), geometry::deg2rad(3.0) * std::sin(w));
}

int keyframes_made(bool without_rotation, double speed) {
  const Scene scene = street_scene();
  const CameraIntrinsics K = vga();
  camera::SfmConfig cfg;
  cfg.parallax_without_rotation = without_rotation;
  camera::MonocularSfm sfm(cfg, K);
  const Isometry3 T_l_c = kStreetRig.inverse();
  int made = 0;
  for (int i = 0; i < 30; ++i) {  // 1 s at 30 Hz
    const double t = i / 30.0;
    const cv::Mat gray = render(scene, K, swaying(t, speed) * T_l_c);  // 8-bit gray
    if (sfm.process(static_cast<std::int64_t>(t * 1e9), static_cast<std::uint32_t>(i), gray) && i > 0) ++made;
  }
  return made;
}
}  // namespace

TEST(SfmKeyframes, RotationOnTheSpotMakesNoKeyframe) {
  EXPECT_EQ(keyframes_made(true, 0.0), 0);
  // The same frames measured without removing the rotation: the sway alone exceeds the threshold.
  EXPECT_GE(keyframes_made(false, 0.0), 3);
}

TEST(SfmKeyframes, TranslationWithSwayMakesKeyframes) {
  EXPECT_GE(keyframes_made(true, 1.5), 3);  // 1.5 m in 1 s over ground 2-20 m ahead
}
