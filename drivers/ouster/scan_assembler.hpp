#pragma once
// Batches validated lidar packets into staggered LidarFrames by frame id, with missing-packet
// accounting. A frame is finished when all packets covering the column window have arrived, or
// when a packet of a later frame id arrives (frame ids compared modulo max_frame_id + 1), or at
// flush() (end of stream: the incomplete last frame is emitted, with its missing packets counted).
// Packets of an already finished frame arriving late are dropped and counted.
#include "drivers/ouster/lidar_frame.hpp"
#include "drivers/ouster/packet_format.hpp"
#include "drivers/ouster/sensor_info.hpp"

#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace galibr::drivers::ouster {

struct AssemblerConfig {
  bool check_init_id = true;  // packet init_id must equal metadata initialization_id (if known)
  bool check_prod_sn = true;  // packet prod_sn must equal metadata prod_sn (if known)
  bool check_crc = false;     // verify CRC-64/XZ (FW >= 2.5; 2.3/2.4 send a placeholder)
};

struct AssemblerStats {
  std::uint64_t packets = 0;          // accepted packets
  std::uint64_t late_packets = 0;     // dropped: belonged to an already finished frame
  std::uint64_t frames = 0;           // finished frames
  std::uint64_t missing_packets = 0;  // summed over finished frames
};

class ScanAssembler {
 public:
  explicit ScanAssembler(const SensorInfo& info, AssemblerConfig config = {});

  // Validates one lidar UDP payload (size, packet type, init id, serial, CRC if enabled) and adds
  // it. Throws InputError("<source> packet <index>", ...) for a bad packet.
  void add_packet(std::span<const std::uint8_t> packet, std::string_view source = "lidar",
                  std::uint64_t index = 0);
  // Ends the stream: emits the frame in progress, if any.
  void flush();
  // Finished frames, oldest first.
  std::optional<LidarFrame> take_frame();
  // Hands a frame's buffers back for reuse (avoids allocating per frame).
  void recycle(LidarFrame&& frame);

  const AssemblerStats& stats() const { return stats_; }
  const PacketFormat& format() const { return format_; }
  const SensorInfo& info() const { return info_; }

 private:
  void finish_current();
  LidarFrame fresh_frame();

  SensorInfo info_;
  AssemblerConfig config_;
  PacketFormat format_;
  std::uint64_t expected_sn_ = 0;
  std::uint32_t packets_per_frame_ = 0;
  bool have_current_ = false;
  bool have_last_ = false;        // a frame id was seen before
  std::uint32_t last_frame_id_ = 0;  // id of the current / last finished frame
  LidarFrame current_;
  std::deque<LidarFrame> ready_;
  std::vector<LidarFrame> spare_;
  AssemblerStats stats_;
};

}  // namespace galibr::drivers::ouster
