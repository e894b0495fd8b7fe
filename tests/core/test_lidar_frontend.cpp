// The LiDAR GP-init front end end to end on synthetic sweeps: window behaviour on flat straight motion
// and when standing still, pose to ground accuracy, zero allocations per scan after warm-up.
#include "core/geometry/se3.hpp"
#include "core/gpinit/lidar_frontend.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/core/lidar_test_scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace galibr {
namespace {

using geometry::deg2rad;
using geometry::rad2deg;

struct Drive {
  double roll = deg2rad(1.0), pitch = deg2rad(-2.0), height = 1.4, speed = 1.5;
  double stop_after = 1e9;  // s
  Isometry3 operator()(double t) const {
    const double x = speed * std::min(t, stop_after);
    Isometry3 T = Isometry3::Identity();
    T.linear() = geometry::rpy_to_rotation(Vec3(roll, pitch, 0.0));
    T.translation() = Vec3(x, 0, height);
    return T;
  }
};

TEST(LidarFrontend, HoldsOnFlatStraightDriveThenOpensWhenStopped) {
  const test::Scene scene = test::make_yard_scene(3);
  test::SpinningLidar lidar;
  lidar.rings = 48;
  lidar.range_noise = 0.01;
  Drive drive;
  drive.stop_after = 2.5;
  gpinit::LidarFrontend front;
  std::mt19937 rng(8);
  int holding_while_moving = 0;
  gpinit::GroundWindowStatus last_moving;
  for (int k = 0; k < 45; ++k) {
    const double t0 = 0.1 * k;
    const auto& r = front.process(test::simulate_scan(scene, lidar, drive, t0, k, &rng));
    ASSERT_TRUE(r.plane.valid) << k;
    EXPECT_NEAR(r.height, drive.height, 0.02) << k;
    if (t0 + 0.1 < drive.stop_after && r.window.holding) {
      ++holding_while_moving;
      last_moving = r.window;
    }
    if (t0 > drive.stop_after + 0.2) {
      EXPECT_FALSE(r.window.holding) << k;
      EXPECT_EQ(r.window.reason, gpinit::WindowReason::kStandingStill) << k;
    }
  }
  EXPECT_GT(holding_while_moving, 5);
  EXPECT_NEAR(last_moving.height, drive.height, 0.01);
  EXPECT_NEAR(rad2deg(last_moving.roll), rad2deg(drive.roll), 0.2);
  EXPECT_NEAR(rad2deg(last_moving.pitch), rad2deg(drive.pitch), 0.2);
  EXPECT_NEAR(rad2deg(last_moving.heading), 0.0, 1.0);
}

TEST(LidarFrontend, NoGroundKeepsTheWindowOpen) {
  // A sensor looking only upwards (all beams above the horizon) sees no ground.
  const test::Scene scene = test::make_yard_scene(3);
  test::SpinningLidar lidar;
  lidar.min_elevation_deg = 5;
  lidar.max_elevation_deg = 30;
  Drive drive;
  gpinit::LidarFrontend front;
  gpinit::GroundWindowStatus st;
  for (int k = 0; k < 15; ++k) st = front.process(test::simulate_scan(scene, lidar, drive, 0.1 * k, k)).window;
  EXPECT_FALSE(st.holding);
  EXPECT_EQ(st.reason, gpinit::WindowReason::kNoGround);
}

TEST(LidarFrontend, NoHeapAllocationPerScanAfterWarmUp) {
  const test::Scene scene = test::make_yard_scene(3);
  test::SpinningLidar lidar;
  lidar.rings = 64;
  lidar.min_elevation_deg = -45;
  lidar.max_elevation_deg = 45;
  Drive drive;
  drive.height = 0.55;
  drive.speed = 0.8;
  std::vector<LidarScan> scans;
  for (int k = 0; k < 14; ++k) scans.push_back(test::simulate_scan(scene, lidar, drive, 0.1 * k, k));
  // An empty scan and a scan with invalid points are part of the steady state too.
  LidarScan empty;
  empty.stamp_ns = scans.back().stamp_ns + 100000000;
  empty.frame_id = 14;
  scans.push_back(empty);
  // The defaults and the opt-in within-sweep deskew (its joint solve is fixed-size).
  for (const bool within_sweep : {false, true}) {
    gpinit::LidarFrontendConfig cfg;
    cfg.odometry.deskew_within_sweep = within_sweep;
    gpinit::LidarFrontend front(cfg);
    for (int k = 0; k < 3; ++k) front.process(scans[k]);
    std::int64_t allocations = 0;
    for (std::size_t k = 3; k < scans.size(); ++k) {
      test::AllocCountScope scope;
      front.process(scans[k]);
      allocations += scope.allocations();
    }
    EXPECT_EQ(allocations, 0) << "within_sweep " << within_sweep;
    EXPECT_GT(front.memory_bytes(), 0u);
  }
}


// A trot (0.5 m high wide-FoV sensor, 0.8 m/s, 2 Hz roll / pitch of 2 deg, 2 cm bob): the filter's
// constant-velocity twist lags the gait and the plane fitted to its deskew tilts with the gait phase.
// The window's plane, refitted one scan late with the centred twist of the poses on either side, must be
// closer to the true ground (flat z = 0 here) than the per-scan plane (RMS normal error 0.33 -> 0.22 deg
// when written; without the refit the ratio is 1), and the window must end one scan
// before the newest.
TEST(LidarFrontend, WindowPlaneWithTheCentredTwistFollowsAGait) {
  const test::Scene scene = test::make_yard_scene(5);
  test::SpinningLidar lidar;
  lidar.rings = 64;
  lidar.min_elevation_deg = -45;
  lidar.max_elevation_deg = 45;
  lidar.range_noise = 0.01;
  const test::PoseFn gait = [](double t) {
    const double ph = 2 * geometry::kPi * 2.0 * t;
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(0.8 * t, 0.0, 0.5 + 0.02 * std::sin(2 * ph));
    T.linear() = geometry::rpy_to_rotation(Vec3(deg2rad(2.0) * std::sin(ph), deg2rad(2.0) * std::cos(ph), 0.0));
    return T;
  };
  gpinit::LidarFrontend front;
  ASSERT_TRUE(front.config().window_centred_twist);
  std::vector<std::int64_t> stamps;
  double e2_scan = 0, e2_window = 0;
  int n_scan = 0, n_window = 0;
  const auto normal_error_deg = [&](const lidar::GroundPlane& pl, std::int64_t stamp_ns) {
    const Vec3 n_true = gait(1e-9 * static_cast<double>(stamp_ns)).linear().transpose() * Vec3::UnitZ();
    return rad2deg(std::acos(std::clamp(pl.normal.dot(n_true), -1.0, 1.0)));
  };
  for (int k = 0; k < 30; ++k) {
    const auto& r = front.process(test::simulate_scan(scene, lidar, gait, 0.1 * k, k));
    stamps.push_back(r.odometry.stamp_ns);
    if (k < 5) continue;  // the first scans start from an unknown twist
    // The window's newest sample is the previous scan.
    EXPECT_EQ(r.window.t_end_ns, stamps[stamps.size() - 2]) << k;
    if (r.plane.valid) {
      const double e = normal_error_deg(r.plane, r.odometry.stamp_ns);
      e2_scan += e * e;
      ++n_scan;
    }
    if (r.window_plane.valid) {
      const double e = normal_error_deg(r.window_plane, r.window.t_end_ns);
      e2_window += e * e;
      ++n_window;
    }
  }
  ASSERT_GT(n_scan, 20);
  ASSERT_GT(n_window, 20);
  const double rms_scan = std::sqrt(e2_scan / n_scan), rms_window = std::sqrt(e2_window / n_window);
  EXPECT_LT(rms_window, 0.8 * rms_scan) << "per-scan plane " << rms_scan << " deg, window plane " << rms_window << " deg";
}

}  // namespace
}  // namespace galibr
