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

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>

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
    std::printf("    level r=%.0f edge points %d matches %d rms %.2f px, %d iterations\n", l.radius_px, l.edge_points,
                l.matches, l.rms_px, l.iterations);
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

// KITTI keyframes: every 6th frame, each with the scans +-2 around it, motion-compensated with the
// KISS-ICP reference trajectory shipped with the data (a stand-in for the calibrator's odometry).
std::vector<refine::RefineKeyframe> kitti_keyframes(CameraIntrinsics* K, Isometry3* T_true) {
  const auto root = test::shared_data() / "kitti_raw_2011_09_26";
  drivers::OpenOptions opt;
  opt.quiet = true;
  auto seq = drivers::open_sequence(root / "2011_09_26/sfnd_sync", opt);
  const drivers::Truth truth = drivers::load_truth(root / "2011_09_26");
  const std::vector<Isometry3> ref = drivers::read_kitti_poses(root / "reference_poses_kiss_icp.txt");
  const std::size_t n = std::min(seq->info().lidar_count, ref.size());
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
  *K = seq->intrinsics();
  *T_true = truth.T_camera_lidar;
  dump(*K, kfs, truth.T_camera_lidar, "kitti");
  return kfs;
}

// From GP-init-sized starts the refinement either converges within the KITTI targets or says
// not_converged; never a wrong answer reported converged. Measured (README): starts 1 and 3 are
// reported converged (1.44/0.21/1.19 cm, 0.07/0.06/0.05 deg and 1.07/0.99/0.89 cm, 0.16/0.00/0.07
// deg); start 2 ends at 3.6 cm / 0.47 deg (halves disagree by 4 cm) and start 4 in a local minimum
// (y +9 cm); both are rejected by the subset gate.
TEST(RefineKitti, FromGpInitSizedStartsConvergedMeansWithinTargets) {
  GALIBR_REQUIRE_SHARED("kitti_raw_2011_09_26/2011_09_26/sfnd_sync");
  CameraIntrinsics K;
  Isometry3 T_true;
  const auto kfs = kitti_keyframes(&K, &T_true);
  ASSERT_GE(kfs.size(), 10u);
  // GP-init-sized errors: 1.5-2 deg and 10-17 cm in random directions.
  const double deg[] = {2.0, 1.5, 2.0, 1.5};
  const double m[] = {0.15, 0.17, 0.10, 0.12};
  int converged = 0;
  for (int i = 0; i < 4; ++i) {
    const Outcome o = run_refine(K, kfs, T_true, test::perturbed_start(T_true, deg[i], m[i], 1 + i), "kitti");
    EXPECT_FALSE(o.r.status == CalibrationStatus::kConverged && wrong(o.e)) << "wrong answer reported converged";
    if (o.r.status != CalibrationStatus::kConverged) {
      EXPECT_FALSE(o.r.reason.empty());
      continue;
    }
    ++converged;
    for (int a = 0; a < 3; ++a) {
      EXPECT_LT(std::abs(o.e.translation[a]), 0.02) << "start " << i << " axis " << a;
      EXPECT_LT(rad2deg(std::abs(o.e.rpy[a])), 0.3) << "start " << i << " axis " << a;
    }
  }
  EXPECT_GE(converged, 1);
}

TEST(RefineKitti, FarStartIsNeverReportedConvergedWrong) {
  GALIBR_REQUIRE_SHARED("kitti_raw_2011_09_26/2011_09_26/sfnd_sync");
  CameraIntrinsics K;
  Isometry3 T_true;
  const auto kfs = kitti_keyframes(&K, &T_true);
  for (int i = 0; i < 3; ++i) {
    const Outcome o = run_refine(K, kfs, T_true, test::perturbed_start(T_true, 6.0, 0.5, 11 + i), "kitti far");
    EXPECT_FALSE(o.r.status == CalibrationStatus::kConverged && wrong(o.e)) << "wrong answer reported converged";
  }
}

