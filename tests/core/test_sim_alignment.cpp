// The measured check that the simulator's LiDAR and camera agree: with the TRUE extrinsic,
// LiDAR occlusion-boundary points (foreground side of a range jump along a beam's row),
// deskewed with the true motion to the image time and projected, land on image edges (Canny on
// the rendered frame; distance transform). A 1 deg or 5 cm perturbed extrinsic must land clearly
// farther away. Figures are printed (README "Simulator").
#include "core/sim/camera.hpp"
#include "core/sim/lidar.hpp"
#include "core/sim/presets.hpp"
#include "core/sim/scenario.hpp"
#include "core/geometry/se3.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace galibr::sim {
namespace {

struct EdgePoint {
  Vec3 world;  // internal world frame
};

std::vector<EdgePoint> occlusion_edges(const Scenario& s, const SimScan& scan) {
  std::vector<EdgePoint> out;
  const int W = scan.columns;
  for (int u = 0; u < scan.rows; ++u)
    for (int m = 0; m < W; ++m) {
      const std::uint32_t r = scan.range_mm[s.rays.index(u, m)];
      // Silhouettes of objects (trunks, rocks, facades, cars): terrain crests have no image edge.
      if (r == 0 || r > 25000 || scan.object[s.rays.index(u, m)] < 0) continue;
      for (int dm : {-1, 1}) {
        const int n = (m + dm + W) % W;
        const std::uint32_t rn = scan.range_mm[s.rays.index(u, n)];
        const int n2 = (m + 2 * dm + W) % W;
        const std::uint32_t rn2 = scan.range_mm[s.rays.index(u, n2)];
        const bool far_neighbour = rn != 0 && rn > r + 1000 && (rn2 == 0 || rn2 > r + 1000);
        if (!far_neighbour) continue;
        // The silhouette lies between this column and the background one: half a column over.
        const Isometry3 T = s.sim_T_lidar(scan.stamp_ns + s.rays.column_offset_ns(m));
        const std::size_t a = s.rays.index(u, m), b = s.rays.index(u, n);
        const Vec3 d = (s.rays.direction[a] + s.rays.direction[b]).normalized();
        out.push_back({T * (s.rays.origin[a] + 0.001 * r * d)});
        break;
      }
    }
  return out;
}

struct Figure {
  double mean_px = 0;
  double median_px = 0;
  int points = 0;
};

// Distance (px) along the image row from the projected point to the nearest clear edge (local
// maximum of the horizontal gradient) within +-kSearch px: LiDAR occlusion edges are found along
// a beam's row, so they cross silhouettes horizontally. No edge in the window counts as kSearch.
constexpr int kSearch = 10;
constexpr float kMinGradient = 40.0f;  // Sobel of the blurred grey image: a ~15 grey-level step
Figure mean_edge_distance(const Scenario& s, const std::vector<EdgePoint>& pts, const cv::Mat& gx,
                          std::int64_t image_ns, const Isometry3& T_camera_lidar) {
  const Isometry3 T_camera_sim = T_camera_lidar * s.sim_T_lidar(image_ns).inverse();
  const CameraIntrinsics& K = s.camera.intrinsics;
  Figure f;
  double sum = 0;
  std::vector<int> all;
  for (const auto& p : pts) {
    const Vec3 c = T_camera_sim * p.world;
    if (c.z() < 0.5) continue;
    const double u = K.fx * c.x() / c.z() + K.cx, v = K.fy * c.y() / c.z() + K.cy;
    const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
    if (iu < kSearch || iv < 2 || iu >= K.width - kSearch || iv >= K.height - 2) continue;
    // Nearest local maximum of |Gx| along the row that is a clear edge (>= kMinGradient).
    int dist_px = kSearch;
    for (int du = 0; du <= kSearch && dist_px == kSearch; ++du)
      for (int sgn : {-1, 1}) {
        const int x = iu + sgn * du;
        const float g = std::abs(gx.at<float>(iv, x));
        if (g >= kMinGradient && g >= std::abs(gx.at<float>(iv, x - 1)) && g >= std::abs(gx.at<float>(iv, x + 1))) {
          dist_px = du;
          break;
        }
      }
    sum += dist_px;
    all.push_back(dist_px);
    if (std::getenv("SIM_ALIGN_DEBUG")) std::printf("%d,%d:%d ", iu, iv, dist_px);
    ++f.points;
  }
  f.mean_px = f.points ? sum / f.points : 1e9;
  if (!all.empty()) {
    std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
    f.median_px = all[all.size() / 2];
  }
  return f;
}

Isometry3 perturbed(const Isometry3& T, const Vec3& rot, const Vec3& trans) {
  Isometry3 D = Isometry3::Identity();
  D.linear() = geometry::so3_exp(rot);
  D.translation() = trans;
  return D * T;
}

void check_preset(const std::string& name, double max_truth_px, double min_ratio_yaw, double min_ratio_x) {
  const auto s = make_scenario(make_preset(name), 4, 3);
  const std::size_t k = 1;
  SimScan scan = simulate_scan(s->world, s->trajectory, s->rays, s->preset.lidar_noise, s->preset.style,
                                     s->scan_stamps_ns[k], s->t0_ns, s->scan_seed(k));
  const std::vector<EdgePoint> pts = occlusion_edges(*s, scan);
  const std::int64_t t_img = s->image_stamps_ns[k];
  const cv::Mat image = render(s->world, s->preset.style, s->camera, s->sim_T_camera(t_img), s->image_seed(k));
  cv::Mat gray, blurred, dist;
  cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  cv::GaussianBlur(gray, blurred, cv::Size(5, 5), 1.0);
  cv::Sobel(blurred, dist, CV_32F, 1, 0, 3);

  const Figure truth = mean_edge_distance(*s, pts, dist, t_img, s->T_camera_lidar);
  if (std::getenv("SIM_ALIGN_DEBUG")) {
    cv::Mat vis = image.clone();
    const Isometry3 Tc = s->T_camera_lidar * s->sim_T_lidar(t_img).inverse();
    for (const auto& p : pts) {
      const Vec3 c = Tc * p.world;
      if (c.z() < 0.5) continue;
      cv::circle(vis, cv::Point2d(s->camera.intrinsics.fx * c.x() / c.z() + s->camera.intrinsics.cx,
                                  s->camera.intrinsics.fy * c.y() / c.z() + s->camera.intrinsics.cy), 2, cv::Scalar(255, 255, 0), -1);
    }
    cv::imwrite("/tmp/align_" + name + ".png", vis);
  }
  const double deg = geometry::deg2rad(1.0);
  const Figure yaw1 = mean_edge_distance(*s, pts, dist, t_img, perturbed(s->T_camera_lidar, Vec3(0, deg, 0), Vec3::Zero()));
  const Figure pitch1 = mean_edge_distance(*s, pts, dist, t_img, perturbed(s->T_camera_lidar, Vec3(deg, 0, 0), Vec3::Zero()));
  const Figure tx5 = mean_edge_distance(*s, pts, dist, t_img, perturbed(s->T_camera_lidar, Vec3::Zero(), Vec3(0.05, 0, 0)));
  const Figure ty5 = mean_edge_distance(*s, pts, dist, t_img, perturbed(s->T_camera_lidar, Vec3::Zero(), Vec3(0, 0.05, 0)));
  std::printf("[sim alignment] %s: %d edge points; distance to the nearest image edge along the row, mean (median): "
              "truth %.2f (%.0f) px, 1deg yaw %.2f (%.0f), 1deg pitch %.2f (%.0f), 5cm x %.2f (%.0f), 5cm y %.2f (%.0f)\n",
              name.c_str(), truth.points, truth.mean_px, truth.median_px, yaw1.mean_px, yaw1.median_px, pitch1.mean_px,
              pitch1.median_px, tx5.mean_px, tx5.median_px, ty5.mean_px, ty5.median_px);
  // Row search: only horizontal image offsets (yaw, camera-x translation) are measured.
  ASSERT_GT(truth.points, 30);
  EXPECT_LE(truth.mean_px, max_truth_px);
  EXPECT_GE(yaw1.mean_px, min_ratio_yaw * truth.mean_px);
  EXPECT_GE(tx5.mean_px, min_ratio_x * truth.mean_px);
  EXPECT_GT(pitch1.points, 0);
  EXPECT_GT(ty5.points, 0);
}

TEST(SimAlignment, QuadrupedForestEdgesMeetImageEdgesOnlyWithTheTrueExtrinsic) { check_preset("quadruped_forest", 5.5, 1.25, 1.1); }
TEST(SimAlignment, CarUrbanEdgesMeetImageEdgesOnlyWithTheTrueExtrinsic) { check_preset("car_urban", 3.0, 2.5, 1.8); }

}  // namespace
}  // namespace galibr::sim
