// The calibrator end to end on rendered synthetic scenes with exact LiDAR ground samples:
// a straight drive gives a GP-init; the degenerate cases end not_converged with the right reason.
#include "core/pipeline/calibrator.hpp"
#include "tests/core/test_camera_scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

using namespace galibr;
using namespace galibr::test_scene;
using geometry::deg2rad;
using geometry::rad2deg;

namespace {

CalibratorConfig gp_only() {
  CalibratorConfig c;
  c.stop_after = "gp-init";
  return c;
}

}  // namespace

TEST(CalibratorSynthetic, StraightDriveGivesGroundBasedInit) {
  const auto K = vga();
  Calibrator cal(gp_only(), K);
  drive(cal, street_scene(), K, kStreetRig, [](double t) { return pose_at(1.2 * t, 0, 1.4, 0.0, 0.01 * std::sin(3 * t)); }, 7.0);
  const CalibrationResult r = cal.finish();
  ASSERT_TRUE(r.has_init) << r.reason;
  EXPECT_EQ(r.stage, "gp-init");
  const auto e = geometry::extrinsic_error(r.T_camera_lidar_init, kStreetRig);
  EXPECT_LT(rad2deg(e.rpy.cwiseAbs().maxCoeff()), 1.0) << e.rpy.transpose();
  EXPECT_LT(std::abs(e.translation.y()), 0.03) << e.translation.transpose();  // camera y = height axis
  EXPECT_EQ(r.translation_source[1], "ground") << "sigma y " << r.sigma[1] << ", error " << e.translation.transpose();
  // Straight motion: the horizontal lever arm is not observable, so GP-init alone is not converged.
  EXPECT_EQ(r.status, CalibrationStatus::kNotConverged);
  EXPECT_EQ(r.reason_code, ReasonCode::kHighUncertainty);
  EXPECT_GT(r.sigma[0], 0.1);
  EXPECT_EQ(cal.state(), CalibratorState::kNotConverged);
}

TEST(CalibratorSynthetic, StandingStillIsNoMotion) {
  const auto K = vga();
  Calibrator cal(gp_only(), K);
  drive(cal, street_scene(), K, kStreetRig, [](double) { return pose_at(0, 0, 1.4, 0.0); }, 3.0);
  const CalibrationResult r = cal.finish();
  EXPECT_EQ(r.status, CalibrationStatus::kNotConverged);
  EXPECT_EQ(r.reason_code, ReasonCode::kNoMotion) << r.reason;
  EXPECT_FALSE(r.has_init);
}

TEST(CalibratorSynthetic, TurningOnTheSpotIsPureRotation) {
  const auto K = vga();
  Calibrator cal(gp_only(), K);
  drive(cal, street_scene(), K, kStreetRig, [](double t) { return pose_at(0, 0, 1.4, deg2rad(25) * t); }, 3.0);
  const CalibrationResult r = cal.finish();
  EXPECT_EQ(r.status, CalibrationStatus::kNotConverged);
  EXPECT_EQ(r.reason_code, ReasonCode::kPureRotation) << r.reason;
}

TEST(CalibratorSynthetic, CameraThatSeesNoGroundIsReported) {
  const auto K = vga();
  Scene walls;
  walls.texture = make_texture(5);
  walls.ground = true;  // the LiDAR still sees its ground; the camera's view has none
  walls.planes.push_back({Vec3::UnitY(), Vec3::UnitX(), Vec3::UnitZ(), 4.0, 60});
  walls.planes.push_back({Vec3::UnitY(), Vec3::UnitX(), Vec3::UnitZ(), -4.0, 60});
  walls.planes.push_back({Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), 40.0, 60});
  Calibrator cal(gp_only(), K);
  drive(cal, walls, K, kStreetRig, [](double t) { return pose_at(1.2 * t, 0, 1.4, 0.0); }, 6.0);
  const CalibrationResult r = cal.finish();
  EXPECT_EQ(r.status, CalibrationStatus::kNotConverged);
  EXPECT_EQ(r.reason_code, ReasonCode::kNoCameraGround) << r.reason;
}

// The LiDAR sees no ground (every sample without a plane) while the camera still sees the road:
// GP-init cannot place the LiDAR over a ground, and the result says so.
TEST(CalibratorSynthetic, LidarThatSeesNoGroundIsNoGround) {
  const auto K = vga();
  Scene road = street_scene();
  road.ground = false;  // LiDAR samples carry no ground points and no plane
  Calibrator cal(CalibratorConfig{}, K);
  drive(cal, road, K, kStreetRig, [](double t) { return pose_at(1.2 * t, 0, 1.4, 0.0, 0.01 * std::sin(3 * t)); }, 7.0);
  const CalibrationResult r = cal.finish();
  EXPECT_EQ(r.status, CalibrationStatus::kNotConverged);
  EXPECT_FALSE(r.has_init);
  EXPECT_EQ(r.reason_code, ReasonCode::kNoGround) << r.reason;
  EXPECT_FALSE(r.reason.empty());
}

// The whole pipeline (refinement included) on a drive whose LiDAR samples hold ground only: GP-init
// holds, refinement has no object silhouettes to match, and the answer is not_converged / no_edges,
// never GP-init's estimate reported as refined.
TEST(CalibratorSynthetic, NoObjectsIsNoEdges) {
  const auto K = vga();
  Calibrator cal(CalibratorConfig{}, K);  // stop_after = "refine"
  drive(cal, street_scene(), K, kStreetRig, [](double t) { return pose_at(1.2 * t, 0, 1.4, 0.0, 0.01 * std::sin(3 * t)); }, 7.0);
  const CalibrationResult r = cal.finish();
  ASSERT_TRUE(r.has_init) << r.reason;
  EXPECT_EQ(r.stage, "refine");
  EXPECT_EQ(r.status, CalibrationStatus::kNotConverged);
  EXPECT_EQ(r.reason_code, ReasonCode::kNoEdges) << r.reason;
  EXPECT_TRUE(r.T_camera_lidar.isApprox(r.T_camera_lidar_init, 1e-12)) << "reported extrinsic is not GP-init's";
}

