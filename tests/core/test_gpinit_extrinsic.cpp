// Wahba, hand-eye and the combined initial extrinsic on synthetic data with known answers.
#include "core/geometry/se3.hpp"
#include "core/gpinit/hand_eye.hpp"
#include "core/gpinit/initial_extrinsic.hpp"
#include "tests/core/gpinit_test_rig.hpp"
#include "core/gpinit/wahba.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace galibr;
using namespace galibr::gpinit;
using geometry::deg2rad;
using geometry::rad2deg;

namespace {

using test::make_T_camera_lidar;
using test::perturb;

// Keyframes of a rig driving over flat ground z = 0 (world), LiDAR 1.5 m high, with yaw rate.
// `wobble_deg`: roll/pitch jitter of the rig between keyframes (it moves a camera with a lever arm
// too, so it excites the lever arm on its own).
std::vector<GpKeyframe> synthetic_drive(const Isometry3& T_c_l, double yaw_rate, int n, std::mt19937& rng,
                                        double normal_noise_rad = 0.005, int wrong_planes = 0,
                                        double wobble_deg = 1.0, double step_scale = 1.0) {
  std::vector<GpKeyframe> out;
  const Isometry3 T_l_c = T_c_l.inverse();
  std::normal_distribution<double> pitch(0, deg2rad(wobble_deg) + 1e-12), hn(0, 0.01);
  double x = 0, y = 0, yaw = 0;
  for (int k = 0; k < n; ++k) {
    Isometry3 T_w_l = Isometry3::Identity();
    T_w_l.linear() = geometry::rpy_to_rotation(Vec3(0.5 * pitch(rng), pitch(rng), yaw));
    T_w_l.translation() = Vec3(x, y, 1.5);
    GpKeyframe g;
    g.stamp_ns = k * 100'000'000LL;
    g.T_world_lidar = T_w_l;
    g.T_world_camera = T_w_l * T_l_c;
    test::add_flat_ground_observations(g, normal_noise_rad, rng, hn);
    if (k < wrong_planes) g.n_c = (g.T_world_camera.inverse().linear() * Vec3::UnitY()).normalized();  // a vehicle side
    out.push_back(std::move(g));
    // Varying turn rate (left and right) and speed: constant-curvature motion would leave the yaw
    // and the lever arm coupled (the classic hand-eye degeneracy).
    const double step = step_scale * (0.4 + 0.2 * std::sin(0.7 * k));
    x += std::cos(yaw) * step;
    y += std::sin(yaw) * step;
    yaw += yaw_rate * std::sin(0.35 * k);
  }
  return out;
}

// The straight drive (40 keyframes, no turns) of the straight-drive tests: `wrong_planes` camera
// planes on a vehicle side, `wobble_deg` of roll/pitch wobble.
struct StraightDrive {
  Isometry3 T_c_l = make_T_camera_lidar(Vec3(1.5, -2, 2.5), Vec3(0.3, -0.08, -0.25));
  std::vector<GpKeyframe> keyframes;
};
StraightDrive straight_drive(int wrong_planes, double wobble_deg) {
  StraightDrive d;
  std::mt19937 rng(4);
  d.keyframes = synthetic_drive(d.T_c_l, 0.0, 40, rng, 0.006, wrong_planes, wobble_deg);
  return d;
}

}  // namespace

TEST(GpinitWahba, RecoversKnownRotationWithCovariance) {
  std::mt19937 rng(1);
  const Mat3 R = geometry::rpy_to_rotation(Vec3(0.3, -0.4, 1.2));
  std::vector<DirectionPair> pairs;
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 50; ++i) {
    const Vec3 a = Vec3(u(rng), u(rng), u(rng)).normalized();
    pairs.push_back({a, perturb(R * a, 0.002, rng), 0.002});
  }
  const WahbaResult w = solve_wahba(pairs);
  ASSERT_TRUE(w.ok);
  EXPECT_LT(rad2deg(geometry::so3_log(w.R * R.transpose()).norm()), 0.1);
  EXPECT_LT(std::sqrt(w.covariance.trace()), deg2rad(0.2));
}

