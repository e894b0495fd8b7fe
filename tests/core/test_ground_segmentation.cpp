// TRAVEL ground segmentation, object clusters and the RANSAC ground plane on synthetic scenes.
#include "core/geometry/se3.hpp"
#include "core/lidar/ground_plane.hpp"
#include "core/lidar/object_clusters.hpp"
#include "core/lidar/travel_ground.hpp"
#include "tests/core/lidar_test_scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <random>
#include <map>
#include <set>

namespace galibr {
namespace {

using geometry::deg2rad;
using lidar::PointLabel;

struct Cloud {
  std::vector<Eigen::Vector3f> pts;
  std::vector<bool> truth_ground;
  std::vector<int> kind, which;
};

Cloud cast(const test::Scene& scene, const test::SpinningLidar& lidar, const Isometry3& pose,
           const std::set<int>& ground_planes, unsigned seed = 1) {
  std::mt19937 rng(seed);
  Cloud c;
  const LidarScan scan = test::simulate_scan(scene, lidar, [&](double) { return pose; }, 0.0, 0, &rng, &c.kind, &c.which);
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    c.pts.emplace_back(scan.points[i].x, scan.points[i].y, scan.points[i].z);
    c.truth_ground.push_back(c.kind[i] == 0 && ground_planes.count(c.which[i]) > 0);
  }
  return c;
}

// Flat ground for x < 8, a 12 deg ramp beyond, boxes on both; walls far away.
test::Scene slope_and_boxes() {
  test::Scene sc;
  const double a = deg2rad(12.0);
  sc.planes.push_back({Vec3::UnitZ(), 0.0, -Vec3::UnitX(), -8.0});                           // flat, x <= 8
  sc.planes.push_back({Vec3(-std::sin(a), 0, std::cos(a)), -std::sin(a) * 8.0, Vec3::UnitX(), 8.0});  // ramp
  sc.boxes.push_back({Vec3(3, 3, 0), Vec3(4.5, 5, 1.2)});
  sc.boxes.push_back({Vec3(-6, -4, 0), Vec3(-4, -2, 2.0)});
  sc.boxes.push_back({Vec3(2, -7, 0), Vec3(5, -5.5, 0.8)});
  sc.boxes.push_back({Vec3(-3, 6, 0), Vec3(-1, 8, 1.5)});
  sc.cylinders.push_back({-8, 2, 0.3, 0, 4});
  sc.cylinders.push_back({6, -2.5, 0.25, 0, 4});
  sc.planes.push_back({-Vec3::UnitX(), 40.0});
  sc.planes.push_back({Vec3::UnitY(), 40.0});
  sc.planes.push_back({-Vec3::UnitY(), 40.0});
  return sc;
}

TEST(TravelGround, SlopeAndBoxesPrecisionRecall) {
  const test::Scene sc = slope_and_boxes();
  test::SpinningLidar lidar;
  lidar.rings = 64;
  lidar.range_noise = 0.01;
  Isometry3 pose = Isometry3::Identity();
  pose.translation() = Vec3(0, 0, 1.5);
  const Cloud c = cast(sc, lidar, pose, {0, 1});
  lidar::TravelGroundSegmenter seg;
  const auto& st = seg.segment(c.pts.data(), c.pts.size());
  ASSERT_TRUE(st.has_seed);
  int tp = 0, fp = 0, fn = 0, ramp_tp = 0, ramp_n = 0;
  const double rmax = seg.config().max_range - seg.config().resolution;  // inside the field
  for (std::size_t i = 0; i < c.pts.size(); ++i) {
    if (c.pts[i].head<2>().norm() > rmax) continue;
    const bool g = seg.labels()[i] == PointLabel::kGround;
    if (c.truth_ground[i]) {
      g ? ++tp : ++fn;
      if (c.which[i] == 1) {
        ++ramp_n;
        ramp_tp += g;
      }
    } else if (g) {
      ++fp;
    }
  }
  const double precision = tp / double(tp + fp), recall = tp / double(tp + fn);
  EXPECT_GT(precision, 0.97) << "tp " << tp << " fp " << fp;
  EXPECT_GT(recall, 0.85) << "tp " << tp << " fn " << fn;
  ASSERT_GT(ramp_n, 100);
  EXPECT_GT(ramp_tp / double(ramp_n), 0.55) << "the 12 deg ramp is (mostly) traversable ground";
  // Box and trunk points more than 0.2 m above the ground are (almost) never labelled ground.
  int high = 0, high_ground = 0;
  for (std::size_t i = 0; i < c.pts.size(); ++i) {
    if (c.kind[i] != 0 && c.pts[i].z() + 1.5 > 0.2 && c.pts[i].x() < 8) {
      ++high;
      high_ground += seg.labels()[i] == PointLabel::kGround;
    }
  }
  ASSERT_GT(high, 1000);
  EXPECT_LT(high_ground, high / 100) << high_ground << " of " << high;
}

TEST(TravelGround, StepIsSplitByTheConvexityTest) {
  // A 0.6 m high platform (roof-like) next to the road must not join the road.
  test::Scene sc;
  sc.planes.push_back({Vec3::UnitZ(), 0.0});
  sc.boxes.push_back({Vec3(4, -10, 0), Vec3(14, 10, 0.6)});
  test::SpinningLidar lidar;
  lidar.rings = 64;
  Isometry3 pose = Isometry3::Identity();
  pose.translation() = Vec3(0, 0, 1.2);
  const Cloud c = cast(sc, lidar, pose, {0});
  lidar::TravelGroundSegmenter seg;
  seg.segment(c.pts.data(), c.pts.size());
  int top = 0, top_ground = 0;
  for (std::size_t i = 0; i < c.pts.size(); ++i)
    if (c.kind[i] == 1 && c.pts[i].z() + 1.2 > 0.55) {
      ++top;
      top_ground += seg.labels()[i] == PointLabel::kGround;
    }
  ASSERT_GT(top, 200);
  EXPECT_LT(top_ground, top / 20) << top_ground << " of " << top;
}

TEST(TravelGround, TiltedMountWithLevelling) {
  // A 25 deg pitched-down sensor: beyond th_normal in its own frame; levelled by a known normal it works.
  test::Scene sc;
  sc.planes.push_back({Vec3::UnitZ(), 0.0});
  test::SpinningLidar lidar;
  lidar.rings = 64;
  lidar.min_elevation_deg = -30;
  lidar.max_elevation_deg = 30;
  Isometry3 pose = Isometry3::Identity();
  pose.linear() = geometry::rpy_to_rotation(Vec3(0, deg2rad(25.0), 0));
  pose.translation() = Vec3(0, 0, 1.0);
  const Cloud c = cast(sc, lidar, pose, {0});
  lidar::TravelGroundSegmenter seg;
  const Vec3 n_lidar = pose.linear().transpose() * Vec3::UnitZ();
  const Mat3 R_level = Eigen::Quaterniond::FromTwoVectors(n_lidar, Vec3::UnitZ()).toRotationMatrix();
  const auto& st = seg.segment(c.pts.data(), c.pts.size(), R_level);
  EXPECT_GT(st.ground_points, static_cast<int>(c.pts.size() * 0.8));
}

TEST(GroundPlane, RansacRecoversHeightRollPitch) {
  test::Scene sc = slope_and_boxes();
  test::SpinningLidar lidar;
  lidar.rings = 64;
  lidar.range_noise = 0.02;
  const double roll = deg2rad(2.5), pitch = deg2rad(-4.0), height = 1.6;
  Isometry3 pose = Isometry3::Identity();
  pose.linear() = geometry::rpy_to_rotation(Vec3(roll, pitch, deg2rad(30.0)));
  pose.translation() = Vec3(-2, 0, height);
  const Cloud c = cast(sc, lidar, pose, {0, 1}, 4);
  lidar::TravelGroundSegmenter seg;
  const Vec3 n_guess = pose.linear().transpose() * Vec3::UnitZ();
  seg.segment(c.pts.data(), c.pts.size(), Eigen::Quaterniond::FromTwoVectors(n_guess, Vec3::UnitZ()).toRotationMatrix());
  lidar::GroundPlaneConfig pc;
  pc.max_radius = 8.0;  // the flat part only (the ramp starts 10 m ahead)
  lidar::GroundPlaneEstimator est(pc);
  const auto& gp = est.fit(c.pts.data(), seg.labels().data(), c.pts.size());
  ASSERT_TRUE(gp.valid);
  EXPECT_NEAR(gp.d, height, 0.01);
  EXPECT_NEAR(lidar::plane_roll(gp.normal), roll, deg2rad(0.2));
  EXPECT_NEAR(lidar::plane_pitch(gp.normal), pitch, deg2rad(0.2));
  EXPECT_LT(gp.rms, 0.03);
}

TEST(GroundPlane, NoGroundPointsGivesNoPlane) {
  std::vector<Eigen::Vector3f> pts(1000, Eigen::Vector3f(1, 2, 3));
  std::vector<PointLabel> labels(1000, PointLabel::kNonGround);
  lidar::GroundPlaneEstimator est;
  EXPECT_FALSE(est.fit(pts.data(), labels.data(), pts.size()).valid);
}

TEST(ObjectClusters, BoxesBecomeSeparateClusters) {
  const test::Scene sc = slope_and_boxes();
  test::SpinningLidar lidar;
  lidar.rings = 64;
  Isometry3 pose = Isometry3::Identity();
  pose.translation() = Vec3(0, 0, 1.5);
  const Cloud c = cast(sc, lidar, pose, {0, 1});
  lidar::TravelGroundSegmenter seg;
  seg.segment(c.pts.data(), c.pts.size());
  lidar::ObjectClusterer cl;
  cl.run(c.pts.data(), seg.labels().data(), c.pts.size());
  // Each of the 4 boxes and 2 trunks has exactly one dominant cluster, and no cluster mixes two objects.
  std::map<int, std::map<int, int>> votes;  // cluster -> object -> points
  for (std::size_t i = 0; i < c.pts.size(); ++i) {
    const int k = cl.point_cluster()[i];
    if (k < 0 || c.kind[i] == 0) continue;
    votes[k][c.kind[i] * 100 + c.which[i]]++;
  }
  std::set<int> objects;
  for (const auto& [k, objs] : votes) {
    int best = 0, total = 0, obj = -1;
    for (const auto& [o, n] : objs) {
      total += n;
      if (n > best) { best = n; obj = o; }
    }
    EXPECT_GT(best, 0.95 * total) << "cluster " << k << " mixes objects";
    if (obj / 100 == 1 || obj / 100 == 2) objects.insert(obj);
  }
  EXPECT_EQ(objects.size(), 6u);
  // Bounding boxes contain their points.
  for (const auto& c2 : cl.clusters()) {
    ASSERT_GE(c2.count, 10u);
    for (std::uint32_t j = 0; j < c2.count; ++j) {
      const auto& p = c.pts[cl.cluster_points()[c2.first + j]];
      EXPECT_TRUE((p.array() >= c2.min.array()).all() && (p.array() <= c2.max.array()).all());
    }
  }
}

// The clusters are the connected components of touching occupied voxels (26-neighbourhood),
// whatever the point order: checked against a brute-force flood fill over every voxel pair, on
// random blobs and strands (which touch across edges and corners as well as faces).
TEST(ObjectClusters, ComponentsMatchABruteForceFloodFill) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<Eigen::Vector3f> pts;
  for (int b = 0; b < 40; ++b) {
    const Eigen::Vector3f c(8.f * u(rng), 8.f * u(rng), 1.5f * u(rng));
    const int m = 20 + static_cast<int>(40 * (u(rng) + 1));
    for (int i = 0; i < m; ++i) pts.push_back(c + Eigen::Vector3f(0.5f * u(rng), 0.5f * u(rng), 0.5f * u(rng)));
  }
  for (int s = 0; s < 6; ++s) {  // diagonal strands: voxels touching only at edges / corners
    const Eigen::Vector3f a(8.f * u(rng), 8.f * u(rng), 0.f);
    for (int i = 0; i < 30; ++i) pts.push_back(a + Eigen::Vector3f(0.31f * i, 0.31f * i, 0.29f * (i % 5)));
  }
  std::shuffle(pts.begin(), pts.end(), rng);
  const std::vector<PointLabel> labels(pts.size(), PointLabel::kNonGround);
  lidar::ClusterConfig cfg;
  cfg.min_points = 1;
  lidar::ObjectClusterer cl(cfg);
  cl.run(pts.data(), labels.data(), pts.size());

