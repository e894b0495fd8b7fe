#include "rt/mailbox.hpp"
#include "rt/monotonic_time.hpp"
#include "rt/periodic_timer.hpp"
#include "rt/thread_setup.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <thread>

namespace galibr::rt {
namespace {

TEST(Mailbox, ReaderSeesLatestValueAndFreshness) {
  Mailbox<int> box(-1);
  int v = 0;
  EXPECT_FALSE(box.read(&v));
  EXPECT_EQ(v, -1);
  box.write(1);
  box.write(2);
  EXPECT_TRUE(box.read(&v));
  EXPECT_EQ(v, 2);  // newest wins
  EXPECT_FALSE(box.read(&v));
  EXPECT_EQ(v, 2);
  box.write(3);
  EXPECT_TRUE(box.read(&v));
  EXPECT_EQ(v, 3);
}

// Values are written whole: a struct whose fields must agree is never observed torn, and the
// sequence seen by the reader never goes backwards.
TEST(Mailbox, TwoThreadsNeverTornNeverBackwards) {
  struct Snapshot {
    std::uint64_t seq;
    std::uint64_t a[6];
  };
  Mailbox<Snapshot> box(Snapshot{0, {0, 0, 0, 0, 0, 0}});
  constexpr std::uint64_t kWrites = 1'000'000;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= kWrites; ++i) {
      Snapshot s{i, {i, i, i, i, i, i}};
      box.write(s);
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t torn = 0, backwards = 0, last = 0;
  Snapshot s{};
  while (!done.load(std::memory_order_acquire)) {
    box.read(&s);
    for (auto x : s.a)
      if (x != s.seq) ++torn;
    if (s.seq < last) ++backwards;
    last = s.seq;
  }
  writer.join();
  box.read(&s);
  EXPECT_EQ(s.seq, kWrites);
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
}

TEST(PeriodicTimer, AdvancesOnAbsoluteDeadlinesAndSkipsMissedPeriods) {
  const std::int64_t period = 1'000'000;  // 1 ms
  const std::int64_t start = monotonic_ns() - 10 * period;  // 10 periods in the past
  PeriodicTimer timer(period, start);
  const std::uint32_t skipped = timer.wait();
  EXPECT_GE(skipped, 8u);  // late by ~9 periods: they are skipped, not replayed
  EXPECT_EQ(timer.overruns(), skipped);
  EXPECT_GE(timer.next_deadline_ns(), start + static_cast<std::int64_t>(skipped + 1) * period);
  // The deadline grid is preserved (multiples of the period from start).
  EXPECT_EQ((timer.next_deadline_ns() - start) % period, 0);
  const std::int64_t before = timer.next_deadline_ns();
  timer.wait();
  EXPECT_GE(monotonic_ns(), before);
}

TEST(ThreadSetup, FallsBackCleanlyAndReportsWhatItGot) {
  ThreadReport report;
  std::thread t([&] {
    ThreadConfig cfg;
    cfg.name = "galibr-test";
    cfg.policy = SchedPolicy::kFifo;
    cfg.priority = 10;
    cfg.cpu = 0;
    report = apply_thread_config(cfg);
  });
  t.join();
  // Either we got SCHED_FIFO or we were told why not; never both, never silently.
  if (report.fifo) {
    EXPECT_EQ(report.priority, 10);
    EXPECT_EQ(report.sched_errno, 0);
    EXPECT_NE(std::strstr(report.text, "SCHED_FIFO 10"), nullptr) << report.text;
  } else {
    EXPECT_NE(report.sched_errno, 0);
    EXPECT_NE(std::strstr(report.text, "refused"), nullptr) << report.text;
  }
  if (!report.pinned) {
    EXPECT_NE(report.affinity_errno, 0);
  }
  std::printf("[ report ] %s\n", report.text);
}

TEST(ThreadSetup, ImpossibleCpuIsRefusedNotFatal) {
  ThreadConfig cfg;
  cfg.name = "galibr-badcpu";
  cfg.cpu = 100000;
  const ThreadReport report = apply_thread_config(cfg);
  EXPECT_FALSE(report.pinned);
  EXPECT_NE(report.affinity_errno, 0);
  EXPECT_NE(std::strstr(report.text, "refused"), nullptr) << report.text;
}

TEST(ThreadSetup, MemoryLockReportsOutcome) {
  const MemoryLockReport r = lock_memory();
  if (r.locked) {
    EXPECT_EQ(r.error, 0);
    unlock_memory();
  } else {
    EXPECT_NE(r.error, 0);
    EXPECT_NE(std::strstr(r.text, "NOT locked"), nullptr) << r.text;
  }
  std::printf("[ report ] %s\n", r.text);
}

}  // namespace
}  // namespace galibr::rt
