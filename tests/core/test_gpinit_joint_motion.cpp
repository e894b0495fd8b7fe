// The joint rotation + lever-arm solve of GP-init on synthetic gentle curves with known answers:
// every keyframe step turns less than the turn threshold (no turn axis is used), so only the change
// of the camera's motion direction against the LiDAR's along the window carries the forward lever arm.
#include "core/geometry/se3.hpp"
#include "core/gpinit/initial_extrinsic.hpp"
#include "tests/core/gpinit_test_rig.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace galibr;
using namespace galibr::gpinit;
using geometry::deg2rad;
using geometry::rad2deg;

namespace {

using test::make_T_camera_lidar;
using test::perturb;

// A rig on flat ground (LiDAR 1.5 m high), 0.3 m keyframe steps, heading change per step from
// `turn_deg(k)`; the camera poses carry `cam_noise_m` of position noise (SfM step noise: ~0.3 deg of
// step direction at 1 mm). No roll/pitch wobble unless `tilt_deg` > 0: a wobbling rig's rotations
// between keyframes move a camera with a lever arm too, and would observe it on their own.
template <class Turn>
std::vector<GpKeyframe> drive(const Isometry3& T_c_l, int n, Turn turn_deg, std::mt19937& rng,
                              double tilt_deg = 0.0, double cam_noise_m = 0.001) {
  std::vector<GpKeyframe> out;
  const Isometry3 T_l_c = T_c_l.inverse();
  std::normal_distribution<double> tilt(0, deg2rad(tilt_deg) + 1e-12), hn(0, 0.01), pn(0, cam_noise_m);
  double x = 0, y = 0, yaw = 0;
  for (int k = 0; k < n; ++k) {
    Isometry3 T_w_l = Isometry3::Identity();
    T_w_l.linear() = geometry::rpy_to_rotation(Vec3(tilt(rng), tilt(rng), yaw));
    T_w_l.translation() = Vec3(x, y, 1.5);
    GpKeyframe g;
    g.stamp_ns = k * 200'000'000LL;
    g.T_world_lidar = T_w_l;
    g.T_world_camera = T_w_l * T_l_c;
    g.T_world_camera.translation() += Vec3(pn(rng), pn(rng), pn(rng));
    test::add_flat_ground_observations(g, 0.004, rng, hn);
    out.push_back(std::move(g));
    x += std::cos(yaw) * 0.3;
    y += std::sin(yaw) * 0.3;
    yaw += deg2rad(turn_deg(k));
  }
  return out;
}

// 4.5 m straight, then a 40 deg curve over 9 m (1.33 deg per step, below the 2.9 deg turn threshold).
double straight_then_curve(int k) { return k < 15 ? 0.0 : 40.0 / 30.0; }
double constant_curve(int) { return 40.0 / 30.0; }

const Vec3 kLeverArm(0.35, 0.06, -0.2);  // camera in the LiDAR frame: 35 cm forward

}  // namespace

TEST(GpinitJointMotion, CurveAfterStraightSeparatesYawAndForwardLeverArm) {
  const Isometry3 T_c_l = make_T_camera_lidar(Vec3(1, -2, 2), kLeverArm);
  std::mt19937 rng(21);
  const auto kfs = drive(T_c_l, 45, straight_then_curve, rng);
  // Consecutive-keyframe motions: this case is about steps none of which is a turn (a 1 s chord
  // of 10 steps turns 13 deg and gives turn axes).
  InitialExtrinsicConfig per_step;
  per_step.motion_chord_s = 0;
  const InitialExtrinsic r = solve_initial_extrinsic(kfs, per_step);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.turns_used, 0);  // no single step is a turn: only the joint solve sees the lever arm
  const auto e = geometry::extrinsic_error_lidar_axes(r.T_camera_lidar, T_c_l);
  EXPECT_LT(std::abs(rad2deg(e.rpy.z())), 0.25) << "yaw";
  EXPECT_LT(rad2deg(e.rpy.head<2>().cwiseAbs().maxCoeff()), 0.25) << "roll/pitch";
  EXPECT_LT(std::abs(e.translation.x()), 0.06) << "forward";
  EXPECT_LT(std::abs(e.translation.z()), 0.02) << "height";
  // Forward is the camera's z axis here: observed by the motion, with a sigma that covers the error.
  EXPECT_EQ(r.translation_source[2], "motion");
  EXPECT_LT(r.sigma[2], 0.1);
  EXPECT_LT(std::abs(e.translation.x()), 3 * r.sigma[2] + 0.01);
  EXPECT_EQ(r.quality.at("gpinit_joint_lever_arm"), 1);

  // The same data without the joint solve: the forward lever arm stays at the zero prior and the
  // yaw takes its bias (35 cm x 0.078 rad/m curvature ~ 1.5 deg over the curve).
  InitialExtrinsicConfig off;
  off.joint_lever_arm = false;
  const InitialExtrinsic r_off = solve_initial_extrinsic(kfs, off);
  ASSERT_TRUE(r_off.ok) << r_off.reason;
  const auto e_off = geometry::extrinsic_error_lidar_axes(r_off.T_camera_lidar, T_c_l);
  EXPECT_GT(std::abs(rad2deg(e_off.rpy.z())), 0.5) << "the case is the hard one";
}

TEST(GpinitJointMotion, ConstantCurvatureLeavesForwardAtThePriorAndYawSigmaSaysSo) {
  // One curvature over the whole window: yaw and forward lever arm are one direction of the
  // problem. Forward keeps the zero prior (source none), and the yaw's sigma carries the prior's
  // lever-arm uncertainty x the curvature, so the biased yaw is inside it.
  const Isometry3 T_c_l = make_T_camera_lidar(Vec3(1, -2, 2), kLeverArm);
  std::mt19937 rng(22);
  const auto kfs = drive(T_c_l, 40, constant_curve, rng);
  const InitialExtrinsic r = solve_initial_extrinsic(kfs);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.translation_source[2], "none");
  const auto e = geometry::extrinsic_error_lidar_axes(r.T_camera_lidar, T_c_l);
  EXPECT_GT(std::abs(rad2deg(e.rpy.z())), 0.5) << "the bias is there";
  // Yaw about the LiDAR z = about the camera's -y: sigma[4].
  EXPECT_GT(rad2deg(r.sigma[4]), 1.0) << "the yaw gate (1 deg) must not pass";
  EXPECT_LT(std::abs(e.rpy.z()), 3 * r.sigma[4]);
}

TEST(GpinitJointMotion, StraightDriveKeepsTheOldAnswer) {
  // No curvature: the joint solve observes nothing new, and its rotation is the Wahba one.
  const Isometry3 T_c_l = make_T_camera_lidar(Vec3(1, -2, 2), kLeverArm);
  std::mt19937 rng(23);
  const auto kfs = drive(T_c_l, 40, [](int) { return 0.0; }, rng);
  const InitialExtrinsic r = solve_initial_extrinsic(kfs);
  InitialExtrinsicConfig off;
  off.joint_lever_arm = false;
  const InitialExtrinsic r_off = solve_initial_extrinsic(kfs, off);
  ASSERT_TRUE(r.ok) << r.reason;
  ASSERT_TRUE(r_off.ok) << r_off.reason;
  EXPECT_EQ(r.translation_source[0], "none");
  EXPECT_EQ(r.translation_source[2], "none");
  EXPECT_LT(rad2deg(geometry::so3_log(r.T_camera_lidar.linear() * r_off.T_camera_lidar.linear().transpose()).norm()),
            0.05);
  EXPECT_LT((r.T_camera_lidar.translation() - r_off.T_camera_lidar.translation()).norm(), 0.01);
}
