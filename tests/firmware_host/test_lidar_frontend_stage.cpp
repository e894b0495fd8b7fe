// The daemon's LiDAR front-end stage: scans in, one LidarGroundSample per scan out, exactly what
// Calibrator::add_scan() would keep; no heap allocation per scan after warm-up; a requested reset
// restarts the odometry and tags the samples with the new generation; a full sample channel drops
// the sample (counted) but the odometry still sees the scan.
#include "firmware_host/lidar_frontend_stage.hpp"

#include "tests/alloc_counter.hpp"
#include "tests/core/lidar_test_scene.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace galibr::firmware {
namespace {

struct Walk {  // a quadruped-height sensor walking forward on flat ground
  double height = 0.55, speed = 0.8;
  Isometry3 operator()(double t) const {
    Isometry3 T = Isometry3::Identity();
    T.translation() = Vec3(speed * t, 0, height);
    return T;
  }
};

std::vector<LidarScan> walk_scans(int n) {
  const test::Scene scene = test::make_yard_scene(3);
  test::SpinningLidar lidar;
  lidar.rings = 64;
  lidar.min_elevation_deg = -45;
  lidar.max_elevation_deg = 45;
  std::vector<LidarScan> scans;
  for (int k = 0; k < n; ++k) scans.push_back(test::simulate_scan(scene, lidar, Walk{}, 0.1 * k, k));
  return scans;
}

class StageFixture {
 public:
  explicit StageFixture(std::size_t sample_slots)
      : scans(4, [](ScanSlot& s) { s.scan.points.reserve(200000); }),
        samples(sample_slots, [&](SampleSlot& s) { reserve_sample(pipeline, &s); }),
        stage(scans, samples, gpinit::LidarFrontendConfig{}, pipeline, counters) {}

  // Copies `scan` into a free scan slot (outside any allocation scope: the receive thread's job).
  void push(const LidarScan& scan, std::int64_t host_ns) {
    const std::uint32_t idx = scans.acquire();
    ASSERT_NE(idx, rt::ObjectPool<ScanSlot>::kNone);
    ScanSlot& s = scans[idx];
    s.scan.stamp_ns = scan.stamp_ns;
    s.scan.frame_id = scan.frame_id;
    s.scan.rings = scan.rings;
    s.scan.columns = scan.columns;
    s.scan.points.assign(scan.points.begin(), scan.points.end());
    s.host_ns = host_ns;
    scans.publish(idx);
  }

