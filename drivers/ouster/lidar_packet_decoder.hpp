#pragma once
// Decodes one (already validated) lidar packet into a staggered LidarFrame: each valid column
// (status bit / LEGACY 0xFFFFFFFF, measurement_id < W) fills frame column measurement_id.
#include "drivers/ouster/lidar_frame.hpp"
#include "drivers/ouster/packet_format.hpp"

#include <cstdint>

namespace galibr::drivers::ouster {

// Returns the number of valid columns written. The frame must have been made for the same
// metadata (make_frame); frame_id and the accounting counters are not touched.
int decode_lidar_packet(const PacketFormat& format, const std::uint8_t* packet, LidarFrame& frame);

}  // namespace galibr::drivers::ouster
