// Simulator geometry: exact ray intersections, LiDAR points on the surfaces they hit, continuous
// trajectory, ground truth on a known plane, per-seed extrinsics and determinism.
#include "core/sim/extrinsic.hpp"
#include "core/sim/ground_truth.hpp"
#include "core/sim/lidar.hpp"
#include "core/sim/presets.hpp"
#include "core/sim/primitives.hpp"
#include "core/sim/scenario.hpp"
#include "core/sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace galibr::sim {
namespace {

TEST(SimPrimitives, CylinderBoxEllipsoidDistancesAreExact) {
  double t;
  Vec3 n;
  const Primitive cyl = make_cylinder(Vec3(5, 0, 0), 0.3, 4.0, Material::kBark);
  ASSERT_TRUE(intersect(cyl, Vec3(0, 0, 1), Vec3(1, 0, 0), 0, 100, t, n));
  EXPECT_NEAR(t, 4.7, 1e-12);
  EXPECT_NEAR(n.x(), -1.0, 1e-12);
  EXPECT_FALSE(intersect(cyl, Vec3(0, 0, 4.5), Vec3(1, 0, 0), 0, 100, t, n));  // above the top
  const Primitive box = make_box(Vec3(0, 10, 1), Vec3(2, 1, 1), 0.5 * 3.14159265358979, Material::kFacade);
  ASSERT_TRUE(intersect(box, Vec3(0, 0, 1), Vec3(0, 1, 0), 0, 100, t, n));  // yawed 90 deg: y half = 2
  EXPECT_NEAR(t, 8.0, 1e-9);
  EXPECT_NEAR(n.y(), -1.0, 1e-9);
  const Primitive ell = make_ellipsoid(Vec3(0, 0, 10), Vec3(1, 2, 3), Material::kRock);
  ASSERT_TRUE(intersect(ell, Vec3(0, 0, 0), Vec3(0, 0, 1), 0, 100, t, n));
  EXPECT_NEAR(t, 7.0, 1e-12);
}

class SimScenarioTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { scenario_ = make_scenario(make_preset("quadruped_forest"), 3, 4).release(); }
  static void TearDownTestSuite() { delete scenario_; }
  static Scenario* scenario_;
};
Scenario* SimScenarioTest::scenario_ = nullptr;

TEST_F(SimScenarioTest, TerrainHitsLieOnTheBilinearSurface) {
  const World& w = scenario_->world;
  const Vec3 o = scenario_->sim_T_lidar(scenario_->t0_ns).translation();
  int hits = 0;
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const double az = 0.0314 * k, el = -0.02 - 0.004 * (k % 50);  // grazing to steep
    const Vec3 d(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), std::sin(el));
    const Hit h = w.raycast_terrain(o, d, 0.0, 80.0);
    if (!h.valid()) continue;
    ++hits;
    worst = std::max(worst, std::abs(h.point.z() - w.terrain().height(h.point.x(), h.point.y())));
  }
  EXPECT_GT(hits, 150);
  EXPECT_LT(worst, 1e-6);
}

TEST_F(SimScenarioTest, NoiseFreeLidarPointsLieOnTheSurfacesTheyHit) {
  const Scenario& s = *scenario_;
  LidarNoise noise = s.preset.lidar_noise;
  noise.range_sigma = 0;
  noise.dropout = 0;
  noise.dark_dropout = 0;
  const SimScan scan = simulate_scan(s.world, s.trajectory, s.rays, noise, s.preset.style, s.scan_stamps_ns[1], s.t0_ns, 1);
  int ground = 0, objects = 0;
  double worst = 0;
  for (int m = 0; m < scan.columns; m += 3)
    for (int u = 0; u < scan.rows; ++u) {
      const std::size_t k = s.rays.index(u, m);
      if (scan.range_mm[k] == 0) continue;
      const Isometry3 T = s.sim_T_lidar(s.scan_stamps_ns[1] + s.rays.column_offset_ns(m));
      const Vec3 p = T * lidar_point(s.rays, u, m, scan.range_mm[k]);
      if (scan.object[k] == -1) {
        ++ground;
        worst = std::max(worst, std::abs(p.z() - s.world.terrain().height(p.x(), p.y())));
      } else {
        ++objects;
      }
    }
  EXPECT_GT(ground, 10000);
  EXPECT_GT(objects, 500);
  EXPECT_LT(worst, 0.002);  // mm quantisation along grazing rays
}

