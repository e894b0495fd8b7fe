#include "core/camera/feature_tracker.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>

namespace galibr::camera {

FeatureTracker::FeatureTracker(const FeatureTrackerConfig& config) : config_(config) {}

void FeatureTracker::reset() {
  prev_pyramid_.clear();
  pyramid_.clear();
  features_.clear();
  share_.clear();
}

const std::vector<Feature>& FeatureTracker::process(const cv::Mat& gray) {
  CV_Assert(gray.type() == CV_8UC1);
  const cv::Size win(config_.window_px, config_.window_px);
  // pyramid_ reuses the buffers of the pyramid two frames back (same size: no reallocation).
  cv::buildOpticalFlowPyramid(gray, pyramid_, win, config_.pyramid_levels, true);
  if (!prev_pyramid_.empty() && !features_.empty()) {
    prev_.clear();
    for (const auto& f : features_) prev_.push_back(f.px);
    const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, config_.lk_iterations, 0.03);
    // No error output: OpenCV then skips its per-point residual pass (unused here).
    cv::calcOpticalFlowPyrLK(prev_pyramid_, pyramid_, prev_, next_, status_, cv::noArray(), win,
                             config_.pyramid_levels, term);
    back_.assign(prev_.begin(), prev_.end());
    cv::calcOpticalFlowPyrLK(pyramid_, prev_pyramid_, next_, back_, status_back_, cv::noArray(), win,
                             config_.pyramid_levels, term, cv::OPTFLOW_USE_INITIAL_FLOW);
    const double max_fb2 = config_.max_fb_error_px * config_.max_fb_error_px;
    std::size_t kept = 0;  // compacted in place (order kept)
    for (std::size_t i = 0; i < features_.size(); ++i) {
      if (!status_[i] || !status_back_[i]) continue;
      const cv::Point2f d = back_[i] - prev_[i];
      if (d.dot(d) > max_fb2) continue;
      const cv::Point2f& p = next_[i];
      if (p.x < 1 || p.y < 1 || p.x > gray.cols - 2 || p.y > gray.rows - 2) continue;
      if (kept != i) features_[kept] = features_[i];
      Feature& f = features_[kept++];
      f.px = p;
      ++f.age;
    }
    features_.resize(kept);
  } else {
    features_.clear();
  }
  detect(gray);
  prev_pyramid_.swap(pyramid_);
  return features_;
}

// Gradients of the current detection ROI: gx_, gy_ (ROI-local; (x, y) are ROI coordinates).
bool FeatureTracker::isotropic_window(int x, int y) const {
  if (config_.min_window_isotropy <= 0) return true;
  const int h = config_.window_px / 2;
  const int x0 = std::max(0, x - h), x1 = std::min(gx_.cols - 1, x + h);
  const int y0 = std::max(0, y - h), y1 = std::min(gx_.rows - 1, y + h);
  double sxx = 0, sxy = 0, syy = 0;
  for (int v = y0; v <= y1; ++v) {
    const short* a = gx_.ptr<short>(v);
    const short* b = gy_.ptr<short>(v);
    for (int u = x0; u <= x1; ++u) {
      const double dx = a[u], dy = b[u];
      sxx += dx * dx;
      sxy += dx * dy;
      syy += dy * dy;
    }
  }
  const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
  if (tr <= 0) return false;
  const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  const double lmax = 0.5 * tr + disc, lmin = 0.5 * tr - disc;
  return lmin >= config_.min_window_isotropy * lmax;
}