TEST(GpinitWahba, ParallelDirectionsAreDegenerate) {
  std::vector<DirectionPair> pairs(5, DirectionPair{Vec3::UnitZ(), Vec3::UnitZ(), 0.01});
  EXPECT_FALSE(solve_wahba(pairs).ok);
}

TEST(GpinitHandEye, LeverArmFromTurns) {
  const Isometry3 T_c_l = make_T_camera_lidar(Vec3(1, -2, 3), Vec3(0.25, -0.1, -0.3));
  const Isometry3 T_l_c = T_c_l.inverse();
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> yaw(-0.4, 0.4);
  Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
  Eigen::Vector4d g = Eigen::Vector4d::Zero();
  std::vector<RelativeMotion> motions;
  for (int i = 0; i < 20; ++i) {
    Isometry3 dl = Isometry3::Identity();
    dl.linear() = geometry::rpy_to_rotation(Vec3(0.02 * yaw(rng), 0.02 * yaw(rng), yaw(rng)));
    dl.translation() = Vec3(0.5, 0.05 * yaw(rng), 0.0);
    const Isometry3 dc = T_c_l * dl * T_l_c;
    RelativeMotion m{dl.linear(), dl.translation(), dc.linear(), dc.translation() / 1.1};  // camera scale off by 1.1
    motions.push_back(m);
    Eigen::Matrix<double, 3, 4> A;
    Vec3 b;
    lever_arm_rows(m, T_c_l.linear(), &A, &b);
    H += A.transpose() * A;
    g += A.transpose() * b;
  }
  const Eigen::Vector4d x = H.ldlt().solve(g);
  EXPECT_LT((x.head<2>() - T_l_c.translation().head<2>()).norm(), 1e-6);  // horizontal lever arm
  EXPECT_NEAR(x(3), 1.1, 1e-6);                                            // scale correction
  const auto axes = rotation_axis_pairs(motions, 0.05, 0.002);
  EXPECT_GT(axes.size(), 10u);
  for (const auto& p : axes) EXPECT_LT(residual_angle(T_c_l.linear(), p), 1e-6);
}

TEST(GpinitInitialExtrinsic, CombineGroundPosesRecoversHeightRollPitch) {
  const Vec3 n_l = geometry::rpy_to_rotation(Vec3(0.01, -0.02, 0)).transpose() * Vec3::UnitZ();
  const double h_l = 1.7;
  // Camera straight above/below the LiDAR along the ground normal (horizontal offsets are not
  // observable from two ground poses).
  const Isometry3 T_c_l = [&] {
    Isometry3 T_l_c = make_T_camera_lidar(Vec3(2, -3, 1), Vec3::Zero()).inverse();
    T_l_c.translation() = -0.25 * n_l;
    return Isometry3(T_l_c.inverse());
  }();
  const Vec3 v_l = Vec3(1, 0, 0) - Vec3(1, 0, 0).dot(n_l) * n_l;
  const Vec3 n_c = T_c_l.linear() * n_l;
  const Isometry3 T_l_c = T_c_l.inverse();
  const double h_c = h_l + n_l.dot(T_l_c.translation());
  const Vec3 v_c = T_c_l.linear() * v_l;
  const Isometry3 T = combine_ground_poses(ground_pose(n_l, h_l, v_l), ground_pose(n_c, h_c, v_c));
  const auto e = geometry::extrinsic_error(T, T_c_l);
  EXPECT_LT(e.translation.norm(), 1e-9);
  EXPECT_LT(e.rpy.norm(), 1e-9);
}

TEST(GpinitInitialExtrinsic, StraightDriveRotationAndHeightWithLargeHorizontalSigma) {
  // No roll/pitch jitter: with 1 deg of it and a noise-free camera the joint rotation + lever-arm
  // solve observes the lever arm through the jitter's rotations (correctly), which is not this case.
  const StraightDrive d = straight_drive(4, 0.0);
  const InitialExtrinsic r = solve_initial_extrinsic(d.keyframes);
  ASSERT_TRUE(r.ok) << r.reason;
  const auto e = geometry::extrinsic_error(r.T_camera_lidar, d.T_c_l);
  EXPECT_LT(rad2deg(e.rpy.cwiseAbs().maxCoeff()), 0.5);
  EXPECT_GE(r.planes_rejected, 4);  // the vehicle-side planes
  // Height: the camera-y axis (down) carries the ground constraint.
  EXPECT_LT(std::abs(e.translation.y()), 0.02);
  EXPECT_EQ(r.translation_source[1], "ground");
  // The horizontal lever arm is (nearly) unobservable going straight: large sigma, and the
  // error within it.
  EXPECT_GT(r.sigma[0], 0.05);
  EXPECT_LT(std::abs(e.translation.x()), 3 * r.sigma[0]);
}

