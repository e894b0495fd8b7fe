// The LiDAR GP-init front end end to end on synthetic sweeps: window behaviour on flat straight motion
// and when standing still, pose to ground accuracy, zero allocations per scan after warm-up.
#include "core/geometry/se3.hpp"
#include "core/gpinit/lidar_frontend.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/core/lidar_test_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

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
  gpinit::LidarFrontend front;
  for (int k = 0; k < 3; ++k) front.process(scans[k]);
  std::int64_t allocations = 0;
  for (std::size_t k = 3; k < scans.size(); ++k) {
    test::AllocCountScope scope;
    front.process(scans[k]);
    allocations += scope.allocations();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(front.memory_bytes(), 0u);
}

}  // namespace
}  // namespace galibr
