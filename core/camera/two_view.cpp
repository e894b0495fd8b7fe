#include "core/camera/two_view.hpp"

#include <opencv2/calib3d.hpp>

namespace galibr::camera {

TwoViewResult estimate_two_view(const std::vector<Eigen::Vector2d>& a,
                                const std::vector<Eigen::Vector2d>& b, double focal_px,
                                const TwoViewConfig& config) {
  TwoViewResult out;
  if (a.size() != b.size() || static_cast<int>(a.size()) < std::max(8, config.min_inliers)) return out;
  std::vector<cv::Point2d> pa, pb;
  pa.reserve(a.size());
  pb.reserve(b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    pa.emplace_back(a[i].x(), a[i].y());
    pb.emplace_back(b[i].x(), b[i].y());
  }
  cv::Mat mask;
  const cv::Mat E = cv::findEssentialMat(pa, pb, 1.0, cv::Point2d(0, 0), cv::RANSAC, config.confidence,
                                         config.ransac_threshold_px / focal_px, mask);
  if (E.empty() || E.rows != 3 || E.cols != 3) return out;
  cv::Mat R, t;
  const int good = cv::recoverPose(E, pa, pb, R, t, 1.0, cv::Point2d(0, 0), mask);
  if (good < config.min_inliers) return out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.T_b_a.linear()(r, c) = R.at<double>(r, c);
    out.T_b_a.translation()(r) = t.at<double>(r);
  }
  out.inlier.assign(a.size(), 0);
  for (int i = 0; i < mask.rows; ++i) out.inlier[i] = mask.at<unsigned char>(i) ? 1 : 0;
  out.inliers = good;
  out.ok = true;
  return out;
}

}  // namespace galibr::camera