void FeatureTracker::detect(const cv::Mat& gray) {
  const int budget_left = config_.max_features - static_cast<int>(features_.size());
  if (budget_left <= 0) return;
  const int gc = config_.grid_cols, gr = config_.grid_rows, cells = gc * gr;
  if (static_cast<int>(share_.size()) != cells) {
    share_.assign(cells, 1.0);
    double wsum = 0;
    for (int c = 0; c < cells; ++c) {
      if (2 * (c / gc) >= gr) share_[c] = config_.lower_half_weight;
      wsum += share_[c];
    }
    for (auto& s : share_) s *= config_.max_features / wsum;
    barren_.assign(cells, 0);
  }
  auto cell_of = [&](float x, float y) {
    const int cx = std::clamp(static_cast<int>(x * gc / gray.cols), 0, gc - 1);
    const int cy = std::clamp(static_cast<int>(y * gr / gray.rows), 0, gr - 1);
    return cy * gc + cx;
  };
  count_.assign(cells, 0);
  for (const auto& f : features_) ++count_[cell_of(f.px.x, f.px.y)];
  auto starving = [&](int c) { return count_[c] < config_.refill_fraction * share_[c] && barren_[c] == 0; };
  bool any = false;
  for (int c = 0; c < cells; ++c) {
    if (barren_[c] > 0) --barren_[c];
    any = any || starving(c);
  }
  if (!any) return;
  const int min_dist = static_cast<int>(std::max(3.0, config_.min_distance_frac * gray.cols));
  // Spacing: a corner is refused within min_dist of a live track or of a corner taken before it.
  occupied_.create(gray.size(), CV_8UC1);
  occupied_.setTo(0);
  for (const auto& f : features_) cv::circle(occupied_, f.px, min_dist, cv::Scalar(255), -1);
  int added = 0;
  const int border = 4, margin = config_.window_px / 2 + 2;
  for (int c = 0; c < cells && added < budget_left; ++c) {
    const int want = static_cast<int>(std::ceil(share_[c])) - count_[c];
    if (!starving(c) || want <= 0) continue;
    const int cx = c % gc, cy = c / gc;
    const int x0 = std::max(border, cx * gray.cols / gc), x1 = std::min(gray.cols - border, (cx + 1) * gray.cols / gc);
    const int y0 = std::max(border, cy * gray.rows / gr), y1 = std::min(gray.rows - border, (cy + 1) * gray.rows / gr);
    if (x1 <= x0 || y1 <= y0) continue;
    // The cell with a margin: the LK-window gradients need half a window around a corner; the
    // eigenvalues need 2 px (the 3x3 block sum is extrapolated in the ROI's outermost pixel, the
    // 3x3 maximum reads one pixel beyond the cell; the Sobel reads the image outside the ROI).
    auto with_margin = [&](int m) {
      return cv::Rect(cv::Point(std::max(0, x0 - m), std::max(0, y0 - m)),
                      cv::Point(std::min(gray.cols, x1 + m), std::min(gray.rows, y1 + m)));
    };
    const cv::Rect roi = with_margin(margin), eroi = with_margin(2);
    const cv::Mat g = gray(roi);
    cv::cornerMinEigenVal(gray(eroi), eigen_, 3, 3);
    cv::dilate(eigen_, dilated_, cv::Mat());
    float cell_max = 0;
    for (int y = y0; y < y1; ++y) {
      const float* e = eigen_.ptr<float>(y - eroi.y);
      for (int x = x0; x < x1; ++x) cell_max = std::max(cell_max, e[x - eroi.x]);
    }
    if (cell_max < config_.min_eigen) {
      barren_[c] = config_.barren_recheck_frames;  // nothing trackable here: look again later
      continue;
    }
    if (config_.min_window_isotropy > 0) {
      cv::Sobel(g, gx_, CV_16S, 1, 0, 3);
      cv::Sobel(g, gy_, CV_16S, 0, 1, 3);
    }
    const float thr = std::max(static_cast<float>(config_.quality_level) * cell_max, static_cast<float>(config_.min_eigen));
    candidates_.clear();
    for (int y = y0; y < y1; ++y) {
      const float* e = eigen_.ptr<float>(y - eroi.y);
      const float* d = dilated_.ptr<float>(y - eroi.y);
      for (int x = x0; x < x1; ++x)
        if (e[x - eroi.x] >= thr && e[x - eroi.x] == d[x - eroi.x]) candidates_.push_back(Candidate{e[x - eroi.x], x, y});
    }
    std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
    int got = 0;
    for (const auto& k : candidates_) {
      if (got >= want || added >= budget_left) break;
      if (occupied_.at<unsigned char>(k.y, k.x) || !isotropic_window(k.x - roi.x, k.y - roi.y)) continue;
      cv::circle(occupied_, cv::Point(k.x, k.y), min_dist, cv::Scalar(255), -1);
      features_.push_back(Feature{next_id_++, cv::Point2f(static_cast<float>(k.x), static_cast<float>(k.y)), 0});
      ++got;
      ++added;
    }
  }
}

}  // namespace galibr::camera