TEST(CalibratorSynthetic, TooShortIsNotEnoughData) {
  const auto K = vga();
  Calibrator cal(gp_only(), K);
  EXPECT_EQ(cal.state(), CalibratorState::kIdle);
  drive(cal, street_scene(), K, kStreetRig, [](double t) { return pose_at(1.2 * t, 0, 1.4, 0.0); }, 0.7);
  EXPECT_EQ(cal.state(), CalibratorState::kCollecting);
  const CalibrationResult r = cal.finish();
  EXPECT_EQ(r.status, CalibrationStatus::kNotConverged);
  EXPECT_EQ(r.reason_code, ReasonCode::kNotEnoughData) << r.reason;
  EXPECT_EQ(cal.state(), CalibratorState::kNotConverged);
}

TEST(CalibratorSynthetic, NoDataAtAll) {
  Calibrator cal(gp_only(), vga());
  const CalibrationResult r = cal.finish();
  EXPECT_EQ(r.reason_code, ReasonCode::kNotEnoughData);
  EXPECT_FALSE(r.has_init);
}

namespace {

// A LiDAR odometry that is degenerate along the travel over [t0, t1] (a featureless stretch, or the
// start-up before the map holds: sim car_urban seed 2, 40 scans): it reports the weak direction and
// moves at `rate` x the true speed there, so its steps are that much short. 1.2 m/s along x.
std::function<void(double, LidarGroundSample&)> degenerate_stretch(double t0, double t1, double rate) {
  return [=](double t, LidarGroundSample& s) {
    const double lost = (1 - rate) * 1.2 * std::clamp(t - t0, 0.0, t1 - t0);
    s.T_world_lidar.translation().x() -= lost;
    if (t >= t0 && t <= t1) {
      s.weak_translation_count = 1;
      s.weak_translation[0] = Vec3::UnitX();  // LiDAR x = the travel (no yaw)
    }
  };
}

// 5 s of the straight street drive; over [t0, t1] the odometry's steps are 25 % short (below the
// 30 % collapse check, so the scale chain is not cut).
CalibrationResult drive_with_degenerate_stretch(const CalibratorConfig& c, double t0, double t1) {
  const auto K = vga();
  Calibrator cal(c, K);
  drive(cal, street_scene(), K, kStreetRig, [](double t) { return pose_at(1.2 * t, 0, 1.4, 0.0, 0.01 * std::sin(3 * t)); },
        5.0, 30, 10, 0.013, degenerate_stretch(t0, t1, 0.75));
  return cal.finish();
}

}  // namespace

// The stretch covers more than half of the keyframe steps: taken as they are, the median scale is
// 25 % short and the camera's ground height with it (next test). Its steps are left out of the scale
// and of the motions, and the result says so.
TEST(CalibratorSynthetic, DegenerateOdometryStretchIsNotUsedForTheScale) {
  // Consecutive-keyframe motions: with the default 1 s chords the two 1.2 s usable stretches leave
  // 2 motion rows (measured: "too few keyframe motions", no init); this case is about the scale.
  CalibratorConfig c = gp_only();
  c.initial_extrinsic.motion_chord_s = 0;
  const CalibrationResult r = drive_with_degenerate_stretch(c, 1.2, 3.8);
  ASSERT_TRUE(r.has_init) << r.reason;
  const auto e = geometry::extrinsic_error(r.T_camera_lidar_init, kStreetRig);
  EXPECT_LT(std::abs(e.translation.y()), 0.03) << e.translation.transpose();  // camera y = height axis
  EXPECT_LT(rad2deg(e.rpy.cwiseAbs().maxCoeff()), 1.0) << e.rpy.transpose();
  ASSERT_TRUE(r.quality.count("lidar_degenerate_steps"));
  EXPECT_GT(r.quality.at("lidar_degenerate_steps"), 10);
  EXPECT_NE(r.reason.find("degenerate along the travel"), std::string::npos) << r.reason;
}

// The same data with the check off (no weak direction is within acos(2) of anything): the scale
// follows the odometry's short steps. Shows that the stretch above would bias the height.
TEST(CalibratorSynthetic, DegenerateOdometryStretchBiasesTheHeightWhenUsed) {
  CalibratorConfig off = gp_only();
  off.pipeline.degenerate_travel_min_cos = 2.0;
  const CalibrationResult r = drive_with_degenerate_stretch(off, 1.2, 3.8);
  ASSERT_TRUE(r.has_init) << r.reason;
  const auto e = geometry::extrinsic_error(r.T_camera_lidar_init, kStreetRig);
  EXPECT_GT(std::abs(e.translation.y()), 0.1) << e.translation.transpose();
  EXPECT_EQ(r.reason.find("degenerate along the travel"), std::string::npos) << r.reason;
}

// Degenerate along the travel all the way: nothing gives the scale, and the reason says why.
TEST(CalibratorSynthetic, OdometryDegenerateThroughoutIsReported) {
  const CalibrationResult r = drive_with_degenerate_stretch(gp_only(), -1.0, 8.0);
  EXPECT_EQ(r.status, CalibrationStatus::kNotConverged);
  EXPECT_FALSE(r.has_init);
  EXPECT_EQ(r.reason_code, ReasonCode::kDegenerateDirection) << r.reason;
  EXPECT_NE(r.reason.find("degenerate along the travel"), std::string::npos) << r.reason;
}
