// GP-init on the shared KITTI drive (skips without ../shared/data). No initial guess; ground truth
// is read here only to judge. Thresholds are what this implementation achieves, with margin
// (README, "Camera GP-init and the initial extrinsic"). The LiDAR front end's outputs can be cached
// between runs with GALIBR_LIDAR_CACHE_DIR (tests/core/lidar_sample_cache.hpp); set
// GALIBR_TEST_VERBOSE=1 to print every keyframe's camera plane against the truth.
#include "core/geometry/se3.hpp"
#include "core/pipeline/calibrator.hpp"
#include "drivers/dataset.hpp"
#include "tests/core/lidar_sample_cache.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>

using namespace galibr;

namespace {

const char* kDrive = "kitti_raw_2011_09_26/2011_09_26/sfnd_sync";

// Ground truth from the calibration files (README of the shared data).
Isometry3 kitti_truth() {
  Isometry3 gt = Isometry3::Identity();
  gt.matrix().topRows<3>() << 0.0002348, -0.9999442, -0.0105635, 0.0570524, 0.0104494, 0.0105654, -0.9998896,
      -0.0754667, 0.9999454, 0.0001244, 0.0104513, -0.2693869;
  gt.linear() = geometry::nearest_rotation(gt.linear());
  return gt;
}

bool verbose() {
  const char* v = std::getenv("GALIBR_TEST_VERBOSE");
  return v && *v && *v != '0';
}

// Runs GP-init over the first `frames` frames (and the scans up to them), no initial guess.
std::unique_ptr<Calibrator> run_kitti(std::size_t frames, CalibrationResult* result) {
  const auto dir = test::shared_data() / kDrive;
  drivers::OpenOptions opt;
  opt.quiet = true;
  auto seq = drivers::open_sequence(dir, opt);
  CalibratorConfig cfg;
  cfg.stop_after = "gp-init";
  auto cal = std::make_unique<Calibrator>(cfg, seq->intrinsics());
  const std::size_t nf = std::min(frames, seq->info().frame_count);
  std::size_t ns = 0;
  while (ns < seq->info().lidar_count && seq->lidar_stamp_ns(ns) <= seq->frame_stamp_ns(nf - 1)) ++ns;
  if (ns < seq->info().lidar_count) ++ns;  // one scan past the last frame brackets it
  const auto samples = test::lidar_samples("kitti_sfnd_sync", ns, [&](std::size_t i) { return seq->lidar(i); },
                                           cfg.pipeline);
  std::size_t si = 0, fi = 0;
  while (si < ns || fi < nf) {
    if (si < ns && (fi >= nf || seq->lidar_stamp_ns(si) <= seq->frame_stamp_ns(fi))) cal->add_lidar_sample(samples[si++]);
    else cal->add_frame(seq->frame(fi++));
    cal->step();
  }
  *result = cal->finish();
  return cal;
}

void print_keyframes(const Calibrator& cal, const Isometry3& gt) {
  const Isometry3 T_l_c = gt.inverse();
  for (const auto& k : cal.gp_keyframes()) {
    const Vec3 n_gt = gt.linear() * k.n_l;
    const double h_gt = k.d_l + k.n_l.dot(T_l_c.translation());
    // Camera normal in the LiDAR frame by the truth: its x/y parts against n_l are the pitch/roll errors.
    const Vec3 n_cl = gt.linear().transpose() * k.n_c;
    const Vec3 dn = k.n_l.cross(n_cl);
    std::printf("  kf t=%.2f seg %d lidar %d cam %d cand %3d in %3zu  normal err %.2f deg (roll %.2f pitch %.2f)  height %.3f (gt %.3f)  %s\n",
                k.stamp_ns * 1e-9, k.segment, k.lidar_plane_ok, k.camera_plane_ok, k.camera_candidates,
                k.camera_ground.size(),
                k.camera_plane_ok ? geometry::rad2deg(std::acos(std::clamp(n_gt.dot(k.n_c), -1.0, 1.0))) : -1.0,
                geometry::rad2deg(dn.x()), geometry::rad2deg(dn.y()),
                k.d_c, h_gt, k.camera_plane_why.c_str());
  }
}

}  // namespace

