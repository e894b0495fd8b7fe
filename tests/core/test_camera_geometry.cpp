// Two-view geometry, triangulation and bundle adjustment on synthetic points with known poses.
#include "core/camera/bundle_adjustment.hpp"
#include "core/camera/triangulation.hpp"
#include "core/camera/two_view.hpp"
#include "core/geometry/se3.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace galibr;
using namespace galibr::camera;

namespace {

std::vector<Vec3> random_points(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> x(-4, 4), y(-2, 2), z(4, 15);
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) p.emplace_back(x(rng), y(rng), z(rng));
  return p;
}

Eigen::Vector2d project(const Isometry3& T_c_w, const Vec3& X) {
  const Vec3 c = T_c_w * X;
  return {c.x() / c.z(), c.y() / c.z()};
}

}  // namespace

TEST(CameraTwoView, RecoversKnownRelativePose) {
  std::mt19937 rng(3);
  const auto pts = random_points(200, rng);
  Isometry3 T_b_a = Isometry3::Identity();
  T_b_a.linear() = geometry::rpy_to_rotation(Vec3(0.02, -0.05, 0.03));
  T_b_a.translation() = Vec3(0.1, 0.02, -0.9);
  const double f = 500;
  std::normal_distribution<double> px(0, 0.3 / f);
  std::vector<Eigen::Vector2d> a, b;
  for (const auto& X : pts) {
    a.push_back(project(Isometry3::Identity(), X) + Eigen::Vector2d(px(rng), px(rng)));
    b.push_back(project(T_b_a, X) + Eigen::Vector2d(px(rng), px(rng)));
  }
  // A few gross outliers must be rejected by RANSAC.
  for (int i = 0; i < 20; ++i) b[i] += Eigen::Vector2d(0.05, -0.04);
  const TwoViewResult r = estimate_two_view(a, b, f);
  ASSERT_TRUE(r.ok);
  const double rot_err = geometry::so3_log(r.T_b_a.linear() * T_b_a.linear().transpose()).norm();
  EXPECT_LT(geometry::rad2deg(rot_err), 0.2);
  const double dir_err = std::acos(std::clamp(r.T_b_a.translation().normalized().dot(T_b_a.translation().normalized()), -1.0, 1.0));
  EXPECT_LT(geometry::rad2deg(dir_err), 2.0);
  int outliers_flagged = 0;
  for (int i = 0; i < 20; ++i) outliers_flagged += r.inlier[i] ? 0 : 1;
  EXPECT_GE(outliers_flagged, 18);
}

TEST(CameraTwoView, TooFewPointsFails) {
  std::vector<Eigen::Vector2d> a(5, Eigen::Vector2d::Zero()), b(5, Eigen::Vector2d::Zero());
  EXPECT_FALSE(estimate_two_view(a, b, 500).ok);
}

TEST(CameraTriangulation, ExactPointFromThreeViews) {
  const Vec3 X(0.5, -0.3, 8.0);
  std::vector<Isometry3> poses;
  std::vector<Eigen::Vector2d> obs;
  for (int i = 0; i < 3; ++i) {
    Isometry3 T_w_c = Isometry3::Identity();
    T_w_c.translation() = Vec3(0.3 * i, 0, 0.5 * i);
    poses.push_back(T_w_c.inverse());
    obs.push_back(project(poses.back(), X));
  }
  const TriangulationResult r = triangulate(poses, obs);
  ASSERT_TRUE(r.ok);
  EXPECT_LT((r.X_world - X).norm(), 1e-6);
  EXPECT_GT(r.max_angle_rad, geometry::deg2rad(1.0));
}

TEST(CameraTriangulation, PointBehindCameraRejected) {
  std::vector<Isometry3> poses{Isometry3::Identity(), Isometry3::Identity()};
  poses[1].translation() = Vec3(-0.5, 0, 0);
  // Observations consistent with a point behind both cameras.
  const Vec3 X(0.2, 0.1, -5);
  std::vector<Eigen::Vector2d> obs{{X.x() / X.z(), X.y() / X.z()}, {(X.x() - 0.5) / X.z(), X.y() / X.z()}};
  EXPECT_FALSE(triangulate(poses, obs).ok);
}

TEST(CameraBundleAdjustment, ReducesReprojectionErrorAndRecoversStructure) {
  std::mt19937 rng(11);
  const auto pts = random_points(150, rng);
  const double f = 500;
  std::vector<Isometry3> truth;
  for (int i = 0; i < 5; ++i) {
    Isometry3 T_w_c = Isometry3::Identity();
    T_w_c.linear() = geometry::rpy_to_rotation(Vec3(0.0, 0.02 * i, 0.0));
    T_w_c.translation() = Vec3(0.05 * i, 0.0, 0.6 * i);
    truth.push_back(T_w_c.inverse());
  }
  BaProblem p;
  std::normal_distribution<double> noise_px(0, 0.2 / f), noise_pose(0, 0.01), noise_pt(0, 0.1);
  for (int i = 0; i < 5; ++i) {
    Isometry3 T = truth[i];
    if (i >= 2) {
      geometry::Vec6 xi;
      for (int k = 0; k < 6; ++k) xi(k) = noise_pose(rng);
      T = geometry::se3_exp(xi) * T;
    }
    p.T_cam_world.push_back(T);
    p.pose_fixed.push_back(i < 2);
  }
  for (std::size_t j = 0; j < pts.size(); ++j) {
    p.points.push_back(pts[j] + Vec3(noise_pt(rng), noise_pt(rng), noise_pt(rng)));
    for (int i = 0; i < 5; ++i)
      p.observations.push_back({i, static_cast<int>(j), project(truth[i], pts[j]) + Eigen::Vector2d(noise_px(rng), noise_px(rng))});
  }
  // Two gross outliers: Huber keeps them from dragging the solution.
  p.observations[3].xy += Eigen::Vector2d(0.1, 0.1);
  p.observations[17].xy -= Eigen::Vector2d(0.08, 0.0);
  BundleAdjustmentConfig cfg;
  cfg.focal_px = f;
  cfg.max_iterations = 20;
  const BaSummary s = bundle_adjust(p, cfg);
  EXPECT_LT(s.final_rms_px, 0.5 * s.initial_rms_px);
  double pose_err = 0;
  for (int i = 2; i < 5; ++i) pose_err = std::max(pose_err, (p.T_cam_world[i].inverse().translation() - truth[i].inverse().translation()).norm());
  EXPECT_LT(pose_err, 0.01);
  std::vector<double> perr;
  for (std::size_t j = 0; j < pts.size(); ++j) perr.push_back((p.points[j] - pts[j]).norm());
  std::nth_element(perr.begin(), perr.begin() + perr.size() / 2, perr.end());
  EXPECT_LT(perr[perr.size() / 2], 0.05);
}