// CI: a simulated street (car rig), 8 keyframes 0.6 s apart, each with the scans within +-0.05 s,
// start 2 deg / 15 cm off. Measured: rotation to 0.21/0.40/0.09 deg, translation 9.4/3.3/4.4 cm, not
// converged (the halves disagree by 25 cm): the translation basin is not reached on this sequence
// (README). Asserted: the rotation is pulled in (each axis < 0.6 deg, from 2 deg), and no wrong
// answer is reported converged.
TEST(RefineSim, SimulatedStreetPullsInTheRotationAndStaysHonest) {
  const auto sk = test::sim_keyframes("car_urban", 2, 8, 6, 0.05);
  const sim::Scenario& s = *sk.scenario;
  dump(s.camera.intrinsics, sk.keyframes, s.T_camera_lidar, "car_urban");
  const Isometry3 T0 = test::perturbed_start(s.T_camera_lidar, 2.0, 0.15, 2);
  const Outcome o = run_refine(s.camera.intrinsics, sk.keyframes, s.T_camera_lidar, T0, "car_urban seed 2");
  EXPECT_FALSE(o.r.status == CalibrationStatus::kConverged && wrong(o.e)) << "wrong answer reported converged";
  for (int a = 0; a < 3; ++a) EXPECT_LT(rad2deg(std::abs(o.e.rpy[a])), 0.6) << "axis " << a;
  if (o.r.status == CalibrationStatus::kConverged) {
    for (int a = 0; a < 3; ++a) EXPECT_LT(std::abs(o.e.translation[a]), 0.03) << "axis " << a;
  }
}

// The simulator table (issue 5): every preset x 5 seeds from GP-init-sized starts. Heavy (minutes):
// runs only with GALIBR_REFINE_SIM_EVAL=1; prints one line per run and the per-axis median / worst.
TEST(RefineSim, PresetsTable) {
  if (std::getenv("GALIBR_REFINE_SIM_EVAL") == nullptr) GTEST_SKIP() << "set GALIBR_REFINE_SIM_EVAL=1 to run";
  int wrong_converged = 0, converged = 0, runs = 0;
  for (const std::string& preset : sim::preset_names()) {
    std::vector<std::array<double, 6>> errs;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const bool car = preset.rfind("car", 0) == 0;
      const auto sk = test::sim_keyframes(preset, seed, 10, car ? 6 : 10, car ? 0.05 : 0.15);
      const sim::Scenario& s = *sk.scenario;
      const Outcome o = run_refine(s.camera.intrinsics, sk.keyframes, s.T_camera_lidar,
                                   test::perturbed_start(s.T_camera_lidar, 2.0, 0.15, static_cast<unsigned>(seed)),
                                   (preset + " seed " + std::to_string(seed)).c_str());
      ++runs;
      if (o.r.status == CalibrationStatus::kConverged) {
        ++converged;
        if (wrong(o.e)) ++wrong_converged;
      }
      errs.push_back({std::abs(o.e.translation.x()), std::abs(o.e.translation.y()), std::abs(o.e.translation.z()),
                      rad2deg(std::abs(o.e.rpy.x())), rad2deg(std::abs(o.e.rpy.y())), rad2deg(std::abs(o.e.rpy.z()))});
    }
    std::array<double, 6> med{}, worst{};
    for (int a = 0; a < 6; ++a) {
      std::vector<double> v;
      for (const auto& e : errs) v.push_back(e[static_cast<std::size_t>(a)]);
      std::sort(v.begin(), v.end());
      med[static_cast<std::size_t>(a)] = v[v.size() / 2];
      worst[static_cast<std::size_t>(a)] = v.back();
    }
    std::printf("[refine table] %s: median %.1f %.1f %.1f cm %.2f %.2f %.2f deg; worst %.1f %.1f %.1f cm %.2f %.2f %.2f deg\n",
                preset.c_str(), 100 * med[0], 100 * med[1], 100 * med[2], med[3], med[4], med[5], 100 * worst[0],
                100 * worst[1], 100 * worst[2], worst[3], worst[4], worst[5]);
  }
  std::printf("[refine table] %d runs, %d converged, %d wrong answers reported converged\n", runs, converged,
              wrong_converged);
  EXPECT_EQ(wrong_converged, 0);
}

