#pragma once
// Bounded lock-free single-producer single-consumer ring.
//  - capacity: a power of two fixed at construction (storage allocated once, in the constructor);
//  - head (consumer) and tail (producer) indices live on separate cache lines, each side keeps a
//    private cached copy of the other's index so it touches the shared line only when it looks
//    full/empty;
//  - publication by release stores, observation by acquire loads;
//  - try_push never blocks: when full the NEW item is dropped and counted (dropped());
//  - indices are free-running 64-bit counters (no wrap in practice), slot = index & mask.
// Exactly one thread may push and one thread may pop. T must be copy/move-assignable; keep it a
// small POD (an index into a pool plus metadata) so that push/pop never allocate.
#include "rt/cache_line.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace galibr::rt {

template <typename T>
class SpscRing {
  static_assert(std::is_nothrow_move_assignable_v<T> || std::is_trivially_copyable_v<T>,
                "ring elements must be cheap to move");

 public:
  // Throws std::invalid_argument unless capacity is a power of two >= 2.
  explicit SpscRing(std::size_t capacity)
      : mask_(check_capacity(capacity) - 1), slots_(std::make_unique<T[]>(capacity)) {}
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  std::size_t capacity() const { return mask_ + 1; }

  // Producer side. Returns false (and counts a drop) when the ring is full.
  bool try_push(const T& value) {
    const std::uint64_t tail = tail_.value.load(std::memory_order_relaxed);
    if (tail - producer_.cached_head > mask_) {
      producer_.cached_head = head_.value.load(std::memory_order_acquire);
      if (tail - producer_.cached_head > mask_) {
        producer_.dropped.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
    }
    slots_[tail & mask_] = value;
    tail_.value.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Consumer side. Returns false when empty.
  bool try_pop(T* out) {
    const std::uint64_t head = head_.value.load(std::memory_order_relaxed);
    if (head == consumer_.cached_tail) {
      consumer_.cached_tail = tail_.value.load(std::memory_order_acquire);
      if (head == consumer_.cached_tail) return false;
    }
    *out = std::move(slots_[head & mask_]);
    head_.value.store(head + 1, std::memory_order_release);
    return true;
  }

  // Approximate under concurrency (exact when both sides are idle).
  std::size_t size() const {
    const std::uint64_t head = head_.value.load(std::memory_order_acquire);
    const std::uint64_t tail = tail_.value.load(std::memory_order_acquire);
    return static_cast<std::size_t>(tail - head);
  }
  bool empty() const { return size() == 0; }

  // Items refused by try_push because the ring was full (any thread may read).
  std::uint64_t dropped() const { return producer_.dropped.load(std::memory_order_relaxed); }
  // Items accepted so far (any thread may read; approximate under concurrency).
  std::uint64_t pushed() const { return tail_.value.load(std::memory_order_relaxed); }

 private:
  static std::size_t check_capacity(std::size_t capacity) {
    if (capacity < 2 || (capacity & (capacity - 1)) != 0)
      throw std::invalid_argument("SpscRing capacity must be a power of two >= 2");
    return capacity;
  }

  struct alignas(kCacheLine) Index {
    std::atomic<std::uint64_t> value{0};
  };
  struct alignas(kCacheLine) ProducerLocal {
    std::uint64_t cached_head = 0;
    std::atomic<std::uint64_t> dropped{0};
  };
  struct alignas(kCacheLine) ConsumerLocal {
    std::uint64_t cached_tail = 0;
  };

  const std::uint64_t mask_;
  const std::unique_ptr<T[]> slots_;
  Index tail_;              // written by the producer
  ProducerLocal producer_;  // producer-private
  Index head_;              // written by the consumer
  ConsumerLocal consumer_;  // consumer-private
};

}  // namespace galibr::rt
