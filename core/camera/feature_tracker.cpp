#include "core/camera/feature_tracker.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>

namespace galibr::camera {

FeatureTracker::FeatureTracker(const FeatureTrackerConfig& config) : config_(config) {}

void FeatureTracker::reset() {
  prev_pyramid_.clear();
  features_.clear();
}

const std::vector<Feature>& FeatureTracker::process(const cv::Mat& gray) {
  CV_Assert(gray.type() == CV_8UC1);
  const cv::Size win(config_.window_px, config_.window_px);
  std::vector<cv::Mat> pyramid;
  cv::buildOpticalFlowPyramid(gray, pyramid, win, config_.pyramid_levels, true);
  if (!prev_pyramid_.empty() && !features_.empty()) {
    std::vector<cv::Point2f> prev, next, back;
    prev.reserve(features_.size());
    for (const auto& f : features_) prev.push_back(f.px);
    std::vector<unsigned char> st, st_back;
    std::vector<float> err;
    const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.03);
    cv::calcOpticalFlowPyrLK(prev_pyramid_, pyramid, prev, next, st, err, win,
                             config_.pyramid_levels, term);
    back = prev;
    cv::calcOpticalFlowPyrLK(pyramid, prev_pyramid_, next, back, st_back, err, win,
                             config_.pyramid_levels, term, cv::OPTFLOW_USE_INITIAL_FLOW);
    const double max_fb2 = config_.max_fb_error_px * config_.max_fb_error_px;
    std::vector<Feature> kept;
    kept.reserve(features_.size());
    for (std::size_t i = 0; i < features_.size(); ++i) {
      if (!st[i] || !st_back[i]) continue;
      const cv::Point2f d = back[i] - prev[i];
      if (d.dot(d) > max_fb2) continue;
      const cv::Point2f& p = next[i];
      if (p.x < 1 || p.y < 1 || p.x > gray.cols - 2 || p.y > gray.rows - 2) continue;
      Feature f = features_[i];
      f.px = p;
      ++f.age;
      kept.push_back(f);
    }
    features_.swap(kept);
  } else {
    features_.clear();
  }
  if (static_cast<double>(features_.size()) < config_.redetect_fraction * config_.max_features)
    detect(gray);
  prev_pyramid_.swap(pyramid);
  return features_;
}

void FeatureTracker::detect(const cv::Mat& gray) {
  const int need = config_.max_features - static_cast<int>(features_.size());
  if (need <= 0) return;
  const double min_dist = std::max(3.0, config_.min_distance_frac * gray.cols);
  cv::Mat mask(gray.size(), CV_8UC1, cv::Scalar(255));
  const int cells = config_.grid_cols * config_.grid_rows;
  std::vector<int> count(cells, 0);
  auto cell_of = [&](const cv::Point2f& p) {
    const int cx = std::clamp(static_cast<int>(p.x * config_.grid_cols / gray.cols), 0, config_.grid_cols - 1);
    const int cy = std::clamp(static_cast<int>(p.y * config_.grid_rows / gray.rows), 0, config_.grid_rows - 1);
    return cy * config_.grid_cols + cx;
  };
  for (const auto& f : features_) {
    cv::circle(mask, f.px, static_cast<int>(min_dist), cv::Scalar(0), -1);
    ++count[cell_of(f.px)];
  }
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(gray, corners, need * 4, config_.quality_level, min_dist, mask, 3);
  const int cap = std::max(1, 2 * config_.max_features / cells);
  int added = 0;
  // First pass honours the per-cell cap (spread); the second fills what is left of the budget.
  std::vector<bool> used(corners.size(), false);
  for (int pass = 0; pass < 2 && added < need; ++pass) {
    for (std::size_t i = 0; i < corners.size() && added < need; ++i) {
      if (used[i]) continue;
      const int c = cell_of(corners[i]);
      if (pass == 0 && count[c] >= cap) continue;
      used[i] = true;
      ++count[c];
      ++added;
      features_.push_back(Feature{next_id_++, corners[i], 0});
    }
  }
}

}  // namespace galibr::camera
