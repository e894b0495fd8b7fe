#include "core/geometry/se3.hpp"

#include <gtest/gtest.h>

using namespace galibr;
using namespace galibr::geometry;

TEST(Se3, ExpLogRoundTrip) {
  Vec6 xi;
  xi << 0.3, -0.2, 1.5, 0.4, -0.7, 0.2;
  const Vec6 back = se3_log(se3_exp(xi));
  EXPECT_LT((back - xi).norm(), 1e-9);
}

TEST(Se3, RpyRoundTripAndConvention) {
  const Vec3 rpy(0.1, -0.2, 0.3);
  EXPECT_LT((rotation_to_rpy(rpy_to_rotation(rpy)) - rpy).norm(), 1e-12);
  // yaw about +z maps x onto y
  const Vec3 y = rpy_to_rotation(Vec3(0, 0, kPi / 2)) * Vec3::UnitX();
  EXPECT_NEAR(y.y(), 1.0, 1e-12);
}

TEST(Se3, ExtrinsicErrorOfKnownPerturbation) {
  Isometry3 gt = Isometry3::Identity();
  gt.linear() = rpy_to_rotation(Vec3(-1.5, 0.01, -1.6));
  gt.translation() = Vec3(0.05, -0.07, -0.27);
  Isometry3 delta = Isometry3::Identity();
  delta.linear() = rpy_to_rotation(Vec3(deg2rad(1.0), 0, 0));
  delta.translation() = Vec3(0.02, 0, 0);
  const auto err = extrinsic_error(delta * gt, gt);
  EXPECT_NEAR(err.translation.x(), 0.02, 1e-12);
  EXPECT_NEAR(rad2deg(err.rpy.x()), 1.0, 1e-9);
  EXPECT_NEAR(err.rpy.y(), 0.0, 1e-12);
}