  // Reference: voxels, then flood fill over all voxel pairs that differ by at most 1 on every axis.
  const auto key = [&](const Eigen::Vector3f& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / cfg.voxel_size)),
                           static_cast<int>(std::floor(p.y() / cfg.voxel_size)),
                           static_cast<int>(std::floor(p.z() / cfg.voxel_size)));
  };
  std::map<std::tuple<int, int, int>, int> voxel;
  std::vector<Eigen::Vector3i> keys;
  std::vector<int> point_voxel;
  for (const auto& p : pts) {
    const Eigen::Vector3i k = key(p);
    const auto [it, fresh] = voxel.emplace(std::make_tuple(k.x(), k.y(), k.z()), static_cast<int>(keys.size()));
    if (fresh) keys.push_back(k);
    point_voxel.push_back(it->second);
  }
  std::vector<int> comp(keys.size(), -1);
  int ncomp = 0;
  for (std::size_t s0 = 0; s0 < keys.size(); ++s0) {
    if (comp[s0] >= 0) continue;
    std::vector<std::size_t> stack{s0};
    comp[s0] = ncomp;
    while (!stack.empty()) {
      const std::size_t a = stack.back();
      stack.pop_back();
      for (std::size_t b = 0; b < keys.size(); ++b)
        if (comp[b] < 0 && (keys[a] - keys[b]).cwiseAbs().maxCoeff() <= 1) {
          comp[b] = ncomp;
          stack.push_back(b);
        }
    }
    ++ncomp;
  }
  ASSERT_GT(ncomp, 10);
  EXPECT_EQ(static_cast<int>(cl.clusters().size()), ncomp);
  // Same partition: points share a cluster exactly when they share a reference component.
  std::map<int, int> ref_of_cluster, cluster_of_ref;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int k = cl.point_cluster()[i], r = comp[static_cast<std::size_t>(point_voxel[i])];
    ASSERT_GE(k, 0);
    EXPECT_EQ(ref_of_cluster.emplace(k, r).first->second, r) << "cluster " << k << " spans two components";
    EXPECT_EQ(cluster_of_ref.emplace(r, k).first->second, k) << "component " << r << " split";
  }
}

}  // namespace
}  // namespace galibr
