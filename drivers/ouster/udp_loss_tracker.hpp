#pragma once
// Counts lidar packets lost on the wire from the (frame_id, first measurement_id) sequence of the
// packets that did arrive: within a frame the packets covering the column window arrive in a fixed
// order (packets_covering_window), so a jump in position is a gap; a frame-id jump adds the tail
// of the old frame, whole skipped frames and the head of the new one. Packets that go backwards
// (duplicates, reordering, late packets) are counted separately and never as losses. A jump of
// more than `max_frame_jump` frames (sensor restarted, replay looped) resynchronises instead of
// counting thousands of losses. Allocation-free after construction.
#include "drivers/ouster/sensor_info.hpp"

#include <cstdint>
#include <vector>

namespace galibr::drivers::ouster {

class UdpLossTracker {
 public:
  explicit UdpLossTracker(const SensorInfo& info, std::uint32_t max_frame_id = 0xFFFF,
                          int max_frame_jump = 50);

  // Observes one packet: frame id and the measurement id of the packet's first column slot
  // (aligned to columns_per_packet). Returns the number of packets this observation reveals lost.
  std::uint64_t observe(std::uint32_t frame_id, int first_measurement_id);
  void reset() { have_last_ = false; }

  std::uint64_t lost() const { return lost_; }
  std::uint64_t out_of_order() const { return out_of_order_; }
  std::uint64_t frames() const { return frames_; }  // frames spanned (incl. wholly lost ones)
  std::uint64_t resyncs() const { return resyncs_; }
  std::uint64_t unexpected() const { return unexpected_; }  // first column outside the window
  int packets_per_frame() const { return static_cast<int>(ppf_); }

 private:
  std::vector<int> position_;  // measurement id -> packet position in the frame, -1 if none
  std::int64_t ppf_ = 0;
  std::uint32_t max_frame_id_;
  int max_frame_jump_;
  bool have_last_ = false;
  std::uint32_t last_frame_ = 0;
  std::int64_t last_pos_ = 0;
  std::uint64_t lost_ = 0, out_of_order_ = 0, frames_ = 0, resyncs_ = 0, unexpected_ = 0;
};

}  // namespace galibr::drivers::ouster
