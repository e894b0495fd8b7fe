// The LiDAR ground where the camera sees it (core/gpinit/local_ground.*): GP-init's ground rows
// compare the camera's ground points with the LiDAR surface under them.
#include "core/gpinit/local_ground.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace galibr;
using namespace galibr::gpinit;

namespace {

// A road (flat, 1.7 m below the LiDAR) for y < 1 m and a verge falling off at 30 % beyond it (a ditch),
// LiDAR frame. Planar over 1 m everywhere except at the crease, not planar over the whole patch.
double creased_height(double y) { return y < 1.0 ? -1.7 : -1.7 - 0.3 * (y - 1.0); }

GpKeyframe creased_ground_keyframe() {
  GpKeyframe kf;
  kf.lidar_plane_ok = true;
  kf.n_l = Vec3::UnitZ();
  kf.d_l = 1.7;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.005);
  for (double x = 4; x < 20; x += 0.25)
    for (double y = -6; y < 6; y += 0.25) kf.lidar_ground.emplace_back(x, y, creased_height(y) + noise(rng));
  return kf;
}

// Camera ground points on that surface: a few on the road, most on the verge (as on a rural road
// whose camera features lie on the grass beyond the asphalt).
std::vector<Vec3> camera_points_road_and_verge() {
  std::vector<Vec3> pts;
  for (double x = 9; x <= 12; x += 1.0) {
    for (const double y : {-2.5, -0.5}) pts.emplace_back(x, y, creased_height(y));
    for (double y = 2.0; y <= 3.0; y += 0.25) pts.emplace_back(x, y, creased_height(y));
  }
  return pts;
}

}  // namespace

TEST(GpinitLocalGround, PointwiseRowsMatchTheSurfaceWhereOnePlaneThroughThePatchDoesNot) {
  GpKeyframe kf = creased_ground_keyframe();
  const std::vector<Vec3> cam = camera_points_road_and_verge();
  // Premise: one plane through the LiDAR ground within 1 m of the camera points misses them.
  GroundIndex index;
  Vec3 n;
  double d = 0;
  ASSERT_TRUE(local_plane(kf, index, cam, 1.0, 10, &n, &d));
  double union_resid = 0;
  for (const auto& p : cam) union_resid += n.dot(p) + d;
  union_resid /= static_cast<double>(cam.size());
  EXPECT_GT(std::abs(union_resid), 0.004) << union_resid;  // 5 mm here
  // Each camera point against the LiDAR plane at that point: the row's residual is the points'
  // mean height above the surface, zero here (up to the LiDAR noise).
  Vec3 nm;
  double nq = 0, dm = 0;
  ASSERT_TRUE(pointwise_ground(kf, index, cam, cam, 1.0, 10, &nm, &nq, &dm));
  EXPECT_LT(std::abs(nq + dm), 0.0015) << nq + dm;
  // Camera points 5 cm above the surface show as +5 cm.
  std::vector<Vec3> raised = cam;
  for (auto& p : raised) p.z() += 0.05;
  ASSERT_TRUE(pointwise_ground(kf, index, raised, raised, 1.0, 10, &nm, &nq, &dm));
  EXPECT_NEAR(nq + dm, 0.05 * nm.z(), 0.003);
}

TEST(GpinitLocalGround, PointwiseRowsNeedLidarGroundAroundThePoints) {
  GpKeyframe kf = creased_ground_keyframe();
  // Points 10 m beyond the LiDAR ground: no local plane, no row.
  std::vector<Vec3> far;
  for (int i = 0; i < 10; ++i) far.emplace_back(35 + i, 0, -1.7);
  GroundIndex index;
  Vec3 nm;
  double nq = 0, dm = 0;
  EXPECT_FALSE(pointwise_ground(kf, index, far, far, 1.0, 10, &nm, &nq, &dm));
  // One scan line only (all neighbours on y = 0): no plane is fixed, no row.
  GpKeyframe line;
  line.n_l = Vec3::UnitZ();
  for (double x = 4; x < 20; x += 0.05) line.lidar_ground.emplace_back(x, 0, -1.7);
  std::vector<Vec3> on_line;
  for (int i = 0; i < 10; ++i) on_line.emplace_back(8 + i, 0, -1.7);
  GroundIndex line_index;
  EXPECT_FALSE(pointwise_ground(line, line_index, on_line, on_line, 1.0, 10, &nm, &nq, &dm));
}