  CalibratorPipelineConfig pipeline;
  rt::PoolChannel<ScanSlot> scans;
  rt::PoolChannel<SampleSlot> samples;
  FrontendCounters counters;
  LidarFrontendStage stage;
};

TEST(LidarFrontendStage, SamplesMatchTheCalibratorsOwnLidarStageAndNeedNoAllocation) {
  const std::vector<LidarScan> scans = walk_scans(14);
  StageFixture f(4);
  gpinit::LidarFrontend reference;  // what Calibrator::add_scan() runs
  std::int64_t allocations = 0;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    f.push(scans[k], 1000 + static_cast<std::int64_t>(k));
    if (k < 3) {
      ASSERT_TRUE(f.stage.iterate());
    } else {
      test::AllocCountScope scope;
      ASSERT_TRUE(f.stage.iterate());
      allocations += scope.allocations();
    }
    EXPECT_FALSE(f.stage.iterate());  // nothing else waiting
    const LidarGroundSample want = make_lidar_sample(reference, reference.process(scans[k]), f.pipeline);
    std::uint32_t idx;
    ASSERT_TRUE(f.samples.try_receive(&idx));
    const SampleSlot& got = f.samples[idx];
    EXPECT_EQ(got.scan_stamp_ns, scans[k].stamp_ns);
    EXPECT_EQ(got.host_ns, 1000 + static_cast<std::int64_t>(k));
    EXPECT_EQ(got.generation, 0u);
    EXPECT_EQ(got.sample.stamp_ns, want.stamp_ns);
    EXPECT_TRUE(got.sample.T_world_lidar.isApprox(want.T_world_lidar, 1e-12));
    EXPECT_EQ(got.sample.plane_ok, want.plane_ok);
    EXPECT_EQ(got.sample.window_fill, want.window_fill);
    ASSERT_EQ(got.sample.ground.size(), want.ground.size());
    ASSERT_EQ(got.sample.non_ground.size(), want.non_ground.size());
    for (std::size_t i = 0; i < want.ground.size(); ++i) EXPECT_EQ(got.sample.ground[i], want.ground[i]);
    EXPECT_LE(got.sample.ground.size(), static_cast<std::size_t>(f.pipeline.lidar_ground_points));
    EXPECT_GT(got.sample.ground.size(), 100u);
    f.samples.release(idx);
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(f.counters.scans.get(), scans.size());
  // The walk: 0.8 m/s for 1.3 s, the sample poses follow it.
  std::uint32_t idx;
  EXPECT_FALSE(f.samples.try_receive(&idx));
  EXPECT_NEAR(reference.last().odometry.T_world_lidar.translation().x(), 0.8 * 0.1 * 13, 0.05);
}

TEST(LidarFrontendStage, ResetRestartsTheOdometryUnderANewGeneration) {
  const std::vector<LidarScan> scans = walk_scans(12);
  StageFixture f(4);
  std::uint32_t idx;
  double x_before = 0;
  for (int k = 0; k < 8; ++k) {
    f.push(scans[k], k);
    ASSERT_TRUE(f.stage.iterate());
    ASSERT_TRUE(f.samples.try_receive(&idx));
    x_before = f.samples[idx].sample.T_world_lidar.translation().x();
    f.samples.release(idx);
  }
  EXPECT_GT(x_before, 0.4);
  f.stage.request_reset(1);
  f.push(scans[8], 8);
  ASSERT_TRUE(f.stage.iterate());
  ASSERT_TRUE(f.samples.try_receive(&idx));
  EXPECT_EQ(f.samples[idx].generation, 1u);
  EXPECT_LT(f.samples[idx].sample.T_world_lidar.translation().norm(), 1e-9);  // a new world frame
  f.samples.release(idx);
  EXPECT_EQ(f.counters.resets.get(), 1u);
  EXPECT_EQ(f.stage.generation(), 1u);
}

TEST(LidarFrontendStage, FullSampleChannelDropsTheSampleNotTheScan) {
  const std::vector<LidarScan> scans = walk_scans(8);
  StageFixture f(2);  // two sample slots, nobody consumes
  for (int k = 0; k < 8; ++k) {
    f.push(scans[k], k);
    ASSERT_TRUE(f.stage.iterate());
  }
  EXPECT_EQ(f.counters.scans.get(), 8u);
  EXPECT_EQ(f.samples.dropped(), f.counters.dropped.get());
  EXPECT_EQ(f.counters.dropped.get(), 6u);
  std::uint32_t idx;
  for (int k = 0; k < 2; ++k) {  // the oldest survive, in order
    ASSERT_TRUE(f.samples.try_receive(&idx));
    EXPECT_EQ(f.samples[idx].scan_stamp_ns, scans[static_cast<std::size_t>(k)].stamp_ns);
    f.samples.release(idx);
  }
  EXPECT_FALSE(f.samples.try_receive(&idx));
  // The odometry kept running through the drops: scan 8 is placed 0.8 m/s * 0.7 s ahead.
  f.push(walk_scans(9).back(), 8);
  ASSERT_TRUE(f.stage.iterate());
  ASSERT_TRUE(f.samples.try_receive(&idx));
  EXPECT_NEAR(f.samples[idx].sample.T_world_lidar.translation().x(), 0.8 * 0.8, 0.05);
}

}  // namespace
}  // namespace galibr::firmware
