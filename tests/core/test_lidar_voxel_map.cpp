// Fixed-capacity voxel map: capacity never exceeded, LRU eviction order, nearest-neighbour queries.
#include "core/lidar/floor_int.hpp"
#include "core/lidar/voxel_downsample.hpp"
#include "core/lidar/voxel_map.hpp"
#include "tests/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <tuple>
#include <vector>

namespace galibr {
namespace {

using lidar::VoxelMap;
using P = Eigen::Vector3f;

TEST(FloorToInt, SameAsStdFloorOnIntegersNeighboursAndRandomValues) {
  // The voxel keys of the map, the downsampler, TRAVEL and the clusters rely on it being std::floor.
  std::vector<float> values = {0.0f, -0.0f, 0.5f, -0.5f, 1.0f, -1.0f, 0.999999f, -0.999999f, 1e-30f, -1e-30f,
                               8388607.5f, -8388607.5f, 16777216.0f, -16777216.0f, 1e9f, -1e9f};
  for (int k = -300; k <= 300; ++k) {
    const float f = static_cast<float>(k);
    values.push_back(f);
    values.push_back(std::nextafter(f, -1e30f));
    values.push_back(std::nextafter(f, 1e30f));
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-2000.0f, 2000.0f);
  for (int i = 0; i < 100000; ++i) values.push_back(u(rng));
  for (float f : values)
    ASSERT_EQ(lidar::floor_to_int(f), static_cast<std::int32_t>(std::floor(f))) << "f = " << f;
}

TEST(VoxelMap, NeverExceedsCapacityAndEvictsLeastRecentlyUsed) {
  VoxelMap map({1.0, 4, 100});
  // Fill 100 voxels along x, then touch voxel 0 so that voxel 1 becomes the oldest.
  for (int i = 0; i < 100; ++i) map.insert(P(i + 0.5f, 0.5f, 0.5f));
  EXPECT_EQ(map.size(), 100u);
  map.insert(P(0.7f, 0.7f, 0.5f));
  int x, y, z;
  ASSERT_TRUE(map.oldest_key(&x, &y, &z));
  EXPECT_EQ(x, 1);
  // 50 new voxels evict exactly the 50 least recently used: 1..50 (0 was touched).
  for (int i = 0; i < 50; ++i) {
    map.insert(P(i + 0.5f, 10.5f, 0.5f));
    EXPECT_LE(map.size(), map.capacity());
  }
  EXPECT_EQ(map.size(), 100u);
  EXPECT_EQ(map.evictions(), 50u);
  EXPECT_TRUE(map.contains_voxel(0, 0, 0));
  for (int i = 1; i <= 50; ++i) EXPECT_FALSE(map.contains_voxel(i, 0, 0)) << i;
  for (int i = 51; i < 100; ++i) EXPECT_TRUE(map.contains_voxel(i, 0, 0)) << i;
  for (int i = 0; i < 50; ++i) EXPECT_TRUE(map.contains_voxel(i, 10, 0)) << i;
}

TEST(VoxelMap, RandomChurnKeepsTheHashConsistentWithoutAllocating) {
  VoxelMap map({0.5, 8, 2000});
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-40, 40);
  for (int i = 0; i < 3000; ++i) map.insert(P(u(rng), u(rng), u(rng) * 0.1f));  // warm up
  test::AllocCountScope scope;
  for (int i = 0; i < 50000; ++i) {
    const P p(u(rng), u(rng), u(rng) * 0.1f);
    map.insert(p);
    ASSERT_LE(map.size(), map.capacity());
    // The voxel just touched is the most recent, so it holds a point near p.
    P nb[1];
    float d2[1];
    ASSERT_EQ(map.nearest(p, 1, 1.0f, nb, d2), 1);
  }
  EXPECT_EQ(scope.allocations(), 0);
  EXPECT_GT(map.evictions(), 10000u);
}

TEST(VoxelMap, NearestReturnsSortedNeighboursWithinRadius) {
  VoxelMap map({1.0, 20, 1000});
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(0, 4);
  std::vector<P> pts;
  for (int i = 0; i < 400; ++i) {
    const P p(u(rng), u(rng), u(rng));
    if (map.insert(p)) pts.push_back(p);
  }
  const P q(2.1f, 1.9f, 2.05f);
  P nb[5];
  float d2[5];
  const int k = map.nearest(q, 5, 0.25f, nb, d2);
  ASSERT_GT(k, 0);
  for (int i = 1; i < k; ++i) EXPECT_LE(d2[i - 1], d2[i]);
  // Brute force: every stored point within voxel/2 of q that is closer than the k-th is returned.
  int closer = 0;
  for (const auto& p : pts)
    if ((p - q).squaredNorm() < d2[k - 1]) ++closer;
  EXPECT_LE(closer, k - 1);
}

TEST(VoxelDownsample, OnePointPerVoxel) {
  std::vector<P> pts;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0, 10);
  for (int i = 0; i < 20000; ++i) pts.emplace_back(u(rng), u(rng), u(rng) * 0.2f);
  lidar::VoxelDownsampler ds(1 << 14);
  std::vector<std::uint32_t> out;
  out.reserve(pts.size());
  ds.run(pts.data(), pts.size(), 1.0, out);
  // 10 x 10 x 2 voxels.
  EXPECT_EQ(out.size(), 200u);
  std::set<std::tuple<int, int, int>> keys;
  for (auto i : out) keys.insert({int(std::floor(pts[i].x())), int(std::floor(pts[i].y())), int(std::floor(pts[i].z()))});
  EXPECT_EQ(keys.size(), out.size());
}

// The active hash prefix starts at 4096 slots and grows (restarting the pass) while a call fills it;
// every size must give the first point of each voxel, in index order, as a plain reference does, and
// the voxel cap must still hold once the whole table is in use.
TEST(VoxelDownsample, GrowingTableKeepsFirstPointPerVoxelAndCap) {
  std::vector<P> pts;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 40);
  for (int i = 0; i < 60000; ++i) pts.emplace_back(u(rng), u(rng), u(rng) * 0.1f);
  const auto reference = [&](double voxel) {
    std::set<std::tuple<int, int, int>> seen;
    std::vector<std::uint32_t> keep;
    for (std::uint32_t i = 0; i < pts.size(); ++i) {
      const auto k = std::make_tuple(int(std::floor(pts[i].x() / voxel)), int(std::floor(pts[i].y() / voxel)),
                                     int(std::floor(pts[i].z() / voxel)));
      if (seen.insert(k).second) keep.push_back(i);
    }
    return keep;
  };
  lidar::VoxelDownsampler ds(1 << 15);
  std::vector<std::uint32_t> out;
  out.reserve(pts.size());
  for (double voxel : {4.0, 1.0, 4.0, 0.25}) {  // few voxels, many (growth), few again, more than the cap
    ds.run(pts.data(), pts.size(), voxel, out);
    std::vector<std::uint32_t> ref = reference(voxel);
    if (ref.size() > ds.max_voxels()) {
      EXPECT_EQ(out.size(), ds.max_voxels()) << voxel;
      EXPECT_GT(ds.dropped_last(), 0u) << voxel;  // the voxels beyond the cap are counted
      ref.resize(ds.max_voxels());
    }
    EXPECT_EQ(out, ref) << "voxel " << voxel;
  }
}

}  // namespace
}  // namespace galibr