namespace {
// Signed distance (px) of edge point e (pixel p, normal nb towards the background) from the nearest
// ELSED segment within 4 px that runs along its tangent (within 0.35 rad) and spans it (3 px margin),
// positive towards the background. False when there is none.
bool segment_offset(const refine::OcclusionEdgePoint& e, const Eigen::Vector2d& p, const Eigen::Vector2d& nb,
                    const std::vector<refine::LineSegment>& segs, double min_length_px, double* offset) {
  double best = 4.0;
  for (const auto& s : segs) {
    if (s.length() < min_length_px) continue;
    const Eigen::Vector2d a(s.x0, s.y0), b(s.x1, s.y1);
    const Eigen::Vector2d d = (b - a).normalized();
    if (std::abs(d.dot(e.tangent.cast<double>())) < std::cos(0.35)) continue;
    const double along = (p - a).dot(d);
    if (along < -3 || along > (b - a).norm() + 3) continue;
    Eigen::Vector2d n(-d.y(), d.x());
    if (n.dot(nb) < 0) n = -n;
    const double dist = (p - a).dot(n);
    if (std::abs(dist) < best) {
      best = std::abs(dist);
      *offset = dist;
    }
  }
  return best < 4.0;
}

// Signed offset (px) of occlusion edge points at the TRUE extrinsic from the ELSED segment they
// lie on, measured towards the background (negative: inside the object), by silhouette side.
struct SideOffsets {
  double sum[3] = {0, 0, 0}, sum_m[3] = {0, 0, 0}, sum_depth[3] = {0, 0, 0};
  int n[3] = {0, 0, 0};  // 0 = top, 1 = bottom, 2 = left/right
};
SideOffsets side_offsets(const CameraIntrinsics& K, const std::vector<refine::RefineKeyframe>& kfs, const Isometry3& T) {
  SideOffsets o;
  refine::RefineConfig cfg;
  if (const char* c = std::getenv("GALIBR_REFINE_DIAG_BIAS_CELL")) cfg.occlusion.max_bias_cell_px = std::atoi(c);
  refine::ElsedDetector elsed(cfg.elsed, K.width, K.height);
  refine::OcclusionEdgeExtractor ex(cfg.occlusion);
  std::vector<refine::OcclusionEdgePoint> edges;
  for (const auto& kf : kfs) {
    const auto segs = elsed.detect(kf.image);
    const int cell = ex.choose_cell_size(K, kf.points, T);
    ex.extract(K, kf.points, T, edges, &kf.ground, cell);
    for (const auto& e : edges) {
      if (!e.tangent_valid) continue;
      const Eigen::Vector2d p = e.pixel.cast<double>(), nb = e.normal.cast<double>();
      double best_d = 0;
      if (!segment_offset(e, p, nb, segs, cfg.min_segment_length_px, &best_d)) continue;
      const int side = nb.y() < -0.7 ? 0 : nb.y() > 0.7 ? 1 : std::abs(nb.x()) > 0.7 ? 2 : -1;
      if (side < 0) continue;
      o.sum[side] += best_d;
      o.sum_m[side] += best_d * e.depth / (side == 2 ? K.fx : K.fy);
      o.sum_depth[side] += e.depth;
      ++o.n[side];
    }
  }
  return o;
}
}  // namespace

// Diagnostic for the camera-y bias (issue 5): how far occlusion edge points at the TRUE extrinsic sit
// from their image segments, per silhouette side. Heavy (~1 min): GALIBR_REFINE_DIAG=1;
// GALIBR_REFINE_DIAG_HALF_S sets the accumulation half window (default 0.05 s cars, 0.15 s others),
// GALIBR_REFINE_DIAG_BIAS_CELL the occlusion config's max_bias_cell_px.
TEST(RefineSim, SilhouetteOffsetBySide) {
  if (std::getenv("GALIBR_REFINE_DIAG") == nullptr) GTEST_SKIP() << "set GALIBR_REFINE_DIAG=1 to run";
  for (const char* preset : {"car_urban", "car_rural", "rover_yard"}) {
    for (std::uint64_t seed : {1, 2}) {
      const bool car = std::string(preset).rfind("car", 0) == 0;
      const char* half = std::getenv("GALIBR_REFINE_DIAG_HALF_S");  // accumulation half window
      const auto sk = test::sim_keyframes(preset, seed, 6, car ? 6 : 10, half ? std::atof(half) : car ? 0.05 : 0.15);
      const SideOffsets o = side_offsets(sk.scenario->camera.intrinsics, sk.keyframes, sk.scenario->T_camera_lidar);
      const char* names[3] = {"top", "bottom", "left/right"};
      for (int s = 0; s < 3; ++s) {
        std::printf("[silhouette %s %d] %-10s n %5d  mean offset %+.2f px  %+.2f cm  depth %.1f m\n", preset,
                    static_cast<int>(seed), names[s], o.n[s], o.n[s] ? o.sum[s] / o.n[s] : 0.0,
                    o.n[s] ? 100 * o.sum_m[s] / o.n[s] : 0.0, o.n[s] ? o.sum_depth[s] / o.n[s] : 0.0);
        // At the truth the silhouettes lie on the image edges within a sample spacing on average
        // (a timing or projection defect shows as several px); sides with few points say little.
        if (o.n[s] >= 50) {
          EXPECT_LT(std::abs(o.sum[s] / o.n[s]), 2.0) << preset << " " << seed << " " << names[s];
        }
      }
    }
  }
}

