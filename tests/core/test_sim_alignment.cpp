// The measured check that the simulator's LiDAR and camera agree: with the TRUE extrinsic,
// LiDAR occlusion-boundary points (foreground side of a range jump along a beam's row),
// deskewed with the true motion to the image time and projected, land on image edges (maxima of
// the horizontal gradient along the row). A 1 deg or 5 cm perturbed extrinsic must land clearly
// farther away. Figures are printed (README "Simulator"): the share of points with an image edge
// within 2 px, and the mean distance, pooled over three scan/image pairs, two seeds per preset.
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
#include <initializer_list>
#include <string>
#include <vector>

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
  double within_2px = 0;  // share of points with an image edge within 2 px
  int points = 0;
};

// Distance (px) along the image row from the projected point to the nearest clear edge (local
// maximum of the horizontal gradient) within +-kSearch px: LiDAR occlusion edges are found along
// a beam's row, so they cross silhouettes horizontally. No edge in the window counts as kSearch.
constexpr int kSearch = 10;
constexpr float kMinGradient = 40.0f;  // Sobel of the blurred grey image: a ~15 grey-level step
void edge_distances(const Scenario& s, const std::vector<EdgePoint>& pts, const cv::Mat& gx, std::int64_t image_ns,
                    const Isometry3& T_camera_lidar, std::vector<int>& all) {
  const Isometry3 T_camera_sim = T_camera_lidar * s.sim_T_lidar(image_ns).inverse();
  const CameraIntrinsics& K = s.camera.intrinsics;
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
    all.push_back(dist_px);
  }
}

Figure summarise(std::vector<int> all) {
  Figure f;
  f.points = static_cast<int>(all.size());
  double sum = 0;
  for (int d : all) sum += d;
  f.mean_px = f.points ? sum / f.points : 1e9;
  f.within_2px = f.points ? static_cast<double>(std::count_if(all.begin(), all.end(), [](int d) { return d <= 2; })) / f.points : 0;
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

// Pools the edge points of several scan/image pairs of two sequences: a single pair of a sparse
// scene holds too few silhouettes for a stable figure, and which silhouettes a sequence's camera
// sees (view-independent box edges or curved ones) moves one sequence's share by +-0.2.
void check_preset(const std::string& name, std::initializer_list<std::uint64_t> seeds) {
  constexpr int kPairs = 3;
  constexpr std::size_t kCandidates = 5;  // truth, 1 deg yaw, 1 deg pitch, 5 cm x, 5 cm y
  std::vector<std::vector<int>> dist(kCandidates);
  int sequences = 0;
  for (const std::uint64_t seed : seeds) {
    ++sequences;
    const auto s = make_scenario(make_preset(name), seed, kPairs + 1);
    const double deg = geometry::deg2rad(1.0);
    const Isometry3 T = s->T_camera_lidar;
    const std::vector<Isometry3> candidates = {T, perturbed(T, Vec3(0, deg, 0), Vec3::Zero()),
                                               perturbed(T, Vec3(deg, 0, 0), Vec3::Zero()),
                                               perturbed(T, Vec3::Zero(), Vec3(0.05, 0, 0)),
                                               perturbed(T, Vec3::Zero(), Vec3(0, 0.05, 0))};
    for (int k = 1; k <= kPairs; ++k) {
      const SimScan scan = simulate_scan(s->world, s->trajectory, s->rays, s->preset.lidar_noise, s->preset.style,
                                         s->scan_stamps_ns[k], s->t0_ns, s->scan_seed(k));
      const std::vector<EdgePoint> pts = occlusion_edges(*s, scan);
      const std::int64_t t_img = s->image_stamps_ns[k];
      const cv::Mat image = render(s->world, s->preset.style, s->camera, s->sim_T_camera(t_img), s->image_seed(k));
      cv::Mat gray, blurred, gx;
      cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
      cv::GaussianBlur(gray, blurred, cv::Size(5, 5), 1.0);
      cv::Sobel(blurred, gx, CV_32F, 1, 0, 3);
      for (std::size_t c = 0; c < candidates.size(); ++c) edge_distances(*s, pts, gx, t_img, candidates[c], dist[c]);
      if (std::getenv("SIM_ALIGN_DEBUG") && k == 1) {
        cv::Mat vis = image.clone();
        const Isometry3 Tc = T * s->sim_T_lidar(t_img).inverse();
        for (const auto& p : pts) {
          const Vec3 c = Tc * p.world;
          if (c.z() < 0.5) continue;
          cv::circle(vis, cv::Point2d(s->camera.intrinsics.fx * c.x() / c.z() + s->camera.intrinsics.cx,
                                      s->camera.intrinsics.fy * c.y() / c.z() + s->camera.intrinsics.cy),
                     2, cv::Scalar(255, 255, 0), -1);
        }
        cv::imwrite("/tmp/align_" + name + "_" + std::to_string(seed) + ".png", vis);
      }
    }
  }
  const Figure truth = summarise(dist[0]), yaw1 = summarise(dist[1]), pitch1 = summarise(dist[2]),
               tx5 = summarise(dist[3]), ty5 = summarise(dist[4]);
  std::printf("[sim alignment] %s, %d sequences: %d edge points; distance to the nearest image edge along the row, mean "
              "(median) [share within 2 px]: truth %.2f (%.0f) [%.2f] px, 1deg yaw %.2f (%.0f) [%.2f], 1deg pitch %.2f "
              "(%.0f) [%.2f], 5cm x %.2f (%.0f) [%.2f], 5cm y %.2f (%.0f) [%.2f]\n",
              name.c_str(), sequences, truth.points, truth.mean_px, truth.median_px,
              truth.within_2px, yaw1.mean_px, yaw1.median_px, yaw1.within_2px, pitch1.mean_px, pitch1.median_px,
              pitch1.within_2px, tx5.mean_px, tx5.median_px, tx5.within_2px, ty5.mean_px, ty5.median_px, ty5.within_2px);
  // Row search: only horizontal image offsets (yaw, camera-x translation) are measured; the
  // vertical ones are printed for information.
  ASSERT_GE(truth.points, 20);
  EXPECT_GE(truth.within_2px, 0.45);
  EXPECT_LE(yaw1.within_2px, 0.6 * truth.within_2px);
  EXPECT_LE(tx5.within_2px, 0.8 * truth.within_2px);
  EXPECT_GE(yaw1.mean_px, 1.2 * truth.mean_px);
}

TEST(SimAlignment, QuadrupedForestEdgesMeetImageEdgesOnlyWithTheTrueExtrinsic) {
  check_preset("quadruped_forest", {4, 9});
}
TEST(SimAlignment, CarUrbanEdgesMeetImageEdgesOnlyWithTheTrueExtrinsic) {
  check_preset("car_urban", {4, 9});
}
TEST(SimAlignment, QuadrupedRoughEdgesMeetImageEdgesOnlyWithTheTrueExtrinsic) {
  check_preset("quadruped_rough", {4, 9});
}
TEST(SimAlignment, CarRuralEdgesMeetImageEdgesOnlyWithTheTrueExtrinsic) {
  check_preset("car_rural", {4, 9});
}

}  // namespace
}  // namespace galibr::sim
