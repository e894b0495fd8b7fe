// Camera ground plane from synthetic triangulated points.
#include "core/geometry/se3.hpp"
#include "core/gpinit/camera_ground.hpp"
#include "core/gpinit/motion_direction.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace galibr;
using namespace galibr::gpinit;

namespace {
// Camera 1.2 m above the ground, pitched down 4 deg, rolled 2 deg.
struct GroundRig {
  Mat3 R_c_w;  // world z up, x forward; camera y down
  Vec3 n_c;    // true ground normal in the camera frame (up)
  double h = 1.2;
  GroundRig() {
    Mat3 R_w_c0;
    R_w_c0.col(0) = -Vec3::UnitY();
    R_w_c0.col(1) = -Vec3::UnitZ();
    R_w_c0.col(2) = Vec3::UnitX();
    const Mat3 tilt = geometry::rpy_to_rotation(Vec3(geometry::deg2rad(2), geometry::deg2rad(4), 0));
    R_c_w = (tilt * R_w_c0).transpose();
    n_c = R_c_w * Vec3::UnitZ();
  }
  Vec3 to_cam(const Vec3& p_w) const { return R_c_w * (p_w - Vec3(0, 0, h)); }
};
}  // namespace

TEST(CameraGround, PlaneFromGroundPointsWithClutter) {
  GroundRig s;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> fx(2, 20), fy(-5, 5), fz(0, 3);
  std::normal_distribution<double> noise(0, 0.01);
  std::vector<Vec3> pts;
  for (int i = 0; i < 200; ++i) pts.push_back(s.to_cam(Vec3(fx(rng), fy(rng), noise(rng))));
  // A vehicle side: vertical plane y = 2.5, many points, below the camera too.
  for (int i = 0; i < 120; ++i) pts.push_back(s.to_cam(Vec3(fx(rng), 2.5 + noise(rng), 0.2 + 0.8 * fz(rng) / 3)));
  const Vec3 motion = s.R_c_w * Vec3::UnitX();
  const CameraGroundPlane p = fit_camera_ground(pts, motion);
  ASSERT_TRUE(p.valid) << p.why;
  EXPECT_LT(geometry::rad2deg(std::acos(std::min(1.0, p.normal.dot(s.n_c)))), 0.5);
  EXPECT_NEAR(p.d, s.h, 0.02);
  EXPECT_GE(p.inliers, 150);
  EXPECT_LE(p.inliers, 230);  // the wall is not absorbed
}

TEST(CameraGround, WallOnlyIsRejectedByTheMotionCheck) {
  GroundRig s;
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> fy(-4, 4), fz(-1.1, 0.0);
  std::vector<Vec3> pts;
  // A wall across the path (normal along the motion) below the camera's height.
  for (int i = 0; i < 200; ++i) pts.push_back(s.to_cam(Vec3(10.0, fy(rng), s.h + fz(rng))));
  const Vec3 motion = s.R_c_w * Vec3::UnitX();
  EXPECT_FALSE(fit_camera_ground(pts, motion).valid);
}

TEST(CameraGround, TooFewPoints) {
  GroundRig s;
  std::vector<Vec3> pts{s.to_cam(Vec3(5, 0, 0)), s.to_cam(Vec3(6, 1, 0)), s.to_cam(Vec3(7, -1, 0))};
  const CameraGroundPlane p = fit_camera_ground(pts, Vec3::Zero());
  EXPECT_FALSE(p.valid);
  EXPECT_FALSE(p.why.empty());
}

// The motion check's direction on a legged robot's path: forward at 0.6 m/s with a 2 cm vertical
// bob at 2 Hz (step direction ±12° about the ground), keyframes at 10 Hz, camera looking forward.
TEST(CameraGround, MeanMotionDirectionAveragesTheGaitBob) {
  GroundRig s;
  std::vector<PathPose> path;
  const double speed = 0.6, bob = 0.02, f = 2.0;
  for (int k = 0; k < 40; ++k) {
    const double t = 0.1 * k;
    PathPose p;
    p.stamp_ns = static_cast<std::int64_t>(t * 1e9);
    p.segment = k < 30 ? 0 : 1;  // chords never cross a segment
    p.T_world_sensor.linear() = s.R_c_w.transpose();
    p.T_world_sensor.translation() = Vec3(speed * t, 0, s.h + bob * std::sin(2 * M_PI * f * t + 0.3));
    path.push_back(p);
  }
  const Vec3 fwd = s.R_c_w * Vec3::UnitX();  // true mean direction in the camera frame
  auto deg = [](const Vec3& a, const Vec3& b) { return geometry::rad2deg(std::acos(std::clamp(a.dot(b), -1.0, 1.0))); };
  double worst_step = 0, worst_mean = 0;
  for (std::size_t i = 6; i + 6 < 30; ++i) {
    const Vec3 step = (path[i + 1].T_world_sensor.translation() - path[i].T_world_sensor.translation()).normalized();
    worst_step = std::max(worst_step, deg(s.R_c_w * step, fwd));
    worst_mean = std::max(worst_mean, deg(mean_motion_direction(path, i, 0.5), fwd));
  }
  EXPECT_GT(worst_step, 8.0);  // one step fails the 8° motion check ...
  EXPECT_LT(worst_mean, 1.5);  // ... the mean over ±0.5 s passes it
  // Segment ends: one-sided chords within the segment; a lone pose has no direction.
  EXPECT_LT(deg(mean_motion_direction(path, 29, 0.5), fwd), 3.0);
  EXPECT_LT(deg(mean_motion_direction(path, 30, 0.5), fwd), 3.0);
  std::vector<PathPose> lone{path[0]};
  EXPECT_EQ(mean_motion_direction(lone, 0, 0.5), Vec3::Zero());
}