namespace {
// Where each occlusion edge point at the TRUE extrinsic lies relative to (a) the TRUE silhouette,
// found by casting camera rays through the simulated world along the point's image normal, and (b)
// its ELSED segment. (a) is the LiDAR side (sampling, accumulation, motion); (a) - (b) is where the
// image segment lies relative to the true silhouette (the image side). Both signed towards the
// background (negative: inside the object).
struct CauseStats {
  double lidar = 0, image = 0, lidar2 = 0;
  int n = 0;
  void add(double l, double i) { lidar += l; image += i; lidar2 += l * l; ++n; }
};
void silhouette_offsets_by_cause(const sim::Scenario& sc, const std::vector<refine::RefineKeyframe>& kfs,
                                 const char* preset, int seed) {
  const CameraIntrinsics& K = sc.camera.intrinsics;
  refine::RefineConfig cfg;
  if (const char* g = std::getenv("GALIBR_REFINE_DIAG_GAP")) cfg.occlusion.gap_shift_fraction = std::atof(g);
  refine::ElsedDetector elsed(cfg.elsed, K.width, K.height);
  refine::OcclusionEdgeExtractor ex(cfg.occlusion);
  std::vector<refine::OcclusionEdgePoint> edges;
  // classes: side (top, bottom, left, right) x depth bin (<10, 10-20, >20 m)
  CauseStats st[4][3];
  int no_true_edge = 0, total = 0;
  for (const auto& kf : kfs) {
    const Isometry3 Twc = sc.sim_T_camera(kf.stamp_ns);
    const Isometry3 T = sc.T_camera_lidar_at(kf.stamp_ns);
    const auto segs = elsed.detect(kf.image);
    const int cell = ex.choose_cell_size(K, kf.points, T);
    ex.extract(K, kf.points, T, edges, &kf.ground, cell);
    for (const auto& e : edges) {
      if (!e.tangent_valid) continue;
      ++total;
      const Eigen::Vector2d p = e.pixel.cast<double>(), nb = e.normal.cast<double>();
      const double z0 = e.depth, jump = 0.1 * z0 + 0.5;
      auto foreground = [&](double s) {
        const Eigen::Vector2d q = p + s * nb;
        const Vec3 dc((q.x() - K.cx) / K.fx, (q.y() - K.cy) / K.fy, 1.0);
        const Vec3 dw = Twc.linear() * dc.normalized();
        const sim::Hit h = sc.world.raycast(Twc.translation(), dw, 0.05, 200.0);
        if (!h.valid()) return false;
        const double zc = (Twc.inverse() * h.point).z();
        return zc < z0 + jump;
      };
      // the fg -> bg transition nearest the point along its normal, within +-8 px
      double s_edge = 1e9;
      bool prev = foreground(-8.0);
      for (double s = -7.75; s <= 8.0; s += 0.25) {
        const bool cur = foreground(s);
        if (prev && !cur) {
          double lo = s - 0.25, hi = s;
          for (int it = 0; it < 6; ++it) {
            const double m = 0.5 * (lo + hi);
            (foreground(m) ? lo : hi) = m;
          }
          const double se = 0.5 * (lo + hi);
          if (std::abs(se) < std::abs(s_edge)) s_edge = se;
        }
        prev = cur;
      }
      if (s_edge > 1e8) { ++no_true_edge; continue; }
      const double lidar_off = -s_edge;  // the point's offset from the true silhouette
      double best_d = 0;
      if (!segment_offset(e, p, nb, segs, cfg.min_segment_length_px, &best_d)) continue;
      const int side = nb.y() < -0.7 ? 0 : nb.y() > 0.7 ? 1 : nb.x() < -0.7 ? 2 : nb.x() > 0.7 ? 3 : -1;
      if (side < 0) continue;
      const int bin = z0 < 10 ? 0 : z0 < 20 ? 1 : 2;
      st[side][bin].add(lidar_off, lidar_off - best_d);  // image segment's offset from the true edge
    }
  }
  const char* names[4] = {"top", "bottom", "left", "right"};
  const char* bins[3] = {"<10m", "10-20m", ">20m"};
  std::printf("[cause %s %d] %d edge points, %d without a true silhouette within 8 px\n", preset, seed, total,
              no_true_edge);
  for (int s = 0; s < 4; ++s)
    for (int b = 0; b < 3; ++b) {
      const CauseStats& c = st[s][b];
      if (c.n < 10) continue;
      const double ml = c.lidar / c.n;
      std::printf("[cause %s %d] %-6s %-6s n %5d  lidar-vs-true %+.2f px (rms %.2f)  segment-vs-true %+.2f px\n",
                  preset, seed, names[s], bins[b], c.n, ml, std::sqrt(c.lidar2 / c.n), c.image / c.n);
    }
}
}  // namespace

