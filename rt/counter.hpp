#pragma once
// A statistics counter shared between threads: written by one thread, read by any, relaxed
// ordering (values are monitoring data, never used to synchronise other memory).
#include <atomic>
#include <cstdint>

namespace galibr::rt {

class Counter {
 public:
  void add(std::uint64_t n = 1) { value_.fetch_add(n, std::memory_order_relaxed); }
  void set(std::uint64_t v) { value_.store(v, std::memory_order_relaxed); }
  std::uint64_t get() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::uint64_t> value_{0};
};

// A signed gauge (latest value), e.g. a clock offset in ns.
class Gauge {
 public:
  void set(std::int64_t v) { value_.store(v, std::memory_order_relaxed); }
  std::int64_t get() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<std::int64_t> value_{0};
};

}  // namespace galibr::rt
