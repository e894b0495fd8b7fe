#include "rt/object_pool.hpp"

#include "tests/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>
#include <vector>

namespace galibr::rt {
namespace {

TEST(ObjectPool, PreparesEverySlotAndHandsOutDistinctIndices) {
  ObjectPool<std::vector<int>> pool(5, [](std::vector<int>& v) { v.reserve(1000); });
  std::set<std::uint32_t> seen;
  for (int i = 0; i < 5; ++i) {
    const std::uint32_t idx = pool.acquire();
    ASSERT_NE(idx, ObjectPool<std::vector<int>>::kNone);
    EXPECT_GE(pool[idx].capacity(), 1000u);
    seen.insert(idx);
  }
  EXPECT_EQ(seen.size(), 5u);
}

TEST(ObjectPool, ExhaustionIsReportedAndCountedThenRecovers) {
  ObjectPool<int> pool(3);
  const std::uint32_t a = pool.acquire(), b = pool.acquire(), c = pool.acquire();
  EXPECT_EQ(pool.acquire(), ObjectPool<int>::kNone);
  EXPECT_EQ(pool.acquire(), ObjectPool<int>::kNone);
  EXPECT_EQ(pool.exhausted(), 2u);
  EXPECT_EQ(pool.available(), 0u);
  pool.release(b);
  EXPECT_EQ(pool.acquire(), b);
  pool.release(a);
  pool.release(c);
  EXPECT_EQ(pool.available(), 2u);
}

TEST(ObjectPool, BadReleaseIsIgnoredAndCounted) {
  ObjectPool<int> pool(2);
  pool.release(7);
  pool.release(ObjectPool<int>::kNone);
  EXPECT_EQ(pool.bad_releases(), 2u);
  EXPECT_EQ(pool.available(), 2u);
}

TEST(ObjectPool, AcquireReleaseNeverAllocate) {
  ObjectPool<std::vector<float>> pool(4, [](std::vector<float>& v) { v.reserve(4096); });
  test::AllocCountScope scope;
  for (int i = 0; i < 10000; ++i) {
    const std::uint32_t idx = pool.acquire();
    pool[idx].clear();
    for (int k = 0; k < 4096; ++k) pool[idx].push_back(static_cast<float>(k));
    pool.release(idx);
  }
  EXPECT_EQ(scope.allocations(), 0);
}

// Producer fills slots with a sequence number and a checksum pattern, consumer verifies and
// releases; a slow consumer makes the producer hit exhaustion (drop newest, counted).
TEST(PoolChannel, TwoThreadStressNoSlotReusedWhileInFlight) {
  constexpr std::uint64_t kItems = 300'000;
  struct Item {
    std::uint64_t seq = 0;
    std::uint64_t payload[8] = {};
  };
  PoolChannel<Item> channel(8);
  std::atomic<bool> done{false};
  std::uint64_t produced = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems; ++i) {
      const std::uint32_t idx = channel.acquire();
      if (idx == ObjectPool<Item>::kNone) {
        channel.count_drop();
        continue;
      }
      Item& it = channel[idx];
      it.seq = i;
      for (auto& p : it.payload) p = i * 7 + 3;
      channel.publish(idx);
      ++produced;
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t received = 0, corrupt = 0, out_of_order = 0, last = 0;
  bool first = true;
  for (;;) {
    std::uint32_t idx;
    if (channel.try_receive(&idx)) {
      const Item& it = channel[idx];
      for (auto p : it.payload)
        if (p != it.seq * 7 + 3) ++corrupt;
      if (!first && it.seq <= last) ++out_of_order;
      first = false;
      last = it.seq;
      ++received;
      channel.release(idx);
    } else if (done.load(std::memory_order_acquire)) {
      std::uint32_t rest;
      if (!channel.try_receive(&rest)) break;
      ++received;
      channel.release(rest);
    }
  }
  producer.join();
  EXPECT_EQ(corrupt, 0u);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(received, produced);
  EXPECT_EQ(produced + channel.dropped(), kItems);
  EXPECT_EQ(channel.exhausted(), channel.dropped());
}

}  // namespace
}  // namespace galibr::rt
