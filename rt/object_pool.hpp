#pragma once
// Fixed pool of preallocated objects (LiDAR packets, scans, camera frames) handed out by index.
// All slots are constructed and prepared (e.g. vector::reserve, cv::Mat::create) in the
// constructor; afterwards acquire/release only move 32-bit indices through an SPSC ring of free
// slots, so they never allocate.
//   producer thread:  idx = acquire();  fill pool[idx];  push idx into a "filled" SpscRing
//   consumer thread:  pop idx;  use pool[idx];  release(idx)
// acquire() must be called from one thread and release() from one (other) thread.
#include "rt/counter.hpp"
#include "rt/spsc_ring.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>

namespace galibr::rt {

inline std::size_t next_power_of_two(std::size_t n) {
  std::size_t p = 2;
  while (p < n) p <<= 1;
  return p;
}

template <typename T>
class ObjectPool {
 public:
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;

  // prepare(T&) runs once per slot at construction (allocation allowed there).
  template <typename Prepare>
  ObjectPool(std::size_t slots, Prepare prepare)
      : slots_(check(slots)), objects_(std::make_unique<T[]>(slots)), free_(next_power_of_two(slots)) {
    for (std::size_t i = 0; i < slots_; ++i) {
      prepare(objects_[i]);
      free_.try_push(static_cast<std::uint32_t>(i));
    }
  }
  explicit ObjectPool(std::size_t slots) : ObjectPool(slots, [](T&) {}) {}
  ObjectPool(const ObjectPool&) = delete;
  ObjectPool& operator=(const ObjectPool&) = delete;

  // Producer side: a free slot index, or kNone when every slot is in use (counted).
  std::uint32_t acquire() {
    std::uint32_t index = kNone;
    if (!free_.try_pop(&index)) {
      exhausted_.add();
      return kNone;
    }
    return index;
  }
  // Consumer side: gives a slot back. Out-of-range indices are ignored (and counted).
  void release(std::uint32_t index) {
    if (index >= slots_) {
      bad_releases_.add();
      return;
    }
    free_.try_push(index);  // cannot be full: it holds at most slots_ <= capacity indices
  }

  T& operator[](std::uint32_t index) { return objects_[index]; }
  const T& operator[](std::uint32_t index) const { return objects_[index]; }
  std::size_t slots() const { return slots_; }
  std::size_t available() const { return free_.size(); }
  std::uint64_t exhausted() const { return exhausted_.get(); }
  std::uint64_t bad_releases() const { return bad_releases_.get(); }

 private:
  static std::size_t check(std::size_t slots) {
    if (slots == 0 || slots >= kNone) throw std::invalid_argument("ObjectPool needs 1..2^32-2 slots");
    return slots;
  }

  const std::size_t slots_;
  const std::unique_ptr<T[]> objects_;
  SpscRing<std::uint32_t> free_;
  Counter exhausted_;
  Counter bad_releases_;
};

// A pool plus the ring that carries filled slot indices from the producer to the consumer.
// The ring is at least as large as the pool, so a filled index always fits: when the consumer
// lags, the producer runs out of free slots instead and drops its newest item (dropped()).
template <typename T>
class PoolChannel {
 public:
  template <typename Prepare>
  PoolChannel(std::size_t slots, Prepare prepare)
      : pool_(slots, prepare), filled_(next_power_of_two(slots)) {}
  explicit PoolChannel(std::size_t slots) : PoolChannel(slots, [](T&) {}) {}

  // --- producer thread ---
  std::uint32_t acquire() { return pool_.acquire(); }
  void publish(std::uint32_t index) { filled_.try_push(index); }
  void count_drop() { dropped_.add(); }
  // --- consumer thread ---
  bool try_receive(std::uint32_t* index) { return filled_.try_pop(index); }
  void release(std::uint32_t index) { pool_.release(index); }
  // --- either ---
  T& operator[](std::uint32_t index) { return pool_[index]; }
  std::size_t slots() const { return pool_.slots(); }
  std::uint64_t published() const { return filled_.pushed(); }
  std::uint64_t dropped() const { return dropped_.get(); }
  std::uint64_t exhausted() const { return pool_.exhausted(); }

 private:
  ObjectPool<T> pool_;
  SpscRing<std::uint32_t> filled_;
  Counter dropped_;
};

}  // namespace galibr::rt