// Diagnostic (issue 5, shared biases): separates the silhouette offset at the TRUE extrinsic into its
// LiDAR part (edge point vs the true silhouette, by ray casting the simulated world) and its image
// part (ELSED segment vs the true silhouette), per side and depth. GALIBR_REFINE_DIAG=1;
// GALIBR_REFINE_DIAG_HALF_S sets the accumulation half window (default 0.3 s, the calibrator's).
TEST(RefineSim, SilhouetteOffsetByCause) {
  if (std::getenv("GALIBR_REFINE_DIAG") == nullptr) GTEST_SKIP() << "set GALIBR_REFINE_DIAG=1 to run";
  const char* half = std::getenv("GALIBR_REFINE_DIAG_HALF_S");
  const char* only = std::getenv("GALIBR_REFINE_DIAG_PRESET");
  for (const char* preset : {"car_urban", "car_rural", "rover_yard"}) {
    if (only != nullptr && std::string(only) != preset) continue;
    for (std::uint64_t seed : {1, 2}) {
      const bool car = std::string(preset).rfind("car", 0) == 0;
      const auto sk = test::sim_keyframes(preset, seed, 6, car ? 6 : 10, half ? std::atof(half) : 0.3);
      silhouette_offsets_by_cause(*sk.scenario, sk.keyframes, preset, static_cast<int>(seed));
    }
  }
}