TEST(GpinitInitialExtrinsic, SigmaModelHeightAddsTheOtherGroundModelsOnlyToHeight) {
  const Isometry3 T_c_l = make_T_camera_lidar(Vec3(-1, 2, -3), Vec3(0.3, -0.08, -0.25));
  std::mt19937 rng(11);
  auto kfs = synthetic_drive(T_c_l, deg2rad(8), 45, rng, 0.02);
  // The rig's LiDAR ground (0.7 m grid) made 4 x denser along the world ground, so that every camera
  // point has a local LiDAR plane of its own (min_local_points within local_radius_m).
  for (auto& g : kfs) {
    const Mat3 R_l_w = g.T_world_lidar.linear().transpose();
    const std::vector<Vec3> base = g.lidar_ground;
    for (const Vec3& shift : {Vec3(0.35, 0, 0), Vec3(0, 0.35, 0), Vec3(0.35, 0.35, 0)})
      for (const Vec3& q : base) g.lidar_ground.push_back(q + R_l_w * shift);
  }
  InitialExtrinsicConfig without;
  without.sigma_model_height = false;
  const InitialExtrinsic r0 = solve_initial_extrinsic(kfs, without);
  InitialExtrinsicConfig with;
  with.sigma_model_height = true;
  const InitialExtrinsic r1 = solve_initial_extrinsic(kfs, with);
  ASSERT_TRUE(r0.ok) << r0.reason;
  ASSERT_TRUE(r1.ok) << r1.reason;
  const double hr = r0.quality.at("gpinit_model_rows_height_m"), hp = r0.quality.at("gpinit_model_pointwise_height_m");
  // Flat ground, one rigid solution: the other models agree with the solved height to millimetres.
  ASSERT_GE(hr, 0);
  ASSERT_GE(hp, 0);
  EXPECT_LT(hr, 0.005);
  EXPECT_LT(hp, 0.005);
  EXPECT_DOUBLE_EQ(r1.quality.at("gpinit_model_rows_height_m"), hr);
  EXPECT_NEAR(r1.sigma[1], std::hypot(r0.sigma[1], hr, hp), 1e-12);
  for (int i : {0, 2, 3, 4, 5}) EXPECT_DOUBLE_EQ(r1.sigma[i], r0.sigma[i]) << i;
  EXPECT_TRUE(r1.T_camera_lidar.isApprox(r0.T_camera_lidar));
}

TEST(GpinitInitialExtrinsic, SigmaModelRotationAddsTheTwoRotationModelsOnlyToRotation) {
  const Isometry3 T_c_l = make_T_camera_lidar(Vec3(-1, 2, -3), Vec3(0.3, -0.08, -0.25));
  std::mt19937 rng(12);
  const auto kfs = synthetic_drive(T_c_l, deg2rad(8), 45, rng, 0.02);
  InitialExtrinsicConfig without;
  without.sigma_model_rotation = false;
  const InitialExtrinsic r0 = solve_initial_extrinsic(kfs, without);
  InitialExtrinsicConfig with;
  with.sigma_model_rotation = true;
  const InitialExtrinsic r1 = solve_initial_extrinsic(kfs, with);
  ASSERT_TRUE(r0.ok) << r0.reason;
  ASSERT_TRUE(r1.ok) << r1.reason;
  ASSERT_EQ(r0.quality.at("gpinit_joint_lever_arm"), 1);
  double largest = 0;
  for (int i = 0; i < 3; ++i) largest = std::max(largest, std::abs(r0.quality.at("gpinit_model_rotation_" + std::to_string(i) + "_deg")));
  EXPECT_GT(largest, 1e-6);  // the noisy drive moves the joint solve off the alternation's rotation
  for (int i = 0; i < 3; ++i) {
    const double m = deg2rad(r0.quality.at("gpinit_model_rotation_" + std::to_string(i) + "_deg"));
    // One rigid, noise-only solution: the joint and the alternation's rotation agree within 0.05 deg.
    EXPECT_LT(std::abs(m), deg2rad(0.05)) << i;
    EXPECT_NEAR(r1.sigma[3 + i], std::hypot(r0.sigma[3 + i], m), 1e-12) << i;
    EXPECT_DOUBLE_EQ(r1.sigma[i], r0.sigma[i]) << i;
  }
  EXPECT_TRUE(r1.T_camera_lidar.isApprox(r0.T_camera_lidar));
}

