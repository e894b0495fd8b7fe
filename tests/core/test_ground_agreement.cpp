// ground_agreement: camera height along the ground normal and tilt against it, between two extrinsics.
#include "core/geometry/se3.hpp"
#include "core/refine/ground_agreement.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace galibr::refine {
namespace {

// A forward camera 0.2 m ahead of and 0.15 m below the LiDAR, tilted 7 deg down; the ground normal
// in the LiDAR frame leans 3 deg (a LiDAR mounted with a pitch).
struct Rig {
  Isometry3 T_camera_lidar;
  Vec3 normal;
};

Rig rig() {
  Mat3 R_lidar_camera;
  R_lidar_camera.col(0) = -Vec3::UnitY();
  R_lidar_camera.col(1) = -Vec3::UnitZ();
  R_lidar_camera.col(2) = Vec3::UnitX();
  R_lidar_camera = R_lidar_camera * Eigen::AngleAxisd(geometry::deg2rad(-7.0), Vec3::UnitX()).toRotationMatrix();
  Isometry3 T_lidar_camera = Isometry3::Identity();
  T_lidar_camera.linear() = R_lidar_camera;
  T_lidar_camera.translation() = Vec3(0.2, 0.03, -0.15);
  Rig r;
  r.T_camera_lidar = T_lidar_camera.inverse();
  r.normal = Eigen::AngleAxisd(geometry::deg2rad(3.0), Vec3::UnitY()) * Vec3::UnitZ();
  return r;
}

// The same camera moved by d (LiDAR frame) and turned by R_lidar (about its centre, LiDAR-frame axes).
Isometry3 moved(const Isometry3& T_camera_lidar, const Vec3& d, const Mat3& R_lidar = Mat3::Identity()) {
  Isometry3 T_lidar_camera = T_camera_lidar.inverse();
  T_lidar_camera.linear() = R_lidar * T_lidar_camera.linear();
  T_lidar_camera.translation() += d;
  return T_lidar_camera.inverse();
}

TEST(GroundAgreement, SameExtrinsicAgrees) {
  const Rig r = rig();
  const GroundAgreement g = ground_agreement(r.T_camera_lidar, r.T_camera_lidar, r.normal);
  EXPECT_NEAR(g.height_m, 0.0, 1e-12);
  EXPECT_NEAR(g.tilt_rad, 0.0, 1e-9);
}

TEST(GroundAgreement, HeightIsTheMoveAlongTheNormalOnly) {
  const Rig r = rig();
  const Vec3 horizontal = r.normal.cross(Vec3::UnitY()).normalized();
  const GroundAgreement up = ground_agreement(r.T_camera_lidar, moved(r.T_camera_lidar, 0.05 * r.normal), r.normal);
  EXPECT_NEAR(up.height_m, 0.05, 1e-9);
  EXPECT_NEAR(up.tilt_rad, 0.0, 1e-9);
  const GroundAgreement down = ground_agreement(r.T_camera_lidar, moved(r.T_camera_lidar, -0.04 * r.normal), r.normal);
  EXPECT_NEAR(down.height_m, -0.04, 1e-9);
  // 20 cm sideways or forward (GP-init cannot see these on a straight drive) is no disagreement.
  const GroundAgreement side = ground_agreement(r.T_camera_lidar, moved(r.T_camera_lidar, 0.2 * horizontal), r.normal);
  EXPECT_NEAR(side.height_m, 0.0, 1e-9);
  EXPECT_NEAR(side.tilt_rad, 0.0, 1e-9);
}

TEST(GroundAgreement, TiltCountsRotationsAwayFromTheNormalNotHeading) {
  const Rig r = rig();
  // A heading change (about the ground normal) leaves the tilt against the ground unchanged.
  const Mat3 heading = Eigen::AngleAxisd(geometry::deg2rad(4.0), r.normal).toRotationMatrix();
  const GroundAgreement h = ground_agreement(r.T_camera_lidar, moved(r.T_camera_lidar, Vec3::Zero(), heading), r.normal);
  EXPECT_NEAR(h.tilt_rad, 0.0, 1e-9);
  EXPECT_NEAR(h.height_m, 0.0, 1e-9);
  // 0.7 deg about a horizontal axis is a 0.7 deg tilt.
  const Vec3 axis = r.normal.cross(Vec3::UnitX()).normalized();
  const Mat3 tilt = Eigen::AngleAxisd(geometry::deg2rad(0.7), axis).toRotationMatrix();
  const GroundAgreement t = ground_agreement(r.T_camera_lidar, moved(r.T_camera_lidar, Vec3::Zero(), tilt), r.normal);
  EXPECT_NEAR(geometry::rad2deg(t.tilt_rad), 0.7, 1e-6);
}

}  // namespace
}  // namespace galibr::refine
