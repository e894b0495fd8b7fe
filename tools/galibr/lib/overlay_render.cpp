#include "tools/galibr/lib/overlay_render.hpp"

#include "core/geometry/projection.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace galibr::tools {
namespace {

// TURBO lookup (256 entries) computed once through OpenCV's colormap.
const cv::Mat& turbo_lut() {
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8UC1);
    for (int i = 0; i < 256; ++i) ramp.at<std::uint8_t>(0, i) = static_cast<std::uint8_t>(i);
    cv::Mat out;
    cv::applyColorMap(ramp, out, cv::COLORMAP_TURBO);
    return out;
  }();
  return lut;
}

cv::Vec3b depth_colour(double depth, double lo, double hi) {
  double f = (std::log(std::max(depth, lo)) - std::log(lo)) / (std::log(hi) - std::log(lo));
  f = std::clamp(f, 0.0, 1.0);
  // near = red end of TURBO (255), far = blue end (0)
  const int idx = static_cast<int>(std::lround((1.0 - f) * 255.0));
  return turbo_lut().at<cv::Vec3b>(0, idx);
}

void draw_legend(cv::Mat& img, double lo, double hi) {
  const int w = std::min(260, img.cols / 3), h = 10, x0 = img.cols - w - 12, y0 = img.rows - h - 22;
  if (x0 < 0 || y0 < 0) return;
  cv::rectangle(img, {x0 - 6, y0 - 6}, {x0 + w + 6, y0 + h + 20}, cv::Scalar(0, 0, 0), cv::FILLED);
  for (int i = 0; i < w; ++i) {
    const double d = std::exp(std::log(lo) + (std::log(hi) - std::log(lo)) * i / (w - 1));
    const cv::Vec3b c = depth_colour(d, lo, hi);
    cv::line(img, {x0 + i, y0}, {x0 + i, y0 + h}, cv::Scalar(c[0], c[1], c[2]));
  }
  char a[32], b[32];
  std::snprintf(a, sizeof a, "%.0f m", lo);
  std::snprintf(b, sizeof b, "%.0f m (depth, log scale)", hi);
  cv::putText(img, a, {x0, y0 + h + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  int base = 0;
  const cv::Size sz = cv::getTextSize(b, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &base);
  cv::putText(img, b, {x0 + w - sz.width, y0 + h + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
}

}  // namespace

cv::Mat render_overlay(const cv::Mat& image, const std::vector<LidarPoint>& points, const CameraIntrinsics& K,
                       const Isometry3& T_camera_lidar, const OverlayOptions& options, OverlayStats* stats) {
  cv::Mat out;
  if (image.channels() == 1) cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  else out = image.clone();
  // Darken the photo a little so the points stand out.
  out.convertTo(out, -1, 0.7, 0);
  geometry::ProjectionOptions po;
  po.min_depth_m = 0.3;
  auto px = geometry::project_points(points, K, T_camera_lidar, po);
  // Far first so near points stay on top.
  std::sort(px.begin(), px.end(), [](const auto& a, const auto& b) { return a.depth_m > b.depth_m; });
  for (const auto& p : px) {
    const cv::Vec3b c = depth_colour(p.depth_m, options.min_depth_m, options.max_depth_m);
    const cv::Point q(static_cast<int>(std::lround(p.u)), static_cast<int>(std::lround(p.v)));
    if (options.point_radius_px <= 0) out.at<cv::Vec3b>(q) = c;
    else cv::circle(out, q, options.point_radius_px, cv::Scalar(c[0], c[1], c[2]), cv::FILLED, cv::LINE_8);
  }
  if (stats) {
    stats->points_in = points.size();
    stats->points_drawn = px.size();
  }
  if (options.max_width_px > 0 && out.cols > options.max_width_px) {
    const double s = static_cast<double>(options.max_width_px) / out.cols;
    cv::resize(out, out, cv::Size(), s, s, cv::INTER_AREA);
  }
  if (!options.caption.empty()) {
    const double scale = out.cols >= 900 ? 0.5 : 0.4;
    cv::rectangle(out, {0, 0}, {out.cols, 20}, cv::Scalar(0, 0, 0), cv::FILLED);
    cv::putText(out, options.caption, {6, 14}, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1,
                cv::LINE_AA);
  }
  draw_legend(out, options.min_depth_m, options.max_depth_m);
  return out;
}

}  // namespace galibr::tools