TEST(GpinitInitialExtrinsic, RowsFollowingTheRotationKeepAStraightDriveHeight) {
  const StraightDrive d = straight_drive(4, 0.0);
  InitialExtrinsicConfig cfg;
  cfg.ground_rows_follow_rotation = true;
  const InitialExtrinsic r = solve_initial_extrinsic(d.keyframes, cfg);
  ASSERT_TRUE(r.ok) << r.reason;
  const auto e = geometry::extrinsic_error(r.T_camera_lidar, d.T_c_l);
  EXPECT_LT(std::abs(e.translation.y()), 0.02);
  EXPECT_LT(rad2deg(e.rpy.cwiseAbs().maxCoeff()), 0.5);
}

TEST(GpinitInitialExtrinsic, TurnsMakeTheLeverArmObservable) {
  const Isometry3 T_c_l = make_T_camera_lidar(Vec3(-1, 2, -3), Vec3(0.3, -0.08, -0.25));
  std::mt19937 rng(8);
  const auto kfs = synthetic_drive(T_c_l, deg2rad(8), 45, rng);
  const InitialExtrinsic r = solve_initial_extrinsic(kfs);
  ASSERT_TRUE(r.ok) << r.reason;
  const auto e = geometry::extrinsic_error(r.T_camera_lidar, T_c_l);
  EXPECT_LT(rad2deg(e.rpy.cwiseAbs().maxCoeff()), 0.3);
  EXPECT_LT(e.translation.norm(), 0.04);
  EXPECT_GT(r.turns_used, 10);
  for (int i = 0; i < 3; ++i) EXPECT_NE(r.translation_source[i], "none") << i;
  for (int i = 0; i < 3; ++i) EXPECT_LT(r.sigma[i], 0.1) << i;
}

TEST(GpinitInitialExtrinsic, WobbleWithoutTurnsLeavesTheHorizontalLeverArmAtThePrior) {
  // Straight, with 1 deg of roll/pitch wobble (a legged robot's gait, rough ground): the wobble's
  // rotations move the camera by wobble x lever arm (millimetres). On real odometry that is the
  // size of its own error (sim quadruped_forest / rover_yard: lateral 6-14 cm off at sigma 3-8 cm),
  // so the lever arm is taken from turns only: the horizontal axes are held at zero with the
  // prior's sigma, the error inside it. The old rule took the wobble as lever-arm information.
  const StraightDrive d = straight_drive(0, 1.0);
  const InitialExtrinsic r = solve_initial_extrinsic(d.keyframes);
  ASSERT_TRUE(r.ok) << r.reason;
  const auto e = geometry::extrinsic_error(r.T_camera_lidar, d.T_c_l);
  EXPECT_EQ(r.translation_source[1], "ground");
  EXPECT_LT(std::abs(e.translation.y()), 0.02);
  for (int i : {0, 2}) {
    EXPECT_EQ(r.translation_source[i], "none") << i;
    EXPECT_GT(r.sigma[i], 0.3) << i;
    EXPECT_LT(std::abs(e.translation(i)), r.sigma[i]) << i;
  }
  InitialExtrinsicConfig wobble;
  wobble.lever_arm_from_turns = false;
  wobble.unsolved_variance_is_prior = false;
  const InitialExtrinsic r0 = solve_initial_extrinsic(d.keyframes, wobble);
  ASSERT_TRUE(r0.ok) << r0.reason;
  EXPECT_TRUE(r0.translation_source[0] != "none" || r0.translation_source[2] != "none");
}

