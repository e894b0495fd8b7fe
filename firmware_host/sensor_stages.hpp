#pragma once
// The real-time sensor stages: one iteration = poll the source into the slot we hold, and on a
// complete item hand the slot to the calibration thread and take a fresh one. When no fresh slot
// is free (the calibration thread lags) the newest item is dropped and counted, and the held
// slot is reused. After open() and the first few polls, iterate() allocates nothing.
#include "firmware_host/sources.hpp"
#include "rt/counter.hpp"
#include "rt/object_pool.hpp"

#include <atomic>
#include <cstdint>
#include <type_traits>

namespace galibr::firmware {

struct ScanSlot {
  LidarScan scan;
  std::int64_t host_ns = 0;
};
struct FrameSlot {
  CameraFrame frame;
  std::int64_t host_ns = 0;
};

// Counters a stage shares with other threads (relaxed atomics).
struct StageCounters {
  rt::Counter items;            // complete items published
  rt::Counter source_dropped;   // packets/frames the source lost (mirrors SourceCounters)
  rt::Counter source_errors;    // kError polls
  rt::Counter ended;            // 1 when the source reported kEnd
  rt::Counter open_failed;      // 1 when open() threw
};

template <typename Source, typename Slot>
class SensorStage {
 public:
  SensorStage(Source& source, rt::PoolChannel<Slot>& channel, StageCounters& counters)
      : source_(source), channel_(channel), counters_(counters), held_(channel.acquire()) {}
  // The held slot is not returned at exit (only the consumer may release); pools die with the
  // daemon.

  // Returns the source's answer; kEnd means stop iterating.
  PollResult iterate(std::int64_t timeout_ns) {
    if (held_ == rt::ObjectPool<Slot>::kNone) {
      held_ = channel_.acquire();
      if (held_ == rt::ObjectPool<Slot>::kNone) return PollResult::kNothing;  // all slots in flight
    }
    Slot& slot = channel_[held_];
    const PollResult r = poll(slot, timeout_ns);
    counters_.source_dropped.set(source_.counters().packets_dropped);
    if (r == PollResult::kError) counters_.source_errors.add();
    if (r == PollResult::kEnd) {
      std::atomic_thread_fence(std::memory_order_release);  // items published before are seen with `ended`
      counters_.ended.set(1);
    }
    if (r != PollResult::kData) return r;
    const std::uint32_t next = channel_.acquire();
    if (next == rt::ObjectPool<Slot>::kNone) {
      channel_.count_drop();  // drop the newest, keep the slot for the next poll
      return r;
    }
    channel_.publish(held_);
    counters_.items.add();
    held_ = next;
    return r;
  }

 private:
  PollResult poll(Slot& slot, std::int64_t timeout_ns) {
    if constexpr (std::is_same_v<Slot, ScanSlot>) return source_.poll(timeout_ns, &slot.scan, &slot.host_ns);
    else return source_.poll(timeout_ns, &slot.frame, &slot.host_ns);
  }

  Source& source_;
  rt::PoolChannel<Slot>& channel_;
  StageCounters& counters_;
  std::uint32_t held_;
};

using LidarStage = SensorStage<LidarSource, ScanSlot>;
using CameraStage = SensorStage<CameraSource, FrameSlot>;

}  // namespace galibr::firmware
