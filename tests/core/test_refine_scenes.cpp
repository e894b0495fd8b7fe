// Edge refinement on real-looking data: simulated sequences rendered in-process and the shared KITTI
// drive, from the true extrinsic perturbed by a GP-init-sized error (the refiner never sees the
// truth; it is used here to build the start and to judge). See refine_scene_support.hpp.
#include "core/geometry/se3.hpp"
#include "core/refine/edge_refiner.hpp"
#include "drivers/dataset.hpp"
#include "drivers/truth.hpp"
#include "tests/core/refine_scene_support.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>

using namespace galibr;
using geometry::deg2rad;
using geometry::rad2deg;

namespace {

struct Outcome {
  refine::RefineResult r;
  geometry::ExtrinsicError e;
  double seconds = 0;
};

Outcome run_refine(const CameraIntrinsics& K, const std::vector<refine::RefineKeyframe>& kfs, const Isometry3& T_true,
                   const Isometry3& T0, const char* tag) {
  Outcome o;
  refine::RefineConfig cfg;
  if (std::getenv("RF_CAUCHY")) cfg.cauchy = true;
  if (const char* r = std::getenv("RF_RADII")) {
    cfg.search_radii_px.clear();
    for (const char* q = r; *q;) { char* e; cfg.search_radii_px.push_back(std::strtod(q, &e)); q = *e ? e + 1 : e; }
  }
  if (const char* f = std::getenv("RF_HUBER")) cfg.huber_fraction = std::atof(f);
  if (const char* f = std::getenv("RF_ROTONLY")) cfg.rotation_only_above_px = std::atof(f);
  if (std::getenv("RF_NOBIAS")) cfg.occlusion.correct_sampling_bias = false;
  if (const char* f = std::getenv("RF_BIASMAX")) cfg.occlusion.max_bias_correction_px = std::atof(f);
  if (const char* f = std::getenv("RF_DENSE")) cfg.occlusion.dense_area_ratio = std::atof(f);
  const auto t0 = std::chrono::steady_clock::now();
  o.r = refine::refine_extrinsic(cfg, K, kfs, T0);
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.e = geometry::extrinsic_error(o.r.T_camera_lidar, T_true);
  const auto e0 = geometry::extrinsic_error(T0, T_true);
  std::printf("[refine %s] start %.1f %.1f %.1f cm %.2f %.2f %.2f deg -> %.2f %.2f %.2f cm %.3f %.3f %.3f deg; %s; "
              "%s; inl %d/%d (%.2f) segs %d res %.2f px; sigma %.2f %.2f %.2f cm %.3f %.3f %.3f deg; %.2f s\n",
              tag, 100 * e0.translation.x(), 100 * e0.translation.y(), 100 * e0.translation.z(), rad2deg(e0.rpy.x()),
              rad2deg(e0.rpy.y()), rad2deg(e0.rpy.z()), 100 * o.e.translation.x(), 100 * o.e.translation.y(),
              100 * o.e.translation.z(), rad2deg(o.e.rpy.x()), rad2deg(o.e.rpy.y()), rad2deg(o.e.rpy.z()),
              to_string(o.r.status), o.r.reason.c_str(), o.r.figures.inliers, o.r.figures.edge_points,
              o.r.figures.inlier_ratio, o.r.figures.segments_used, o.r.figures.residual_px, 100 * o.r.sigma[0],
              100 * o.r.sigma[1], 100 * o.r.sigma[2], rad2deg(o.r.sigma[3]), rad2deg(o.r.sigma[4]),
              rad2deg(o.r.sigma[5]), o.seconds);
  for (const auto& l : o.r.level_stats)
    std::printf("    level r=%.0f edge points %d matches %d rms %.2f px\n", l.radius_px, l.edge_points, l.matches, l.rms_px);
  return o;
}

// GALIBR_REFINE_DUMP=prefix: writes keyframe images with ELSED segments (green) and occlusion edge
// points at the true extrinsic (red) for looking at.
void dump(const CameraIntrinsics& K, const std::vector<refine::RefineKeyframe>& kfs, const Isometry3& T, const char* tag) {
  const char* prefix = std::getenv("GALIBR_REFINE_DUMP");
  if (prefix == nullptr) return;
  refine::ElsedDetector det({}, K.width, K.height);
  refine::OcclusionEdgeExtractor ex;
  std::vector<refine::OcclusionEdgePoint> edges;
  for (std::size_t i = 0; i < kfs.size() && i < 3; ++i) {
    cv::Mat vis;
    cv::cvtColor(kfs[i].image, vis, cv::COLOR_GRAY2BGR);
    for (const auto& sg : det.detect(kfs[i].image))
      if (sg.length() >= 20) cv::line(vis, cv::Point2f(sg.x0, sg.y0), cv::Point2f(sg.x1, sg.y1), cv::Scalar(0, 255, 0), 1);
    ex.extract(K, kfs[i].points, T, edges, kfs[i].ground.empty() ? nullptr : &kfs[i].ground);
    std::printf("  dump %s %zu: cell %d px, %zu edge points\n", tag, i, ex.last_cell_px(), edges.size());
    for (const auto& e : edges) {
      const cv::Point2f p(e.pixel.x(), e.pixel.y());
      cv::circle(vis, p, 2, e.tangent_valid ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 0, 255), -1);
      if (e.tangent_valid) cv::line(vis, p, p + 6 * cv::Point2f(e.normal.x(), e.normal.y()), cv::Scalar(255, 128, 0), 1);
    }
    cv::imwrite(std::string(prefix) + tag + "_" + std::to_string(i) + ".png", vis);
  }
}