TEST(GpinitInitialExtrinsic, NoCameraPlanesIsReported) {
  const Isometry3 T_c_l = make_T_camera_lidar(Vec3(0, 0, 0), Vec3(0.2, 0, -0.2));
  std::mt19937 rng(9);
  auto kfs = synthetic_drive(T_c_l, 0.0, 20, rng);
  for (auto& k : kfs) k.camera_plane_ok = false;
  const InitialExtrinsic r = solve_initial_extrinsic(kfs);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason_code, ReasonCode::kNoCameraGround);
}

TEST(GpinitInitialExtrinsic, CameraPlanesConsistentAmongThemselvesButNotWithTheMotionAreNoInit) {
  // Every camera "ground" normal is 20 deg off the true one in the same way (a sloped surface the
  // camera takes for the ground, or a camera-side bias): the planes agree with each other, so the
  // consensus keeps them, but no rotation maps both the LiDAR normals and the LiDAR motion onto the
  // camera's. This must not become an init.
  const Isometry3 T_c_l = make_T_camera_lidar(Vec3(1, -2, 1), Vec3(0.2, -0.05, -0.2));
  std::mt19937 rng(12);
  auto kfs = synthetic_drive(T_c_l, 0.0, 40, rng);
  const Mat3 tilt = Eigen::AngleAxisd(deg2rad(20), Vec3::UnitX()).toRotationMatrix();
  for (auto& k : kfs) k.n_c = tilt * k.n_c;
  const InitialExtrinsic r = solve_initial_extrinsic(kfs);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason_code, ReasonCode::kSubsetDisagreement) << r.reason;
}

TEST(GpinitInitialExtrinsic, SensorBumpedMidRunIsSubsetDisagreement) {
  // The camera turns by 5 deg about its forward axis half-way: each half alone is consistent, and
  // the pooled fit's residuals stay within a few degrees, but the halves disagree.
  const Isometry3 T1 = make_T_camera_lidar(Vec3(1, -2, 1), Vec3(0.2, -0.05, -0.2));
  Isometry3 T2 = T1;
  T2.linear() = Eigen::AngleAxisd(deg2rad(5), Vec3::UnitZ()).toRotationMatrix() * T1.linear();
  std::mt19937 rng(13);
  auto kfs = synthetic_drive(T1, deg2rad(4), 40, rng);
  for (std::size_t k = kfs.size() / 2; k < kfs.size(); ++k) {
    auto& g = kfs[k];
    const Isometry3 T_l_c2 = T2.inverse();
    const Isometry3 T_w_c_old = g.T_world_camera;
    g.T_world_camera = g.T_world_lidar * T_l_c2;
    const Mat3 dR = g.T_world_camera.linear().transpose() * T_w_c_old.linear();  // old camera -> new camera
    g.n_c = dR * g.n_c;
    for (auto& p : g.camera_ground) p = g.T_world_camera.inverse() * (T_w_c_old * p);
  }
  // The camera chain is one SfM segment per half (a bump breaks tracking).
  for (std::size_t k = kfs.size() / 2; k < kfs.size(); ++k) kfs[k].segment = 1;
  const InitialExtrinsic r = solve_initial_extrinsic(kfs);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason_code, ReasonCode::kSubsetDisagreement) << r.reason;
  // Either half alone is an init. A half is 2 s: with the default 1 s chords its own split check
  // has almost no chord inside each 1 s half (measured: 4.18 deg apart, no init), so consecutive
  // keyframes here; a window must span several chords.
  const std::vector<GpKeyframe> first(kfs.begin(), kfs.begin() + kfs.size() / 2);
  InitialExtrinsicConfig per_step;
  per_step.motion_chord_s = 0;
  const InitialExtrinsic r1 = solve_initial_extrinsic(first, per_step);
  ASSERT_TRUE(r1.ok) << r1.reason;
  EXPECT_LT(rad2deg(geometry::extrinsic_error(r1.T_camera_lidar, T1).rpy.cwiseAbs().maxCoeff()), 0.5);
}

