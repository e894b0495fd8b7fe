// FeatureTracker: the features it keeps follow a translating texture (median error a few hundredths
// of a pixel; the forward-backward check bounds the worst).
#include "core/camera/feature_tracker.hpp"
#include "tests/core/test_camera_scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <vector>

namespace galibr::camera {
namespace {

// The frame-k view of a large texture: a 640x480 window moved by (dx, dy) pixels per frame.
cv::Mat shifted_view(const cv::Mat& texture, int k, int dx, int dy) {
  return texture(cv::Rect(40 + k * dx, 40 + k * dy, 640, 480)).clone();
}

TEST(FeatureTracker, KeptTracksFollowATranslatingTexture) {
  const cv::Mat texture = test_scene::make_texture(11, 1024);
  FeatureTracker tracker;
  std::map<std::int64_t, cv::Point2f> last;
  std::vector<double> errors;
  for (int k = 0; k < 12; ++k) {
    const cv::Mat gray = shifted_view(texture, k, 3, 2);  // the scene moves by (-3, -2) px per frame
    tracker.process(gray);
    // Every feature tracked from the last frame moved with the texture.
    for (const auto& f : tracker.features()) {
      const auto it = last.find(f.id);
      if (it == last.end()) continue;
      errors.push_back(std::hypot(f.px.x - it->second.x + 3.0, f.px.y - it->second.y + 2.0));
    }
    last.clear();
    for (const auto& f : tracker.features()) last[f.id] = f.px;
  }
  ASSERT_GT(errors.size(), 2000u);  // about 400 tracks carried through 11 frames
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2], p99 = errors[errors.size() * 99 / 100];
  std::printf("[ figure ] tracked %zu, error median %.3f px, 99th percentile %.3f px, max %.3f px\n",
              errors.size(), median, p99, errors.back());
  EXPECT_LT(median, 0.05);
  EXPECT_LT(p99, 0.5);
  EXPECT_LT(errors.back(), 1.0);  // the forward-backward gate is 1 px
}

}  // namespace
}  // namespace galibr::camera
