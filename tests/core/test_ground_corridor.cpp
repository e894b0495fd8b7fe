// Camera ground candidates restricted to the strip the camera's own path drives over.
#include "core/gpinit/ground_corridor.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace galibr;
using namespace galibr::gpinit;

namespace {
// Ground points 1.5 m below a forward-looking camera (x right, y down, z forward), every 0.5 m
// laterally in [-8, 8] and every 2 m ahead in [4, 30].
std::vector<Vec3> ground_grid() {
  std::vector<Vec3> pts;
  for (double x = -8; x <= 8.001; x += 0.5)
    for (double z = 4; z <= 30.001; z += 2) pts.push_back(Vec3(x, 1.5, z));
  return pts;
}
}  // namespace

TEST(GroundCorridor, StraightPathKeepsTheDrivenStripOnly) {
  const auto pts = ground_grid();
  const std::vector<Vec3> path{Vec3(0, 0, 1), Vec3(0, 0, 2), Vec3(0, 0, 3)};  // then extended straight
  GroundCorridorConfig c;
  c.enabled = true;
  c.half_width_m = 2.0;
  const auto in = corridor_points(pts, path, Vec3::UnitZ(), -Vec3::UnitY(), c);
  ASSERT_FALSE(in.empty());
  for (const auto& p : in) EXPECT_LE(std::abs(p.x()), 2.0 + 1e-9) << p.transpose();
  // Every point of the strip is kept, also beyond the known path (the straight extension).
  int strip = 0;
  for (const auto& p : pts) strip += std::abs(p.x()) <= 2.0 + 1e-9 ? 1 : 0;
  EXPECT_EQ(static_cast<int>(in.size()), strip);
}

TEST(GroundCorridor, FollowsACurvedPathNotTheCameraAxis) {
  const auto pts = ground_grid();
  // The camera drives a left-curving arc of radius 20 m (x right: the path bends to -x).
  std::vector<Vec3> path;
  for (double a = 0.05; a <= 1.2; a += 0.05) path.push_back(Vec3(-20 * (1 - std::cos(a)), 0, 20 * std::sin(a)));
  GroundCorridorConfig c;
  c.enabled = true;
  const auto in = corridor_points(pts, path, Vec3::UnitZ(), -Vec3::UnitY(), c);
  ASSERT_FALSE(in.empty());
  for (const auto& p : in) {
    const double r = std::hypot(p.x() + 20, p.z());  // distance to the arc's centre
    EXPECT_LE(std::abs(r - 20), c.half_width_m + 1e-6) << p.transpose();
  }
  bool far_left = false;  // 26 m ahead the arc is ~22 m to the left: points at x = -8 are kept there
  for (const auto& p : in) far_left = far_left || (p.x() < -7 && p.z() > 14);
  EXPECT_TRUE(far_left);
}

TEST(GroundCorridor, DisabledKeepsEverythingAndNoPathKeepsNothing) {
  const auto pts = ground_grid();
  GroundCorridorConfig c;
  c.enabled = false;
  EXPECT_EQ(corridor_points(pts, {}, Vec3::Zero(), -Vec3::UnitY(), c).size(), pts.size());
  c.enabled = true;
  // No later pose and no motion direction: no corridor, so no candidate (never all of them).
  EXPECT_TRUE(corridor_points(pts, {}, Vec3::Zero(), -Vec3::UnitY(), c).empty());
  // No later pose but a motion direction: the straight strip along it.
  const auto in = corridor_points(pts, {}, Vec3::UnitZ(), -Vec3::UnitY(), c);
  ASSERT_FALSE(in.empty());
  for (const auto& p : in) EXPECT_LE(std::abs(p.x()), c.half_width_m + 1e-9);
}