TEST(GpinitInitialExtrinsic, GaitPeriodicOdometryErrorAveragesOutOverChords) {
  // A walking robot: 0.1 s keyframe steps of ~8 cm, and a LiDAR odometry whose pose carries a
  // gait-periodic vertical error (+-3 cm at 1.4 Hz, zero mean: sim quadruped_forest shows +-3-5 cm
  // per step, `galibr gpdiag` motion split). Over single steps the LiDAR and camera directions
  // disagree by ~20 deg RMS (no init); over >= 1 s chords the error is ~2A / chord length.
  const Isometry3 T_c_l = make_T_camera_lidar(Vec3(1, -7, 2), Vec3(0.2, 0.0, -0.15));
  std::mt19937 rng(21);
  auto kfs = synthetic_drive(T_c_l, deg2rad(3), 60, rng, 0.005, 0, 1.0, 0.2);
  for (auto& g : kfs) {
    const double t = 1e-9 * static_cast<double>(g.stamp_ns);
    g.T_world_lidar.translation().z() += 0.03 * std::sin(2 * 3.14159265358979 * 1.4 * t);
  }
  InitialExtrinsicConfig per_step;
  per_step.motion_chord_s = 0;
  const InitialExtrinsic r0 = solve_initial_extrinsic(kfs, per_step);
  EXPECT_FALSE(r0.ok);
  EXPECT_EQ(r0.reason_code, ReasonCode::kSubsetDisagreement) << r0.reason;
  const InitialExtrinsic r = solve_initial_extrinsic(kfs);
  ASSERT_TRUE(r.ok) << r.reason;
  const auto e = geometry::extrinsic_error(r.T_camera_lidar, T_c_l);
  EXPECT_LT(rad2deg(e.rpy.cwiseAbs().maxCoeff()), 1.0);
  EXPECT_LT(r.quality.at("gpinit_motion_rms_deg"), 5.0);
}

TEST(GpinitInitialExtrinsic, GroundRowBiasDoesNotMoveTheChordScale) {
  // The camera's ground points sit 3 cm below the LiDAR ground they are compared with (two sensors
  // seeing different patches of uneven terrain: sim car_rural). The metric scale is right (the
  // LiDAR chords gave it). The ground rows observe height - (camera height) x scale along one
  // direction; when they also corrected the scale (ninth session) this bias moved it by 0.08 %.
  // Now only the step lengths correct it, so it stays and only the height takes the bias.
  const StraightDrive d = straight_drive(0, 0.0);
  std::vector<GpKeyframe> kfs = d.keyframes;
  for (auto& g : kfs) {
    const Vec3 down = -(g.T_world_camera.inverse().linear() * Vec3::UnitZ());
    for (auto& p : g.camera_ground) p += 0.03 * down;
  }
  const InitialExtrinsic r = solve_initial_extrinsic(kfs);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_LT(std::abs(r.scale_correction - 1), 2e-4) << r.scale_correction;
  const auto e = geometry::extrinsic_error(r.T_camera_lidar, d.T_c_l);
  EXPECT_LT(rad2deg(e.rpy.cwiseAbs().maxCoeff()), 0.5);
  EXPECT_LT(std::abs(e.translation.y()), 0.045);  // the 3 cm bias and no more
}

TEST(GpinitInitialExtrinsic, StepLengthsCorrectAWrongChordScale) {
  // The camera side 2 % too long (a chord scale from few chords): the step lengths correct it.
  const StraightDrive d = straight_drive(0, 0.0);
  std::vector<GpKeyframe> kfs = d.keyframes;
  for (auto& g : kfs) {
    g.T_world_camera.translation() *= 1.02;
    g.d_c *= 1.02;
    for (auto& p : g.camera_ground) p *= 1.02;
  }
  const InitialExtrinsic r = solve_initial_extrinsic(kfs);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_NEAR(r.scale_correction, 1 / 1.02, 0.003);
  const auto e = geometry::extrinsic_error(r.T_camera_lidar, d.T_c_l);
  EXPECT_LT(std::abs(e.translation.y()), 0.015);
}