namespace {
// The simulated LiDAR's scan-line step: median elevation difference of consecutive rows of column 0.
double sim_ring_step(const sim::Scenario& sc) {
  std::vector<double> steps;
  for (int r = 0; r + 1 < sc.rays.rows; ++r) {
    const Vec3 a = sc.rays.direction[sc.rays.index(r, 0)], b = sc.rays.direction[sc.rays.index(r + 1, 0)];
    steps.push_back(std::abs(std::asin(a.z()) - std::asin(b.z())));
  }
  std::sort(steps.begin(), steps.end());
  return steps[steps.size() / 2];
}

// Edge classes at the TRUE extrinsic (issue 5, camera-height bias): object tops by what they are (the
// material the camera sees just inside the point), bottoms, and sides. Per class: the point's offset
// from the true silhouette (ray cast, as above), the sampling gap the extractor measured
// (spacing_px), the LiDAR's ring step there projected on the normal (the point rotated up by one ring
// step about the LiDAR origin), and its pull on the camera height: with the ELSED segment each point
// lies on (within the fine level's 4 px, Cauchy-weighted at 1 px as the refiner's last level), the
// camera-y translation (cm) that minimises the class's share of the summed squared point-to-line
// distance with everything else held (classes add up to the whole; negative = the points moved up,
// the sign of the measured height bias).
void edge_classes_at_truth(const sim::Scenario& sc, const std::vector<refine::RefineKeyframe>& kfs, const char* preset,
                           int seed) {
  const CameraIntrinsics& K = sc.camera.intrinsics;
  refine::RefineConfig cfg;
  if (const char* g = std::getenv("GALIBR_REFINE_DIAG_GAP")) cfg.occlusion.gap_shift_fraction = std::atof(g);
  const double step = sim_ring_step(sc);
  if (const char* f = std::getenv("GALIBR_REFINE_DIAG_RING")) {
    cfg.occlusion.ring_shift_fraction = std::atof(f);
    cfg.occlusion.ring_step_rad = step;
  }
  refine::ElsedDetector elsed(cfg.elsed, K.width, K.height);
  refine::OcclusionEdgeExtractor ex(cfg.occlusion);
  std::vector<refine::OcclusionEdgePoint> edges;
  struct Acc {
    double off = 0, gap = 0, ring = 0, res = 0, gr = 0;
    Eigen::Matrix<double, 6, 1> g6 = Eigen::Matrix<double, 6, 1>::Zero();
    int n = 0, n_true = 0, matched = 0;
  };
  Eigen::Matrix<double, 6, 6> H6 = Eigen::Matrix<double, 6, 6>::Zero();
  std::map<std::string, Acc> acc;
  double gg = 0;  // sum of w g^2 over every matched point
  const char* names[] = {"ground", "bark", "foliage", "rock", "pole", "facade", "car_body", "car_glass", "curb", "sky"};
  for (const auto& kf : kfs) {
    const Isometry3 Twc = sc.sim_T_camera(kf.stamp_ns);
    const Isometry3 T = sc.T_camera_lidar_at(kf.stamp_ns);
    const auto segs = elsed.detect(kf.image);
    const int cell = ex.choose_cell_size(K, kf.points, T);
    ex.extract(K, kf.points, T, edges, &kf.ground, cell);
    for (const auto& e : edges) {
      if (!e.tangent_valid) continue;
      const Eigen::Vector2d p = e.pixel.cast<double>(), nb = e.normal.cast<double>();
      auto hit_at = [&](double s) {
        const Eigen::Vector2d q = p + s * nb;
        const Vec3 dc((q.x() - K.cx) / K.fx, (q.y() - K.cy) / K.fy, 1.0);
        return sc.world.raycast(Twc.translation(), Twc.linear() * dc.normalized(), 0.05, 200.0);
      };
      const double z0 = e.depth, jump = 0.1 * z0 + 0.5;
      auto foreground = [&](double s) {
        const sim::Hit h = hit_at(s);
        return h.valid() && (Twc.inverse() * h.point).z() < z0 + jump;
      };
      std::string cls;
      if (nb.y() < -0.7) {
        const sim::Hit inside = hit_at(-1.5);
        cls = std::string("top ") + (inside.valid() ? names[static_cast<int>(inside.material)] : "none");
        if (std::getenv("GALIBR_REFINE_DIAG_VERBOSE") && inside.valid() && inside.material == sim::Material::kGround &&
            (std::rand() % 20) == 0) {
          const Vec3 pw = sc.sim_T_lidar(kf.stamp_ns) * e.p_lidar.cast<double>();
          const sim::Hit out3 = hit_at(3.0), out8 = hit_at(8.0);
          std::printf("  ground-top: px %.0f %.0f depth %.1f m, above terrain %.2f m; +3 px %s %.1f m, +8 px %s %.1f m\n",
                      p.x(), p.y(), z0, pw.z() - sc.world.terrain().height(pw.x(), pw.y()),
                      out3.valid() ? names[static_cast<int>(out3.material)] : "sky",
                      out3.valid() ? (Twc.inverse() * out3.point).z() : 0.0,
                      out8.valid() ? names[static_cast<int>(out8.material)] : "sky",
                      out8.valid() ? (Twc.inverse() * out8.point).z() : 0.0);
        }
      } else if (nb.y() > 0.7) {
        cls = "bottom";
      } else if (std::abs(nb.x()) > 0.7) {
        cls = "side";
      } else {
        cls = "diagonal";
      }
      Acc& a = acc[cls];
      ++a.n;
      double s_edge = 1e9;
      bool prev = foreground(-8.0);
      for (double s = -7.75; s <= 12.0; s += 0.25) {
        const bool cur = foreground(s);
        if (prev && !cur && std::abs(s) < std::abs(s_edge)) s_edge = s - 0.125;
        prev = cur;
      }
      if (s_edge < 1e8) {
        a.off += -s_edge;
        ++a.n_true;
      }
      a.gap += e.spacing_px;
      const Vec3 pl = e.p_lidar.cast<double>();
      const double h = std::hypot(pl.x(), pl.y()), el = std::atan2(pl.z(), h), r = pl.norm();
      const Vec3 up(pl.x() / h * r * std::cos(el + step), pl.y() / h * r * std::cos(el + step), r * std::sin(el + step));
      const Vec3 c0 = T * pl, c1 = T * up;
      const Eigen::Vector2d u0(K.fx * c0.x() / c0.z() + K.cx, K.fy * c0.y() / c0.z() + K.cy);
      const Eigen::Vector2d u1(K.fx * c1.x() / c1.z() + K.cx, K.fy * c1.y() / c1.z() + K.cy);
      a.ring += std::abs((u1 - u0).dot(nb));
      double d = 0;
      if (!segment_offset(e, p, nb, segs, cfg.min_segment_length_px, &d)) continue;
      const double w = 1.0 / (1.0 + d * d);
      const double g = K.fy / z0 * nb.y();  // d(distance)/d(camera-y translation), px per m
      a.res += d;
      a.gr += w * g * d;
      // Full 6-DOF: left perturbation exp(xi) T (xi = v, omega; camera frame), q' = q + omega x q + v.
      const Vec3 q = T * e.p_lidar.cast<double>();
      Eigen::Matrix<double, 2, 3> du;
      du << K.fx / q.z(), 0, -K.fx * q.x() / (q.z() * q.z()), 0, K.fy / q.z(), -K.fy * q.y() / (q.z() * q.z());
      Eigen::Matrix<double, 3, 6> dq;
      dq.leftCols<3>().setIdentity();
      dq.rightCols<3>() << 0, q.z(), -q.y(), -q.z(), 0, q.x(), q.y(), -q.x(), 0;
      const Eigen::Matrix<double, 1, 6> J = nb.transpose() * du * dq;
      H6 += w * J.transpose() * J;
      a.g6 += w * J.transpose() * d;
      gg += w * g * g;
      ++a.matched;
    }
  }
  std::printf("[classes %s %d] ring step %.3f deg\n", preset, seed, geometry::rad2deg(step));
  double total = 0;
  const Eigen::Matrix<double, 6, 6> Hinv = H6.inverse();
  Eigen::Matrix<double, 6, 1> all6 = Eigen::Matrix<double, 6, 1>::Zero();
  for (const auto& [cls, a] : acc) {
    const double pull = gg > 0 ? -a.gr / gg : 0;
    const Eigen::Matrix<double, 6, 1> d6 = -Hinv * a.g6;
    total += pull;
    all6 += d6;
    if (a.n < 5) continue;
    std::printf("[classes %s %d] %-14s n %4d  vs true %+.2f px (%d)  gap %.2f px  ring %.2f px  on segment %4d  "
                "offset %+.2f px  height pull %+.2f cm; 6-dof x y z %+.2f %+.2f %+.2f cm pitch(x) %+.3f deg\n",
                preset, seed, cls.c_str(), a.n, a.n_true ? a.off / a.n_true : 0.0, a.n_true, a.gap / a.n, a.ring / a.n,
                a.matched, a.matched ? a.res / a.matched : 0.0, 100 * pull, 100 * d6[0], 100 * d6[1], 100 * d6[2],
                geometry::rad2deg(d6[3]));
  }
  std::printf("[classes %s %d] all            height pull %+.2f cm; 6-dof x y z %+.2f %+.2f %+.2f cm pitch(x) %+.3f deg\n",
              preset, seed, 100 * total, 100 * all6[0], 100 * all6[1], 100 * all6[2], geometry::rad2deg(all6[3]));
}
}  // namespace