// The whole sequence (77 frames), as issue 4 states its figure; the car stops at about frame 50.
// Targets of issue 4 = the paper's final results. (Until the fourth session this ran on the first
// 50 frames, because roll grew after the stop; that cause was fixed in the camera ground planes.)
TEST(CalibratorKitti, GpInitHeightRollPitch) {
  GALIBR_REQUIRE_SHARED(kDrive);
  CalibrationResult r;
  const auto cal = run_kitti(std::numeric_limits<std::size_t>::max(), &r);
  const Isometry3 gt = kitti_truth();
  if (verbose()) print_keyframes(*cal, gt);
  ASSERT_TRUE(r.has_init) << r.reason;
  const auto e = geometry::extrinsic_error(r.T_camera_lidar_init, gt);
  RecordProperty("err_t_cm", std::to_string(100 * e.translation.x()) + " " + std::to_string(100 * e.translation.y()) +
                                 " " + std::to_string(100 * e.translation.z()));
  std::printf("KITTI GP-init errors (camera axes): t = %.2f %.2f %.2f cm, rpy = %.2f %.2f %.2f deg\n",
              100 * e.translation.x(), 100 * e.translation.y(), 100 * e.translation.z(),
              geometry::rad2deg(e.rpy.x()), geometry::rad2deg(e.rpy.y()), geometry::rad2deg(e.rpy.z()));
  // The same error in the LiDAR's axes (x forward, y left, z up): z = height, roll/pitch = tilts.
  const Vec3 t_l = gt.linear().transpose() * e.translation;
  const Vec3 w_l = gt.linear().transpose() * geometry::so3_log(
                                                 (r.T_camera_lidar_init * gt.inverse()).linear());
  std::printf("KITTI GP-init errors (LiDAR axes): t = %.2f %.2f %.2f cm, roll/pitch/yaw = %.2f %.2f %.2f deg\n",
              100 * t_l.x(), 100 * t_l.y(), 100 * t_l.z(), geometry::rad2deg(w_l.x()), geometry::rad2deg(w_l.y()),
              geometry::rad2deg(w_l.z()));
  std::printf("  sigma (camera axes) t = %.2f %.2f %.2f cm, rpy = %.2f %.2f %.2f deg; sources %s %s %s\n",
              100 * r.sigma[0], 100 * r.sigma[1], 100 * r.sigma[2], geometry::rad2deg(r.sigma[3]),
              geometry::rad2deg(r.sigma[4]), geometry::rad2deg(r.sigma[5]), r.translation_source[0].c_str(),
              r.translation_source[1].c_str(), r.translation_source[2].c_str());
  std::printf("  status %s (%s): %s\n", to_string(r.status), to_string(r.reason_code), r.reason.c_str());
  // Height and the two tilts (LiDAR axes), the paper's 1.80 cm, 0.83 deg, 0.65 deg; yaw 1 deg.
  EXPECT_LT(std::abs(t_l.z()), 0.018);
  EXPECT_LT(std::abs(geometry::rad2deg(w_l.x())), 0.83);
  EXPECT_LT(std::abs(geometry::rad2deg(w_l.y())), 0.65);
  EXPECT_LT(std::abs(geometry::rad2deg(w_l.z())), 1.0);
  // Straight drive: forward and lateral offsets are unobservable (camera x, z) and must say so.
  EXPECT_EQ(r.translation_source[0], "none");
  EXPECT_EQ(r.translation_source[2], "none");
  EXPECT_GT(r.sigma[0], 0.3);
  EXPECT_GT(r.sigma[2], 0.3);
  // Straight drive: the horizontal lever arm must be reported as unknown, never as converged.
  EXPECT_NE(r.status, CalibrationStatus::kConverged);
}
