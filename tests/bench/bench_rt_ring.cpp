// Throughput of the SPSC ring between two threads vs a mutex + std::deque queue.
// Each iteration moves kBatch items from a producer thread to the benchmark (consumer) thread;
// items/s is reported by Google Benchmark (SetItemsProcessed). Both threads ask for SCHED_FIFO 10
// pinned to CPUs 0 and 1 (so a loaded build machine does not time-slice them); without the
// privilege they run as SCHED_OTHER and the `fifo` counter says 0.
//   build-G1/bin/bench_rt_ring --benchmark_min_time=1
#include "rt/spsc_ring.hpp"
#include "rt/thread_setup.hpp"

#include <benchmark/benchmark.h>

#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>
#include <thread>

namespace {

constexpr std::uint64_t kBatch = 1 << 20;

class MutexDequeQueue {
 public:
  bool try_push(std::uint64_t v) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.size() >= 4096) return false;
    queue_.push_back(v);
    return true;
  }
  bool try_pop(std::uint64_t* out) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (queue_.empty()) return false;
    *out = queue_.front();
    queue_.pop_front();
    return true;
  }

 private:
  std::mutex mutex_;
  std::deque<std::uint64_t> queue_;
};

bool make_realtime(const char* name, int cpu) {
  if (std::thread::hardware_concurrency() < 2) return false;  // two spinning FIFO threads need two CPUs
  galibr::rt::ThreadConfig cfg;
  cfg.name = name;
  cfg.policy = galibr::rt::SchedPolicy::kFifo;
  cfg.priority = 10;
  cfg.cpu = cpu;
  return galibr::rt::apply_thread_config(cfg).fifo;
}

void make_normal() {
  galibr::rt::ThreadConfig cfg;
  cfg.name = "bench";
  galibr::rt::apply_thread_config(cfg);
  galibr::rt::allow_all_cpus();
}

// The producer thread is created once, before the consumer raises its own priority (a thread
// inherits its creator's policy and affinity), and is released batch by batch.
template <typename Queue>
void transfer(benchmark::State& state, Queue& queue) {
  std::atomic<std::uint64_t> go{0};
  std::atomic<bool> quit{false};
  std::thread producer([&] {
    make_realtime("bench-producer", 0);
    std::uint64_t seen = 0;
    for (;;) {
      while (go.load(std::memory_order_acquire) == seen) {
        if (quit.load(std::memory_order_acquire)) return;
      }
      ++seen;
      for (std::uint64_t i = 0; i < kBatch; ++i) {
        while (!queue.try_push(i)) {
        }
      }
    }
  });
  const bool fifo = make_realtime("bench-consumer", 1);
  std::uint64_t checksum = 0;
  for (auto _ : state) {
    go.fetch_add(1, std::memory_order_release);
    std::uint64_t got = 0, v = 0;
    while (got < kBatch) {
      if (queue.try_pop(&v)) {
        checksum += v;
        ++got;
      }
    }
  }
  quit.store(true, std::memory_order_release);
  make_normal();
  producer.join();
  benchmark::DoNotOptimize(checksum);
  state.counters["fifo"] = fifo ? 1 : 0;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kBatch));
}

void BM_SpscRing(benchmark::State& state) {
  galibr::rt::SpscRing<std::uint64_t> ring(4096);
  transfer(state, ring);
}
BENCHMARK(BM_SpscRing)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MutexDeque(benchmark::State& state) {
  MutexDequeQueue queue;
  transfer(state, queue);
}
BENCHMARK(BM_MutexDeque)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