// Diagnostic (issue 5, camera-height bias): edge classes at the truth and their pull on the height.
// GALIBR_REFINE_DIAG=1 [GALIBR_REFINE_DIAG_PRESET=p] [GALIBR_REFINE_DIAG_GAP=F] [GALIBR_REFINE_DIAG_SEEDS=n].
TEST(RefineSim, EdgeClassesAtTruth) {
  if (std::getenv("GALIBR_REFINE_DIAG") == nullptr) GTEST_SKIP() << "set GALIBR_REFINE_DIAG=1 to run";
  const char* only = std::getenv("GALIBR_REFINE_DIAG_PRESET");
  const char* seeds = std::getenv("GALIBR_REFINE_DIAG_SEEDS");
  const int nseeds = seeds ? std::atoi(seeds) : 2;
  for (const char* preset : {"car_urban", "car_rural", "rover_yard"}) {
    if (only != nullptr && std::string(only) != preset) continue;
    for (int seed = 1; seed <= nseeds; ++seed) {
      const bool car = std::string(preset).rfind("car", 0) == 0;
      const auto sk = test::sim_keyframes(preset, static_cast<std::uint64_t>(seed), 6, car ? 6 : 10, 0.3);
      edge_classes_at_truth(*sk.scenario, sk.keyframes, preset, seed);
    }
  }
}

