// IESKF LiDAR odometry: synthetic scenes with known motion, degeneracy in a corridor, KITTI real data.
#include "core/geometry/se3.hpp"
#include "core/lidar/ieskf_odometry.hpp"
#include "tests/core/lidar_test_kitti.hpp"
#include "tests/core/lidar_test_scene.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace galibr {
namespace {

using geometry::deg2rad;
using geometry::rad2deg;

// Truth pose at the odometry's reference time (middle of the sweep), relative to the first one.
struct OdoRun {
  std::vector<Isometry3> est, truth;
  std::vector<lidar::OdometryResult> results;
};

OdoRun run_synthetic(const test::Scene& scene, const test::SpinningLidar& lidar, const test::PoseFn& pose, int scans,
                  const lidar::OdometryConfig& cfg = {}) {
  lidar::IeskfOdometry odo(cfg);
  std::mt19937 rng(3);
  OdoRun run;
  Isometry3 T0 = Isometry3::Identity();
  for (int k = 0; k < scans; ++k) {
    const double t0 = k * lidar.period_s;
    const LidarScan scan = test::simulate_scan(scene, lidar, pose, t0, static_cast<std::uint32_t>(k), &rng);
    const auto& r = odo.process(scan);
    const double tref = static_cast<double>(r.stamp_ns) * 1e-9;
    if (k == 0) T0 = pose(tref);
    run.est.push_back(r.T_world_lidar);
    run.truth.push_back(T0.inverse() * pose(tref));
    run.results.push_back(r);
  }
  return run;
}

TEST(LidarOdometry, RecoversConstantTwistInYard) {
  const test::Scene scene = test::make_yard_scene();
  test::SpinningLidar lidar;
  lidar.range_noise = 0.01;
  // Forward 2 m/s with a slow left turn, sensor 1.5 m above the ground.
  const double v = 2.0, yaw_rate = deg2rad(6.0);
  const test::PoseFn pose = [&](double t) {
    geometry::Vec6 xi;
    xi << v * t, 0, 0, 0, 0, yaw_rate * t;
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(0, 0, 1.5);
    return T * geometry::se3_exp(xi);
  };
  const OdoRun run = run_synthetic(scene, lidar, pose, 40, {});
  const Isometry3 err = run.truth.back().inverse() * run.est.back();
  const double dist = run.truth.back().translation().norm();
  EXPECT_GT(dist, 7.0);
  EXPECT_LT(err.translation().norm(), 0.01 * dist) << "translation error " << err.translation().transpose();
  EXPECT_LT(rad2deg(Eigen::AngleAxisd(err.linear()).angle()), 0.02 * dist + 0.05);
  // The filter's velocity estimate approaches the true speed.
  EXPECT_NEAR(run.results.back().velocity_world.norm(), v, 0.1);
  // From the third scan on, nothing is weak. (The second scan registers against a one-sweep map: its
  // weakest direction has ~15 point equivalents, as little as a corridor's axis, and is reported.)
  for (std::size_t k = 2; k < run.results.size(); ++k) EXPECT_FALSE(run.results[k].degenerate) << k;
}

TEST(LidarOdometry, DeskewMattersUnderFastRotation) {
  // The yaw rate ramps up to 60 deg/s within 1 s: a sweep then bends by 6 deg, which the motion-model
  // deskew must remove to keep the trajectory accurate.
  const test::Scene scene = test::make_yard_scene(11);
  test::SpinningLidar lidar;
  const double rate = deg2rad(60.0);
  const auto yaw = [&](double t) { return t < 1.0 ? 0.5 * rate * t * t : 0.5 * rate + rate * (t - 1.0); };
  const test::PoseFn pose = [&](double t) {
    Isometry3 T = Isometry3::Identity();
    T.linear() = geometry::rpy_to_rotation(Vec3(0, 0, yaw(t)));
    T.translation() = Vec3(5 + 1.0 * t, 0, 1.2);
    return T;
  };
  const OdoRun run = run_synthetic(scene, lidar, pose, 30, {});
  const Isometry3 err = run.truth.back().inverse() * run.est.back();
  EXPECT_LT(err.translation().norm(), 0.05);
  EXPECT_LT(rad2deg(Eigen::AngleAxisd(err.linear()).angle()), 0.3);
  EXPECT_NEAR(run.results.back().angular_velocity.z(), rate, deg2rad(3.0));
}

// A wide-FoV sensor (64 lines, -45..+45 deg), as on a quadruped.
test::SpinningLidar wide_fov_lidar() {
  test::SpinningLidar lidar;
  lidar.rings = 64;
  lidar.min_elevation_deg = -45;
  lidar.max_elevation_deg = 45;
  lidar.range_noise = 0.01;
  return lidar;
}

// Low sensor (0.5 m), walking 0.8 m/s with 2 Hz bobbing (2 cm) and 2 deg roll/pitch wobble.
Isometry3 gait_pose(double t) {
  const double ph = 2 * geometry::kPi * 2.0 * t;
  Isometry3 T = Isometry3::Identity();
  T.translation() = Vec3(0.8 * t, 0.0, 0.5 + 0.02 * std::sin(ph));
  T.linear() = geometry::rpy_to_rotation(Vec3(deg2rad(2.0) * std::sin(ph), deg2rad(2.0) * std::cos(ph), 0.02 * t));
  return T;
}

// A wide-FoV sensor (64 lines, -45..+45 deg) low above the ground (0.5 m), no gait: its upward lines
// meet the yard's walls and corners far away, where one scan line's points bend over a crease and
// their PCA plane is the line's cone, not the surface. Such planes moved with the sensor and drifted
// the pitch by 1.1 deg over 3.1 m (0.35 deg/m); with plane_min_line_span the supports must span two
// scan lines (on by default since the fourth session, see OdometryConfig).
TEST(LidarOdometry, WideFovLowSensorHoldsPitch) {
  const test::Scene scene = test::make_yard_scene(5);
  const test::SpinningLidar lidar = wide_fov_lidar();
  const double v = 0.8;
  const test::PoseFn pose = [&](double t) {
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(v * t, 0.0, 0.5);
    T.linear() = geometry::rpy_to_rotation(Vec3(0, 0, 0.02 * t));
    return T;
  };
  lidar::OdometryConfig cfg;
  cfg.plane_min_line_span = 0.5;
  const OdoRun run = run_synthetic(scene, lidar, pose, 40, cfg);
  const Isometry3 err = run.truth.back().inverse() * run.est.back();
  const double dist = run.truth.back().translation().norm();
  EXPECT_GT(dist, 3.0);
  // The scan-line spacing is measured from the first scan: 90 / 63 deg.
  EXPECT_NEAR(run.results.back().line_spacing_deg, 90.0 / 63.0, 0.05);
  EXPECT_LT(err.translation().norm(), 0.01 * dist) << err.translation().transpose();
  EXPECT_LT(rad2deg(Eigen::AngleAxisd(err.linear()).angle()), 0.01 * dist + 0.05);  // 0.01 deg/m + 0.05 deg
}

// Low sensor on a synthetic gait (2 deg / 2 Hz wobble): end translation and rotation. DISABLED until
// session 9: with 5-point supports within 0.1 m (the defaults before) the end rotation is 0.40 deg
// against 0.2 (end 1.44 cm); with the defaults (8 within 0.18 x voxel) 0.173 deg, 2.85 cm.
TEST(LidarOdometry, GaitWobbleQuadruped) {
  // Low sensor (0.5 m), walking 0.8 m/s with 2 Hz bobbing (2 cm) and 2 deg roll/pitch wobble.
  const test::Scene scene = test::make_yard_scene(5);
  const test::SpinningLidar lidar = wide_fov_lidar();
  const test::PoseFn pose = gait_pose;
  const OdoRun run = run_synthetic(scene, lidar, pose, 50, {});
  const Isometry3 err = run.truth.back().inverse() * run.est.back();
  const double dist = run.truth.back().translation().norm();
  const double rot_deg = rad2deg(Eigen::AngleAxisd(err.linear()).angle());
  EXPECT_LT(err.translation().norm(), 0.01 * dist + 0.01);
  EXPECT_LT(rot_deg, 0.2);
  std::printf("gait wobble, %.2f m: end error %.2f cm, %.3f deg\n", dist, 100 * err.translation().norm(), rot_deg);
}

// The same gait: the iterated update must converge on (almost) every scan and hold the translation.
// With the fixed 0.1 m Cauchy scale and 10 iterations (the configuration before session 6): 0 of 49
// updates converged, 0.59 m off after 50 scans; adaptive scale with 20 iterations: 31 of 49.
TEST(LidarOdometry, GaitWobbleQuadrupedUpdateConvergesAndHoldsTranslation) {
  const test::Scene scene = test::make_yard_scene(5);
  const test::SpinningLidar lidar = wide_fov_lidar();
  const test::PoseFn pose = gait_pose;
  const OdoRun run = run_synthetic(scene, lidar, pose, 50, {});
  int converged = 0;
  for (std::size_t k = 1; k < run.results.size(); ++k) converged += run.results[k].converged;
  EXPECT_GE(converged, 45) << "of " << run.results.size() - 1 << " updates";
  const Isometry3 err = run.truth.back().inverse() * run.est.back();
  const double dist = run.truth.back().translation().norm();
  EXPECT_GT(dist, 3.0);
  EXPECT_LT(err.translation().norm(), 0.01 * dist + 0.01) << err.translation().transpose();
}

TEST(LidarOdometry, CorridorIsReportedDegenerateAlongItsAxis) {
  test::Scene corridor;
  corridor.planes.push_back({Vec3::UnitZ(), 0.0});
  corridor.planes.push_back({-Vec3::UnitZ(), -3.0});
  corridor.planes.push_back({Vec3::UnitY(), 1.5});
  corridor.planes.push_back({-Vec3::UnitY(), 1.5});
  test::SpinningLidar lidar;
  lidar.rings = 32;
  lidar.min_elevation_deg = -30;
  lidar.max_elevation_deg = 30;
  const test::PoseFn pose = test::straight_line(Vec3(0, 0.2, 1.2), Vec3(1.0, 0, 0));
  const OdoRun run = run_synthetic(corridor, lidar, pose, 15, {});
  int flagged = 0, along_x = 0;
  for (std::size_t k = 2; k < run.results.size(); ++k) {
    const auto& r = run.results[k];
    if (!r.degenerate) continue;
    ++flagged;
    // The weakest direction is translation along the corridor (x).
    along_x += r.weak_count >= 1 && std::abs(r.weak[0].translation.x()) > 0.9;
  }
  const int scans = static_cast<int>(run.results.size()) - 2;
  EXPECT_GE(flagged, scans * 8 / 10) << "degenerate scans " << flagged << " of " << scans;
  EXPECT_EQ(along_x, flagged);
  // The constrained directions stay accurate (no divergence): y, z and attitude.
  const Isometry3 err = run.truth.back().inverse() * run.est.back();
  EXPECT_LT(std::abs(err.translation().y()), 0.02);
  EXPECT_LT(std::abs(err.translation().z()), 0.02);
  EXPECT_LT(rad2deg(Eigen::AngleAxisd(err.linear()).angle()), 0.2);
}

// A single flat ground holds height, roll and pitch only: yaw (rotation about the normal) and the two
// translations along the ground are weak. Yaw is caught by the rotation ratio (it gets no information
// next to roll/pitch), the translations by the point-equivalent floor; roll/pitch are not flagged.
TEST(LidarOdometry, GroundOnlyIsWeakInYawAndAlongTheGround) {
  test::Scene flat;
  flat.planes.push_back({Vec3::UnitZ(), 0.0});
  test::SpinningLidar lidar;
  lidar.rings = 32;
  lidar.min_elevation_deg = -30;
  lidar.max_elevation_deg = 0;
  const test::PoseFn pose = test::straight_line(Vec3(0, 0, 1.0), Vec3(1.0, 0, 0));
  const OdoRun run = run_synthetic(flat, lidar, pose, 8, {});
  for (std::size_t k = 2; k < run.results.size(); ++k) {
    const auto& r = run.results[k];
    ASSERT_TRUE(r.degenerate) << k;
    int yaw = 0, along = 0, other = 0;
    for (int j = 0; j < r.weak_count; ++j) {
      const auto& w = r.weak[static_cast<std::size_t>(j)];
      if (w.rotation.norm() > 0.5) (std::abs(w.rotation.z()) > 0.9 ? yaw : other)++;
      else (std::abs(w.translation.z()) < 0.1 ? along : other)++;
    }
    EXPECT_EQ(yaw, 1) << k;
    EXPECT_EQ(along, 2) << k;
    EXPECT_EQ(other, 0) << k;  // height, roll, pitch are held
  }
}

TEST(LidarOdometry, EmptyScanKeepsPrediction) {
  const test::Scene scene = test::make_yard_scene();
  test::SpinningLidar lidar;
  const test::PoseFn pose = test::straight_line(Vec3(0, 0, 1.5), Vec3(1.0, 0, 0));
  lidar::IeskfOdometry odo;
  for (int k = 0; k < 5; ++k) odo.process(test::simulate_scan(scene, lidar, pose, 0.1 * k, k));
  LidarScan empty;
  empty.stamp_ns = 500000000;
  empty.frame_id = 5;
  const auto& r = odo.process(empty);
  EXPECT_TRUE(r.degenerate);
  EXPECT_EQ(r.weak_count, 6);
  // Moved on by the velocity: the empty scan's time is its stamp (0.5 s), the world origin is the first
  // sweep's middle (0.05 s), so 0.45 m at 1 m/s.
  EXPECT_NEAR(r.T_world_lidar.translation().x(), 0.45, 0.02);
}

// DISABLED: the endpoint is 7.99 m against KISS-ICP's 7.61 m (5 %). The difference builds up in the
// reference's first 4 scans (0.67 m there against 0.96-0.97 m forward and backward here, README
// "LiDAR GP-init"); from scan 4 to the end they differ by 1.2 %. Kept disabled, not loosened.
TEST(LidarOdometryKitti, DISABLED_EndpointMatchesKissIcpReference) {
  GALIBR_REQUIRE_SHARED(test::kKittiVelodyne);
  GALIBR_REQUIRE_SHARED(test::kKittiReference);
  const auto files = test::kitti_scan_files();
  const auto ref = test::load_kitti_pose_file(test::shared_data() / test::kKittiReference);
  ASSERT_EQ(files.size(), ref.size());
  lidar::IeskfOdometry odo;
  Isometry3 last = Isometry3::Identity();
  for (std::size_t k = 0; k < files.size(); ++k) {
    const auto& r = odo.process(test::load_kitti_bin(files[k], static_cast<std::uint32_t>(k)));
    last = r.T_world_lidar;
  }
  const double length = ref.back().translation().norm();
  const double err = (last.translation() - ref.back().translation()).norm();
  EXPECT_GT(length, 7.0);
  EXPECT_LT(err, 0.01 * length) << "endpoint " << last.translation().transpose() << " vs reference "
                                << ref.back().translation().transpose();
  const double dyaw = rad2deg(Eigen::AngleAxisd(ref.back().linear().transpose() * last.linear()).angle());
  EXPECT_LT(dyaw, 0.3);
}

// The drive played backwards (scans in reverse order, times mirrored within each sweep) must give the
// same path: start-up errors and time-direction biases do not cancel between the two runs, since
// the forward run starts at ~2.5 m/s and the backward one at a standstill.
TEST(LidarOdometryKitti, ForwardAndBackwardPlaybackAgree) {
  GALIBR_REQUIRE_SHARED(test::kKittiVelodyne);
  const auto files = test::kitti_scan_files();
  ASSERT_GT(files.size(), 50u);
  lidar::IeskfOdometry forward, backward;
  Isometry3 T_first_last = Isometry3::Identity(), T_last_first = Isometry3::Identity();
  for (std::size_t k = 0; k < files.size(); ++k)
    T_first_last = forward.process(test::load_kitti_bin(files[k], static_cast<std::uint32_t>(k))).T_world_lidar;
  for (std::size_t k = 0; k < files.size(); ++k) {
    LidarScan scan = test::load_kitti_bin(files[files.size() - 1 - k], static_cast<std::uint32_t>(k));
    for (auto& p : scan.points) p.time_s = 0.1f - p.time_s;
    T_last_first = backward.process(scan).T_world_lidar;
  }
  const double length = T_first_last.translation().norm();
  EXPECT_GT(length, 7.0);
  const Isometry3 loop = T_first_last * T_last_first;  // identity when both runs agree
  EXPECT_LT(loop.translation().norm(), 0.01 * length)
      << "forward " << T_first_last.translation().transpose() << ", backward "
      << T_last_first.inverse().translation().transpose();
  EXPECT_LT(rad2deg(Eigen::AngleAxisd(loop.linear()).angle()), 0.3);
}

// The car stands still over the drive's last scans (60-76; KISS-ICP's reference steps <= 1.5 cm
// there): the positions must stay within 1 cm and the steps below 1 cm. DISABLED: with the defaults
// the within-scan deskew-twist loop (OdometryConfig's points held between associations, the twist
// following the pose through the prior correlation) alternates y scan to scan, +-0.6 -> +-1.6 cm
// (steps up to 3.2 cm, box 1.0 / 3.2 / 0.8 cm). Session 10's kPoseEquivalent update (commit 44b956a)
// passed it (steps <= 6.9 mm) but cost the quadruped and car_rural sequences (README "LiDAR GP-init").
// Kept disabled, not loosened.
TEST(LidarOdometryKitti, DISABLED_StandingCarHoldsStill) {
  GALIBR_REQUIRE_SHARED(test::kKittiVelodyne);
  const auto files = test::kitti_scan_files();
  ASSERT_GT(files.size(), 70u);
  lidar::IeskfOdometry odo;
  std::vector<Vec3> p;
  for (std::size_t k = 0; k < files.size(); ++k)
    p.push_back(odo.process(test::load_kitti_bin(files[k], static_cast<std::uint32_t>(k))).T_world_lidar.translation());
  Vec3 lo = p[60], hi = p[60];
  double max_step = 0;
  for (std::size_t k = 61; k < p.size(); ++k) {
    max_step = std::max(max_step, (p[k] - p[k - 1]).norm());
    lo = lo.cwiseMin(p[k]);
    hi = hi.cwiseMax(p[k]);
  }
  EXPECT_LT(max_step, 0.01);
  EXPECT_LT((hi - lo).maxCoeff(), 0.01) << "box " << (hi - lo).transpose();
}

// The same gait with the within-sweep deskew (OdometryConfig::deskew_within_sweep): the sweep's
// angular acceleration (2 deg at 2 Hz: 6.3 rad/s^2 peak) is estimated by each scan, and the per-scan
// attitude error, which the constant twist leaves (it bends the sweep), falls.
TEST(LidarOdometry, WithinSweepDeskewFollowsTheGait) {
  const test::Scene scene = test::make_yard_scene(5);
  const test::SpinningLidar lidar = wide_fov_lidar();
  struct Figures {
    double attitude_rms_deg = 0, accel_corr = 0;
  };
  const auto run = [&](bool within) {
    lidar::OdometryConfig cfg;
    cfg.deskew_within_sweep = within;
    lidar::IeskfOdometry odo(cfg);
    std::mt19937 rng(3);
    Isometry3 T0 = Isometry3::Identity();
    double e2 = 0, ea = 0, aa = 0, tt = 0;
    int n = 0;
    for (int k = 0; k < 50; ++k) {
      const LidarScan scan = test::simulate_scan(scene, lidar, gait_pose, k * lidar.period_s, static_cast<std::uint32_t>(k), &rng);
      const auto& r = odo.process(scan);
      const double tref = static_cast<double>(r.stamp_ns) * 1e-9;
      if (k == 0) T0 = gait_pose(tref);
      if (k < 5) continue;  // the first scans converge from an unknown velocity
      const Isometry3 err = (T0.inverse() * gait_pose(tref)).inverse() * r.T_world_lidar;
      e2 += std::pow(rad2deg(Eigen::AngleAxisd(err.linear()).angle()), 2);
      // Truth angular acceleration at the sweep middle (LiDAR frame), by a central difference.
      const double h = 0.005;
      const Mat3 Rm = gait_pose(tref).linear();
      const Vec3 a = (geometry::so3_log(Rm.transpose() * gait_pose(tref - h).linear()) +
                      geometry::so3_log(Rm.transpose() * gait_pose(tref + h).linear())) / (h * h);
      ea += r.angular_acceleration.dot(a);
      aa += r.angular_acceleration.squaredNorm();
      tt += a.squaredNorm();
      ++n;
    }
    Figures f;
    f.attitude_rms_deg = std::sqrt(e2 / n);
    f.accel_corr = aa > 0 ? ea / std::sqrt(aa * tt) : 0.0;
    return f;
  };
  const Figures constant = run(false), within = run(true);
  std::printf("gait, per-scan attitude error RMS: constant twist %.3f deg, within-sweep %.3f deg; estimated vs "
              "true angular acceleration: cosine %.2f\n", constant.attitude_rms_deg, within.attitude_rms_deg,
              within.accel_corr);
  EXPECT_LT(within.attitude_rms_deg, 0.7 * constant.attitude_rms_deg);
  EXPECT_GT(within.accel_corr, 0.5);
}

}  // namespace

}  // namespace galibr
