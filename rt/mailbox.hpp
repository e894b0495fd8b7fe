#pragma once
// "Latest value" mailbox between one writer and one reader (triple buffer): the writer never
// blocks and never waits, the reader always gets the newest complete value. Used for the status
// snapshot the calibration thread publishes and the CAN thread sends cyclically.
// T must be trivially copyable (no allocation on write or read).
#include "rt/cache_line.hpp"

#include <atomic>
#include <cstdint>
#include <type_traits>

namespace galibr::rt {

template <typename T>
class Mailbox {
  static_assert(std::is_trivially_copyable_v<T>, "Mailbox holds trivially copyable values");

 public:
  Mailbox() = default;
  explicit Mailbox(const T& initial) {
    for (auto& b : buffers_) b.value = initial;
  }

  // Writer thread.
  void write(const T& value) {
    buffers_[back_].value = value;
    const std::uint32_t previous =
        middle_.exchange(back_ | kDirty, std::memory_order_acq_rel);
    back_ = previous & kIndexMask;
  }

  // Reader thread: copies the newest value into *out; returns true when it is new since the
  // previous read (false = unchanged, *out still receives the current value).
  bool read(T* out) {
    bool fresh = false;
    if (middle_.load(std::memory_order_relaxed) & kDirty) {
      const std::uint32_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = previous & kIndexMask;
      fresh = true;
    }
    *out = buffers_[front_].value;
    return fresh;
  }

 private:
  static constexpr std::uint32_t kDirty = 4;
  static constexpr std::uint32_t kIndexMask = 3;
  struct alignas(kCacheLine) Buffer {
    T value{};
  };
  Buffer buffers_[3];
  alignas(kCacheLine) std::atomic<std::uint32_t> middle_{1};
  alignas(kCacheLine) std::uint32_t back_ = 0;   // writer-private
  alignas(kCacheLine) std::uint32_t front_ = 2;  // reader-private
};

}  // namespace galibr::rt
