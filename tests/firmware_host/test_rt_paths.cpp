// The real-time paths of the daemon allocate nothing after start-up: the CAN reporter's cycle and
// a sensor stage's iteration (counted with tests/alloc_counter.hpp on the thread that runs them),
// and pool exhaustion drops the newest item and counts it.
#include "drivers/can/can_layout.hpp"
#include "drivers/can/galibr_messages.hpp"
#include "drivers/can/udp_can_bus.hpp"
#include "firmware_host/can_reporter.hpp"
#include "firmware_host/health_monitor.hpp"
#include "firmware_host/sensor_stages.hpp"

#include "tests/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace galibr::firmware {
namespace {

using namespace drivers::can;

// Records frames in a preallocated vector; can inject received frames.
class MemoryBus : public CanBus {
 public:
  MemoryBus() { sent.reserve(100000); }
  const std::string& describe() const override { return name_; }
  bool send(const CanFrame& f) override {
    if (sent.size() == sent.capacity()) return false;
    sent.push_back(f);
    ++stats_.tx_frames;
    return true;
  }
  int receive(CanFrame* out, int max) override {
    int n = 0;
    while (n < max && next_rx < rx.size()) out[n++] = rx[next_rx++];
    return n;
  }
  CanBusStats stats() const override { return stats_; }
  std::vector<CanFrame> sent;
  std::vector<CanFrame> rx;
  std::size_t next_rx = 0;

 private:
  std::string name_ = "memory";
  CanBusStats stats_;
};

TEST(CanReporter, CyclesSendEveryMessageWithIncrementingCountersAndNoAllocation) {
  MemoryBus bus;
  rt::Mailbox<StatusSnapshot> mailbox;
  rt::SpscRing<Command> commands(16);
  CanReporterCounters counters;
  CanReporter reporter(bus, mailbox, commands, counters);
  StatusSnapshot snap{};
  snap.status.state = WireState::kCollecting;
  mailbox.write(snap);
  reporter.tick(0);  // warm-up
  std::int64_t allocations = -1;
  std::thread can_thread([&] {  // a thread of its own, like the daemon's CAN thread
    test::AllocCountScope scope;
    for (int i = 1; i <= 1000; ++i) reporter.tick(static_cast<std::int64_t>(i) * 100'000'000);
    allocations = scope.allocations();
  });
  can_thread.join();
  EXPECT_EQ(allocations, 0);
  ASSERT_EQ(bus.sent.size(), 6u * 1001u);
  for (std::size_t i = 0; i < bus.sent.size(); ++i) {
    const CanFrame& f = bus.sent[i];
    EXPECT_EQ(check(f), CheckResult::kOk);
    EXPECT_EQ(f.id(), kStatusId + (i % 6));
    EXPECT_EQ(alive_counter(f), (i / 6) % 16);
  }
  StatusSignals s;
  ASSERT_TRUE(decode_status(bus.sent[6 * 1000], &s));
  EXPECT_EQ(s.state, WireState::kCollecting);
}

TEST(CanReporter, AcceptsValidNewCommandsOnly) {
  MemoryBus bus;
  rt::Mailbox<StatusSnapshot> mailbox;
  rt::SpscRing<Command> commands(16);
  CanReporterCounters counters;
  CanReporter reporter(bus, mailbox, commands, counters);
  CanFrame corrupt = encode_command(Command::kClear, 2);
  corrupt.data[3] ^= 0x10;
  CanFrame other;
  other.can_id = 0x123;
  other.len = 8;
  bus.rx = {encode_command(Command::kFreeze, 1), encode_command(Command::kFreeze, 1) /* repeat */, corrupt, other,
            encode_command(Command::kStart, 2)};
  reporter.tick(0);
  Command c;
  ASSERT_TRUE(commands.try_pop(&c));
  EXPECT_EQ(c, Command::kFreeze);
  ASSERT_TRUE(commands.try_pop(&c));
  EXPECT_EQ(c, Command::kStart);
  EXPECT_FALSE(commands.try_pop(&c));
  EXPECT_EQ(counters.commands_accepted.get(), 2u);
  EXPECT_EQ(counters.commands_rejected.get(), 2u);  // repeat + corrupt; foreign id ignored
}

class FakeLidar : public LidarSource {
 public:
  std::string describe() const override { return "fake"; }
  void open() override {}
  PollResult poll(std::int64_t, LidarScan* scan, std::int64_t* host_ns) override {
    scan->points.clear();
    for (int i = 0; i < 1000; ++i) scan->points.push_back(LidarPoint{});
    scan->stamp_ns = ++n_ * 100'000'000;
    *host_ns = scan->stamp_ns + 5'000'000;
    ++counters_.items;
    return PollResult::kData;
  }
  void close() override {}
  SourceCounters counters() const override { return counters_; }

