#pragma once
// The exact inverse of the decoder: turns a staggered LidarFrame into the UDP lidar packets a
// sensor with metadata `info` would send (same profile, header type, columns per packet).
// Used by the simulator to write Ouster recordings and by tests/benchmarks.
#include "drivers/ouster/lidar_frame.hpp"
#include "drivers/ouster/sensor_info.hpp"

#include <cstdint>
#include <vector>

namespace galibr::drivers::ouster {

struct EncodeConfig {
  // Only the columns inside info.column_window are emitted (as a windowed sensor does); a
  // column is marked valid (status bit 0 / LEGACY 0xFFFFFFFF) unless frame.status[m] says
  // otherwise when `use_frame_status` is set.
  bool use_frame_status = false;
  bool write_crc = true;  // CRC-64/XZ in the last 8 bytes (STANDARD header, non-LEGACY only)
  // Low-data-rate profiles keep RANGE in 8 mm and NEAR_IR in 16-count steps: when set, values are
  // truncated to the wire resolution and saturated at the field maximum instead of rejected.
  bool quantize = false;
};

// Packets in emission order (column window order, wrapping at W). Packet headers carry
// frame.frame_id, info.init_id and info.prod_sn. Values that do not fit their field's width are
// rejected with std::invalid_argument naming the field, row and column (the simulator's bug, not
// bad input). frame.timestamp gives each column's timestamp; measurement_id is the column index.
std::vector<std::vector<std::uint8_t>> encode_lidar_packets(const SensorInfo& info,
                                                            const LidarFrame& frame,
                                                            const EncodeConfig& config = {});

}  // namespace galibr::drivers::ouster
