// Loss accounting from frame ids / measurement ids, and the LiDAR-host clock offset estimate.
#include "drivers/ouster/udp_clock_offset.hpp"
#include "drivers/ouster/udp_loss_tracker.hpp"
#include "tests/drivers/test_udp_support.hpp"

#include <gtest/gtest.h>

namespace ou = galibr::drivers::ouster;

TEST(UdpLossTracker, CountsGapsWrapsFrameIdsAndIgnoresDuplicates) {
  const ou::SensorInfo info = galibr::test::udp_test_info(16, 512);  // 32 packets per frame
  ou::UdpLossTracker t(info);
  ASSERT_EQ(t.packets_per_frame(), 32);
  EXPECT_EQ(t.observe(65535, 16 * 30), 0u);  // start mid-frame: nothing before counts
  EXPECT_EQ(t.observe(65535, 16 * 31), 0u);
  EXPECT_EQ(t.observe(0, 16 * 2), 2u);       // wrap; packets 0 and 1 of frame 0 missing
  EXPECT_EQ(t.observe(0, 16 * 2), 0u);       // duplicate
  EXPECT_EQ(t.observe(65535, 16 * 31), 0u);  // late packet of the old frame
  EXPECT_EQ(t.out_of_order(), 2u);
  EXPECT_EQ(t.observe(2, 0), 29u + 32u);     // rest of frame 0 + all of frame 1
  EXPECT_EQ(t.observe(2, 5), 0u);            // not a packet start
  EXPECT_EQ(t.unexpected(), 1u);
  EXPECT_EQ(t.lost(), 2u + 61u);
  EXPECT_EQ(t.observe(1000, 0), 0u);         // sensor restart: resync, not 31 000 losses
  EXPECT_EQ(t.resyncs(), 1u);
}

TEST(UdpLossTracker, FollowsAWindowedSensor) {
  ou::SensorInfo info = galibr::test::udp_test_info(16, 512);
  info.column_window = {480, 47};  // wraps: packets 480, 496, 0, 16, 32
  ou::UdpLossTracker t(info);
  ASSERT_EQ(t.packets_per_frame(), 5);
  EXPECT_EQ(t.observe(1, 480), 0u);
  EXPECT_EQ(t.observe(1, 496), 0u);
  EXPECT_EQ(t.observe(1, 0), 0u);   // wrapping inside the same frame is not a loss
  EXPECT_EQ(t.observe(1, 32), 1u);
  EXPECT_EQ(t.observe(2, 496), 1u); // frame 2 starts at 480, which is missing
  EXPECT_EQ(t.lost(), 2u);
}

TEST(UdpClockOffset, TakesTheLowerEnvelopeOfHostMinusSensor) {
  ou::UdpClockOffset c(1'000'000'000, 4);
  EXPECT_FALSE(c.valid());
  const std::int64_t true_offset = 123'456'789;
  // Delays of 50..950 µs, with one packet per window arriving with only 20 µs delay.
  for (int i = 0; i < 400; ++i) {
    const std::int64_t sensor = 5'000'000'000LL + i * 10'000'000LL;
    const std::int64_t delay = (i % 10 == 3) ? 20'000 : 50'000 + (i * 7919 % 900) * 1000;
    c.observe(sensor, sensor + true_offset + delay);
  }
  ASSERT_TRUE(c.valid());
  EXPECT_EQ(c.offset_ns(), true_offset + 20'000);
  EXPECT_EQ(c.host_to_lidar(10'000'000'000LL + true_offset + 20'000), 10'000'000'000LL);
  // Old minima age out: a later, larger offset (clock step) is followed within `windows`.
  for (int i = 0; i < 600; ++i) {
    const std::int64_t sensor = 9'000'000'000LL + i * 10'000'000LL;
    c.observe(sensor, sensor + true_offset + 5'000'000);
  }
  EXPECT_EQ(c.offset_ns(), true_offset + 5'000'000);
}