 private:
  std::int64_t n_ = 0;
  SourceCounters counters_;
};

TEST(SensorStage, HandsSlotsOverAndDropsNewestWhenPoolIsExhausted) {
  rt::PoolChannel<ScanSlot> channel(4, [](ScanSlot& s) { s.scan.points.reserve(2000); });
  StageCounters counters;
  FakeLidar lidar;
  LidarStage stage(lidar, channel, counters);
  stage.iterate(0);  // warm-up
  std::int64_t allocations = -1;
  std::thread lidar_thread([&] {
    test::AllocCountScope scope;
    for (int i = 0; i < 10; ++i) stage.iterate(0);  // nobody consumes: pool runs dry
    allocations = scope.allocations();
  });
  lidar_thread.join();
  EXPECT_EQ(allocations, 0);
  // 4 slots: one held by the stage, 3 published; every further item is the newest and dropped.
  EXPECT_EQ(counters.items.get(), 3u);
  EXPECT_EQ(channel.dropped(), 11u - 3u);
  std::uint32_t idx;
  std::int64_t last_stamp = 0;
  int received = 0;
  while (channel.try_receive(&idx)) {
    EXPECT_GT(channel[idx].scan.stamp_ns, last_stamp);  // the oldest survive, in order
    last_stamp = channel[idx].scan.stamp_ns;
    EXPECT_EQ(channel[idx].scan.points.size(), 1000u);
    channel.release(idx);
    ++received;
  }
  EXPECT_EQ(received, 3);
  EXPECT_EQ(last_stamp, 300'000'000);
  stage.iterate(0);  // slots are back: publishing resumes
  EXPECT_EQ(counters.items.get(), 4u);
}

TEST(HealthMonitor, RatesDropsAndLiveness) {
  StreamMonitor m;
  m.update(0, 0);
  for (int i = 0; i < 10; ++i) m.on_item(i * 100'000'000LL);
  m.update(1'000'000'000, 3);
  EXPECT_NEAR(m.rate_hz(), 10.0, 1e-9);
  EXPECT_EQ(m.dropped_last_second(), 3u);
  EXPECT_TRUE(m.alive(1'000'000'000, 300'000'000));
  EXPECT_FALSE(m.alive(1'400'000'000, 300'000'000));
  m.update(2'000'000'000, 3);
  EXPECT_EQ(m.rate_hz(), 0.0);
  EXPECT_EQ(m.dropped_last_second(), 0u);
}

TEST(HealthMonitor, ClockOffsetFromLowerEnvelope) {
  // LiDAR clock = host - 5 s - delay; camera clock = host - 2 s - delay; delays 1..9 ms.
  ClockOffsetEstimator est(1'000'000'000);
  EXPECT_FALSE(est.known());
  for (int k = 0; k < 40; ++k) {
    const std::int64_t host = k * 100'000'000LL;
    const std::int64_t delay = ((k * 7) % 9 + 1) * 1'000'000LL;
    est.add_lidar(host - 5'000'000'000LL - delay, host);
    est.add_camera(host - 2'000'000'000LL - ((k * 5) % 9 + 1) * 1'000'000LL, host + 1);
  }
  ASSERT_TRUE(est.known());
  // camera - lidar = 3 s; both lower envelopes see the 1 ms minimum delay.
  EXPECT_NEAR(static_cast<double>(est.offset_ns()), 3e9, 1.0);
}

}  // namespace
}  // namespace galibr::firmware