bool wrong(const geometry::ExtrinsicError& e) {
  return e.translation.cwiseAbs().maxCoeff() > 0.05 || rad2deg(e.rpy.cwiseAbs().maxCoeff()) > 1.0;
}

}  // namespace

TEST(RefineSim, DebugCarUrban) {
  const int nk = std::getenv("RF_NK") ? std::atoi(std::getenv("RF_NK")) : 6;
  const auto sk = test::sim_keyframes("car_urban", 1, nk, 60 / nk);
  const auto& s = *sk.scenario;
  dump(s.camera.intrinsics, sk.keyframes, s.T_camera_lidar, "car_urban");
  run_refine(s.camera.intrinsics, sk.keyframes, s.T_camera_lidar, s.T_camera_lidar, "car_urban truth");
  run_refine(s.camera.intrinsics, sk.keyframes, s.T_camera_lidar, test::perturbed_start(s.T_camera_lidar, 2.0, 0.15, 1),
             "car_urban perturbed");
}

TEST(RefineSim, DebugForest) {
  const int nk = std::getenv("RF_NK") ? std::atoi(std::getenv("RF_NK")) : 6;
  const auto sk = test::sim_keyframes("quadruped_forest", 1, nk, 96 / nk);
  const auto& s = *sk.scenario;
  dump(s.camera.intrinsics, sk.keyframes, s.T_camera_lidar, "forest");
  run_refine(s.camera.intrinsics, sk.keyframes, s.T_camera_lidar, s.T_camera_lidar, "forest truth");
  run_refine(s.camera.intrinsics, sk.keyframes, s.T_camera_lidar, test::perturbed_start(s.T_camera_lidar, 2.0, 0.15, 1),
             "forest perturbed");
}

TEST(RefineKitti, Debug) {
  GALIBR_REQUIRE_SHARED("kitti_raw_2011_09_26/2011_09_26/sfnd_sync");
  const auto root = test::shared_data() / "kitti_raw_2011_09_26";
  drivers::OpenOptions opt;
  opt.quiet = true;
  auto seq = drivers::open_sequence(root / "2011_09_26/sfnd_sync", opt);
  const drivers::Truth truth = drivers::load_truth(root / "2011_09_26");
  const std::vector<Isometry3> ref = drivers::read_kitti_poses(root / "reference_poses_kiss_icp.txt");
  const std::size_t n = std::min(seq->info().lidar_count, ref.size());
  ASSERT_GT(n, 20u);
  // Reference trajectory: pose i at the middle of sweep i.
  std::vector<std::int64_t> mid(n);
  const std::int64_t half_sweep = 50'000'000;
  for (std::size_t i = 0; i < n; ++i) mid[i] = seq->lidar_stamp_ns(i) + half_sweep;
  const test::PoseAt pose = [&](std::int64_t t) {
    if (t <= mid.front()) return ref.front();
    if (t >= mid.back()) return ref.back();
    const std::size_t b = static_cast<std::size_t>(std::upper_bound(mid.begin(), mid.end(), t) - mid.begin());
    const double u = static_cast<double>(t - mid[b - 1]) / static_cast<double>(mid[b] - mid[b - 1]);
    return test::interpolate_pose(ref[b - 1], ref[b], u);
  };
  std::vector<refine::RefineKeyframe> kfs;
  for (std::size_t c = 2; c + 2 < n; c += 6) {
    test::KeyframeBuilder b;
    for (std::size_t j = c - 2; j <= c + 2; ++j) {
      const LidarScan scan = seq->lidar(j);
      test::RawScan raw;
      raw.stamp_ns = scan.stamp_ns;
      for (const auto& p : scan.points) {
        raw.points.emplace_back(p.x, p.y, p.z);
        raw.times_ns.push_back(scan.stamp_ns + static_cast<std::int64_t>(p.time_s * 1e9));
      }
      b.add_scan(raw);
    }
    const CameraFrame f = seq->frame(c);
    kfs.push_back(b.keyframe(f.image, f.stamp_ns, pose));
  }
  const CameraIntrinsics& K = seq->intrinsics();
  dump(K, kfs, truth.T_camera_lidar, "kitti");
  run_refine(K, kfs, truth.T_camera_lidar, truth.T_camera_lidar, "kitti truth");
  run_refine(K, kfs, truth.T_camera_lidar, test::perturbed_start(truth.T_camera_lidar, 2.0, 0.15, 1), "kitti perturbed");
}