TEST_F(SimScenarioTest, TrajectoryIsContinuousAndWalksAtPresetSpeed) {
  const Scenario& s = *scenario_;
  const double v = s.preset.motion.speed;
  const Isometry3 a = s.trajectory.pose(0.2), b = s.trajectory.pose(0.2 + 1e-4);
  EXPECT_LT((a.translation() - b.translation()).norm(), 1e-4 * 2 * v);
  const double dist = (s.trajectory.pose(0.3).translation() - s.trajectory.pose(0.0).translation()).norm();
  EXPECT_GT(dist / 0.3, 0.6 * v);
  EXPECT_LT(dist / 0.3, 1.4 * v);
  // Gait: roll varies by a few degrees over a gait period.
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < 50; ++k) {
    const Mat3 R = s.trajectory.pose(0.01 * k).linear();
    const double roll = std::atan2(R(2, 1), R(2, 2));
    lo = std::min(lo, roll);
    hi = std::max(hi, roll);
  }
  EXPECT_GT(hi - lo, 0.02);
  EXPECT_LT(hi - lo, 0.3);
}

TEST(SimGroundTruth, FlatGroundGivesSensorHeightAndVerticalNormal) {
  SimPreset p = make_preset("quadruped_forest");
  p.terrain.relief_amplitude = 0;
  p.terrain.roughness_amplitude = 0;
  p.terrain.slope_x = 0;
  p.motion.gait_roll_amplitude = p.motion.gait_pitch_amplitude = p.motion.gait_bob_amplitude = 0;
  p.world.natural = {};
  p.world.natural.trees_per_100m2 = p.world.natural.rocks_per_100m2 = p.world.natural.bushes_per_100m2 = 0;
  p.world.natural.poles_per_100m2 = 0;
  p.world.margin = 10;
  const auto s = make_scenario(p, 5, 2);
  const GroundSample g = ground_truth(s->world, s->sim_T_lidar(s->t0_ns), 3.0);
  EXPECT_NEAR(g.height, p.motion.sensor_height, 1e-6);
  EXPECT_NEAR(g.normal_lidar.z(), 1.0, 1e-9);
  EXPECT_NEAR(g.roll, 0.0, 1e-9);
  EXPECT_NEAR(g.pitch, 0.0, 1e-9);
}

TEST(SimGroundTruth, RollAndPitchFollowTheNormalConvention) {
  // LiDAR pitched nose-down by 5 deg and rolled by 3 deg over flat ground.
  SimPreset p = make_preset("quadruped_forest");
  p.terrain.relief_amplitude = p.terrain.roughness_amplitude = p.terrain.slope_x = 0;
  p.world.margin = 10;
  p.world.natural.trees_per_100m2 = p.world.natural.rocks_per_100m2 = p.world.natural.bushes_per_100m2 = 0;
  p.world.natural.poles_per_100m2 = 0;
  const auto s = make_scenario(p, 5, 2);
  Isometry3 T = Isometry3::Identity();
  T.linear() = (Eigen::AngleAxisd(0.05236, Vec3::UnitY()) * Eigen::AngleAxisd(0.05236 * 0.6, Vec3::UnitX())).toRotationMatrix();
  T.translation() = Vec3(0, 0, 1.0);
  const GroundSample g = ground_truth(s->world, T, 3.0);
  EXPECT_NEAR(g.pitch, 0.05236, 1e-9);
  EXPECT_NEAR(g.roll, 0.05236 * 0.6, 1e-9);
  EXPECT_NEAR(g.height, 1.0, 1e-9);
}

