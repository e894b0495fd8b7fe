#include "drivers/ouster/udp_loss_tracker.hpp"

#include "drivers/ouster/packet_window.hpp"

namespace galibr::drivers::ouster {

UdpLossTracker::UdpLossTracker(const SensorInfo& info, std::uint32_t max_frame_id, int max_frame_jump)
    : position_(static_cast<std::size_t>(info.columns_per_frame > 0 ? info.columns_per_frame : 1), -1),
      max_frame_id_(max_frame_id),
      max_frame_jump_(max_frame_jump) {
  const std::vector<int> firsts = packets_covering_window(info);
  for (std::size_t i = 0; i < firsts.size(); ++i)
    if (firsts[i] >= 0 && static_cast<std::size_t>(firsts[i]) < position_.size())
      position_[static_cast<std::size_t>(firsts[i])] = static_cast<int>(i);
  ppf_ = static_cast<std::int64_t>(firsts.size());
}

std::uint64_t UdpLossTracker::observe(std::uint32_t frame_id, int first_measurement_id) {
  if (first_measurement_id < 0 || static_cast<std::size_t>(first_measurement_id) >= position_.size() ||
      position_[static_cast<std::size_t>(first_measurement_id)] < 0) {
    ++unexpected_;
    return 0;
  }
  const std::int64_t pos = position_[static_cast<std::size_t>(first_measurement_id)];
  if (!have_last_) {
    have_last_ = true;
    last_frame_ = frame_id;
    last_pos_ = pos;
    ++frames_;
    return 0;
  }
  // Signed frame-id difference folded into (-half, +half] of the id space.
  const std::uint64_t modulus = static_cast<std::uint64_t>(max_frame_id_) + 1;
  std::int64_t diff = static_cast<std::int64_t>((static_cast<std::uint64_t>(frame_id) + modulus -
                                                  static_cast<std::uint64_t>(last_frame_)) % modulus);
  if (static_cast<std::uint64_t>(diff) > modulus / 2) diff -= static_cast<std::int64_t>(modulus);

  std::int64_t lost = 0;
  if (diff == 0) {
    if (pos <= last_pos_) {
      ++out_of_order_;
      return 0;
    }
    lost = pos - last_pos_ - 1;
  } else if (diff < 0) {
    ++out_of_order_;
    return 0;
  } else if (diff > max_frame_jump_) {
    ++resyncs_;
    ++frames_;
    last_frame_ = frame_id;
    last_pos_ = pos;
    return 0;
  } else {
    lost = (ppf_ - 1 - last_pos_) + (diff - 1) * ppf_ + pos;
    frames_ += static_cast<std::uint64_t>(diff);
  }
  last_frame_ = frame_id;
  last_pos_ = pos;
  lost_ += static_cast<std::uint64_t>(lost);
  return static_cast<std::uint64_t>(lost);
}

}  // namespace galibr::drivers::ouster
