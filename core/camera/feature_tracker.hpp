#pragma once
// Sparse feature tracking with a fixed budget: Shi-Tomasi corners tracked frame to frame by
// pyramidal Lucas-Kanade with a forward-backward check. New corners are detected only when the
// number of live tracks drops below a fraction of the budget, spread over a grid so the lower
// image (usually ground) keeps its share of features.
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace galibr::camera {

struct FeatureTrackerConfig {
  int max_features = 400;            // fixed budget of live tracks
  int grid_cols = 8;                 // detection grid (per-cell cap = budget / cells * 2)
  int grid_rows = 6;
  double quality_level = 0.002;      // Shi-Tomasi quality relative to the strongest corner
  double min_distance_frac = 0.012;  // minimum corner spacing as a fraction of image width
  int window_px = 21;                // LK window
  int pyramid_levels = 3;
  double max_fb_error_px = 1.0;      // forward-backward consistency
  double redetect_fraction = 0.8;    // detect when live tracks < fraction * budget
};

struct Feature {
  std::int64_t id = -1;
  cv::Point2f px;
  int age = 0;  // frames tracked
};

class FeatureTracker {
 public:
  explicit FeatureTracker(const FeatureTrackerConfig& config = {});
  // Tracks into `gray` (8-bit, one channel) and tops the budget up. Returns the live features.
  const std::vector<Feature>& process(const cv::Mat& gray);
  const std::vector<Feature>& features() const { return features_; }
  void reset();

 private:
  void detect(const cv::Mat& gray);
  FeatureTrackerConfig config_;
  std::vector<cv::Mat> prev_pyramid_;
  std::vector<Feature> features_;
  std::int64_t next_id_ = 0;
};

}  // namespace galibr::camera