TEST(SimExtrinsic, DrawsDifferPerSeedAndStayInTheMount) {
  const MountConfig m = make_preset("quadruped_forest").mount;
  const Isometry3 a = draw_extrinsic(m, 1), b = draw_extrinsic(m, 2), a2 = draw_extrinsic(m, 1);
  EXPECT_TRUE(a.matrix().isApprox(a2.matrix(), 0));
  EXPECT_GT((a.inverse().translation() - b.inverse().translation()).norm(), 1e-3);
  for (std::uint64_t seed = 1; seed < 50; ++seed) {
    const Vec3 c = draw_extrinsic(m, seed).inverse().translation();  // camera centre in LiDAR frame
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(c[k] - m.position[k]), m.position_range[k] + 1e-12);
    // The camera looks roughly along LiDAR +x.
    const Vec3 z = draw_extrinsic(m, seed).inverse().linear().col(2);
    EXPECT_GT(z.x(), std::cos(0.35));
  }
}

TEST(SimDeterminism, SameSeedSameScanDifferentSeedDifferentScan) {
  const SimPreset p = make_preset("car_urban");
  const auto a = make_scenario(p, 9, 2), b = make_scenario(p, 9, 2), c = make_scenario(p, 10, 2);
  const SimScan sa = simulate_scan(a->world, a->trajectory, a->rays, p.lidar_noise, p.style, a->scan_stamps_ns[1], a->t0_ns, a->scan_seed(1));
  const SimScan sb = simulate_scan(b->world, b->trajectory, b->rays, p.lidar_noise, p.style, b->scan_stamps_ns[1], b->t0_ns, b->scan_seed(1));
  const SimScan sc = simulate_scan(c->world, c->trajectory, c->rays, p.lidar_noise, p.style, c->scan_stamps_ns[1], c->t0_ns, c->scan_seed(1));
  EXPECT_EQ(sa.range_mm, sb.range_mm);
  EXPECT_NE(sa.range_mm, sc.range_mm);
  EXPECT_FALSE(a->T_camera_lidar.matrix().isApprox(c->T_camera_lidar.matrix(), 1e-6));
}


TEST(SimLidarMount, TiltedLidarSeesTheGroundTiltedAndTheCameraStaysOnTheBody) {
  constexpr double kPi = 3.14159265358979323846;
  // A level body on flat ground; the LiDAR mounted 12 deg nose-down and 4 deg rolled.
  SimPreset p = make_preset("quadruped_forest");
  p.terrain.relief_amplitude = p.terrain.roughness_amplitude = p.terrain.slope_x = 0;
  p.motion.gait_roll_amplitude = p.motion.gait_pitch_amplitude = p.motion.gait_bob_amplitude = 0;
  p.world.margin = 10;
  p.world.natural.trees_per_100m2 = p.world.natural.rocks_per_100m2 = p.world.natural.bushes_per_100m2 = 0;
  p.world.natural.poles_per_100m2 = 0;
  const auto level = make_scenario(p, 5, 2);
  p.motion.lidar_pitch = 12.0 * kPi / 180.0;
  p.motion.lidar_roll = 4.0 * kPi / 180.0;
  const auto tilted = make_scenario(p, 5, 2);
  const std::int64_t t = tilted->t0_ns + 50'000'000;
  const GroundSample g = ground_truth(tilted->world, tilted->sim_T_lidar(t), 3.0);
  EXPECT_NEAR(g.pitch, p.motion.lidar_pitch, 1e-9);
  EXPECT_NEAR(g.roll, p.motion.lidar_roll, 1e-9);
  EXPECT_NEAR(g.height, p.motion.sensor_height, 1e-6);  // rotated about its own origin
  // The camera is where it was on the body; the extrinsic carries the LiDAR's tilt.
  const Isometry3 dc = level->sim_T_camera(t).inverse() * tilted->sim_T_camera(t);
  EXPECT_LT(dc.translation().norm(), 1e-9);
  EXPECT_LT(Eigen::AngleAxisd(dc.linear()).angle(), 1e-9);
  const Mat3 R_lidar_tilt = level->T_camera_lidar.linear().transpose() * tilted->T_camera_lidar.linear();
  EXPECT_LT((R_lidar_tilt - lidar_mount_rotation(p.motion)).norm(), 1e-9);
}

}  // namespace
}  // namespace galibr::sim
