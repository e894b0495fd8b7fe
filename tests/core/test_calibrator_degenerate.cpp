// The calibrator end to end on rendered synthetic scenes with exact LiDAR ground samples:
// a straight drive gives a GP-init; the degenerate cases end not_converged with the right reason.
#include "core/pipeline/calibrator.hpp"
#include "tests/core/test_camera_scene.hpp"

#include <gtest/gtest.h>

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
