#include "rt/spsc_ring.hpp"

#include "tests/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <thread>

namespace galibr::rt {
namespace {

TEST(SpscRing, RejectsCapacityThatIsNotAPowerOfTwo) {
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(1), std::invalid_argument);
  EXPECT_THROW(SpscRing<int>(6), std::invalid_argument);
  EXPECT_NO_THROW(SpscRing<int>(8));
}

TEST(SpscRing, IndicesLiveOnSeparateCacheLines) {
  EXPECT_GE(sizeof(SpscRing<int>), 4 * kCacheLine);
  EXPECT_EQ(alignof(SpscRing<int>), kCacheLine);
}

TEST(SpscRing, FifoOrderAndDropNewestWhenFull) {
  SpscRing<int> ring(4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.try_push(i));
  EXPECT_FALSE(ring.try_push(100));  // full: newest dropped
  EXPECT_FALSE(ring.try_push(101));
  EXPECT_EQ(ring.dropped(), 2u);
  EXPECT_EQ(ring.size(), 4u);
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_pop(&v));
    EXPECT_EQ(v, i);  // the old items survived, the dropped ones never appear
  }
  EXPECT_FALSE(ring.try_pop(&v));
  EXPECT_TRUE(ring.try_push(7));
  ASSERT_TRUE(ring.try_pop(&v));
  EXPECT_EQ(v, 7);
  EXPECT_EQ(ring.pushed(), 5u);
}

TEST(SpscRing, WrapsAroundManyTimes) {
  SpscRing<std::uint32_t> ring(8);
  std::uint32_t next_out = 0;
  for (std::uint32_t i = 0; i < 10000; ++i) {
    ASSERT_TRUE(ring.try_push(i));
    if (i % 3 == 0) {
      std::uint32_t v;
      while (ring.try_pop(&v)) EXPECT_EQ(v, next_out++);
    }
  }
  std::uint32_t v;
  while (ring.try_pop(&v)) EXPECT_EQ(v, next_out++);
  EXPECT_EQ(next_out, 10000u);
  EXPECT_EQ(ring.dropped(), 0u);
}

TEST(SpscRing, PushAndPopNeverAllocate) {
  SpscRing<std::uint64_t> ring(64);
  std::uint64_t v = 0;
  test::AllocCountScope scope;
  for (std::uint64_t i = 0; i < 100000; ++i) {
    ring.try_push(i);
    if (i % 2) ring.try_pop(&v);
  }
  EXPECT_EQ(scope.allocations(), 0);
}

// Two threads, millions of items: every accepted item arrives exactly once and in order, and
// accepted + dropped == offered.
TEST(SpscRing, TwoThreadStressKeepsOrderAndCount) {
  constexpr std::uint64_t kItems = 4'000'000;
  SpscRing<std::uint64_t> ring(1024);
  std::atomic<bool> producer_done{false};
  std::uint64_t accepted = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems; ++i) {
      if (ring.try_push(i)) ++accepted;
    }
    producer_done.store(true, std::memory_order_release);
  });
  std::uint64_t received = 0, last = 0, out_of_order = 0;
  bool first = true;
  std::uint64_t v = 0;
  for (;;) {
    if (ring.try_pop(&v)) {
      if (!first && v <= last) ++out_of_order;
      first = false;
      last = v;
      ++received;
    } else if (producer_done.load(std::memory_order_acquire)) {
      if (!ring.try_pop(&v)) break;
      if (!first && v <= last) ++out_of_order;
      first = false;
      last = v;
      ++received;
    }
  }
  producer.join();
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(received, accepted);
  EXPECT_EQ(accepted + ring.dropped(), kItems);
  EXPECT_GT(received, 0u);
}

// Lossless variant: the producer retries on full, so every value 0..N-1 must arrive in sequence
// (checks that no slot is overwritten before it is read).
TEST(SpscRing, TwoThreadStressLosslessSequence) {
  constexpr std::uint64_t kItems = 3'000'000;
  SpscRing<std::uint64_t> ring(64);
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems; ++i) {
      while (!ring.try_push(i)) std::this_thread::yield();
    }
  });
  std::uint64_t expected = 0, mismatches = 0, v = 0;
  while (expected < kItems) {
    if (ring.try_pop(&v)) {
      if (v != expected) ++mismatches;
      expected = v + 1;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(expected, kItems);
  EXPECT_FALSE(ring.try_pop(&v));
}

}  // namespace
}  // namespace galibr::rt
