#pragma once
// Hardware-in-the-loop frame release: recorded camera frames (stamped on the LiDAR clock) are
// released when the LiDAR clock — the column timestamps of the LiDAR packets actually received —
// passes their stamp. A replay therefore needs no agreement of wall clocks: `galibr replay`
// paces the packets, the daemon's LiDAR source advances the clock, and frames follow. If the
// replay pauses, frames pause; if it runs at 4x, frames run at 4x.
//
// LidarClockFeed carries the clock from the LiDAR source to the frame source: the UDP LiDAR
// source calls advance() for every valid packet; the frame source reads now(). It is lock-free
// (one atomic) and never allocates. The daemon creates its sources through independent factories,
// so one process-wide feed (lidar_clock_feed()) connects them.
#include <atomic>
#include <climits>
#include <utility>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace galibr::drivers {

class LidarClockFeed {
 public:
  // Monotone: a packet older than the newest seen (reordering) does not move the clock back.
  void advance(std::int64_t lidar_ns) {
    std::int64_t cur = now_.load(std::memory_order_relaxed);
    while (lidar_ns > cur && !now_.compare_exchange_weak(cur, lidar_ns, std::memory_order_release,
                                                         std::memory_order_relaxed)) {
    }
  }
  // Newest LiDAR time seen, or INT64_MIN before the first packet.
  std::int64_t now() const { return now_.load(std::memory_order_acquire); }
  bool started() const { return now() != kNotStarted; }
  void reset() { now_.store(kNotStarted, std::memory_order_release); }
  static constexpr std::int64_t kNotStarted = INT64_MIN;

 private:
  std::atomic<std::int64_t> now_{kNotStarted};
};

// The process-wide feed shared by the daemon's UDP LiDAR source and `frames:` camera source.
LidarClockFeed& lidar_clock_feed();

// Decides which recorded frame is due. Stamps must increase (FrameLog guarantees it).
class FrameRelease {
 public:
  explicit FrameRelease(std::vector<std::int64_t> stamps_ns) : stamps_(std::move(stamps_ns)) {}

  // Index of the next frame whose stamp is <= lidar_now_ns, advancing past it; -1 if none is due.
  // When the clock jumped past several frames they are all released, one per call, in order.
  long next_due(std::int64_t lidar_now_ns) {
    if (next_ >= stamps_.size() || lidar_now_ns == LidarClockFeed::kNotStarted) return -1;
    if (stamps_[next_] > lidar_now_ns) return -1;
    return static_cast<long>(next_++);
  }
  // The stamp the clock must reach for the next frame (INT64_MAX when all were released).
  std::int64_t next_stamp() const { return next_ < stamps_.size() ? stamps_[next_] : INT64_MAX; }
  bool done() const { return next_ >= stamps_.size(); }
  std::size_t released() const { return next_; }
  std::size_t size() const { return stamps_.size(); }

 private:
  std::vector<std::int64_t> stamps_;
  std::size_t next_ = 0;
};

}  // namespace galibr::drivers