// Diagnostic (issue 5, camera-height bias): refinement from GP-init-sized starts with and without the
// ring-step model of tops and bottoms (OcclusionEdgeConfig::ring_shift_fraction), signed errors.
// GALIBR_REFINE_DIAG=1 [GALIBR_REFINE_DIAG_PRESET=p] [GALIBR_REFINE_DIAG_SEEDS="1 2 3"]
// [GALIBR_REFINE_DIAG_RING=F (default 0.5)].
TEST(RefineSim, RingShiftHeight) {
  if (std::getenv("GALIBR_REFINE_DIAG") == nullptr) GTEST_SKIP() << "set GALIBR_REFINE_DIAG=1 to run";
  const char* only = std::getenv("GALIBR_REFINE_DIAG_PRESET");
  const char* seeds_env = std::getenv("GALIBR_REFINE_DIAG_SEEDS");
  const char* ring_env = std::getenv("GALIBR_REFINE_DIAG_RING");
  const double F = ring_env ? std::atof(ring_env) : 0.5;
  std::vector<int> seeds;
  {
    std::string s = seeds_env ? seeds_env : "1 2";
    for (std::size_t i = 0; i < s.size();) {
      const std::size_t j = s.find(' ', i);
      const std::string tok = s.substr(i, j == std::string::npos ? std::string::npos : j - i);
      if (!tok.empty()) seeds.push_back(std::atoi(tok.c_str()));
      if (j == std::string::npos) break;
      i = j + 1;
    }
  }
  for (const char* preset : {"car_urban", "car_rural", "rover_yard"}) {
    if (only != nullptr && std::string(only) != preset) continue;
    for (int seed : seeds) {
      const bool car = std::string(preset).rfind("car", 0) == 0;
      const auto sk = test::sim_keyframes(preset, static_cast<std::uint64_t>(seed), 12, car ? 6 : 10, 0.3);
      const sim::Scenario& s = *sk.scenario;
      const Isometry3 T0 = test::perturbed_start(s.T_camera_lidar, 1.0, 0.05, static_cast<unsigned>(seed));
      for (double f : {0.0, F}) {
        refine::RefineConfig cfg;
        cfg.occlusion.ring_step_rad = sim_ring_step(s);
        cfg.occlusion.ring_shift_fraction = f;
        const auto r = refine::refine_extrinsic(cfg, s.camera.intrinsics, sk.keyframes, T0);
        const auto e = geometry::extrinsic_error(r.T_camera_lidar, s.T_camera_lidar);
        const auto ea = geometry::extrinsic_error(r.T_half_a, s.T_camera_lidar);
        const auto eb = geometry::extrinsic_error(r.T_half_b, s.T_camera_lidar);
        std::printf("[ring %s %d] F %.2f: %+.2f %+.2f %+.2f cm %+.3f %+.3f %+.3f deg; halves y %+.2f %+.2f cm; %s %s\n",
                    preset, seed, f, 100 * e.translation.x(), 100 * e.translation.y(), 100 * e.translation.z(),
                    rad2deg(e.rpy.x()), rad2deg(e.rpy.y()), rad2deg(e.rpy.z()), 100 * ea.translation.y(),
                    100 * eb.translation.y(), to_string(r.status), r.reason.substr(0, 60).c_str());
      }
    }
  }
}
