#pragma once
// One assembled (or to-be-encoded) lidar frame in the sensor's native, STAGGERED layout:
// pixel fields are H x W row-major images indexed [row][measurement_id] with the field's exact
// wire dtype (after the low-data-rate upshifts); per-column header arrays have length W.
// Fields the profile does not carry are left empty.
#include "drivers/ouster/sensor_info.hpp"

#include <cstdint>
#include <vector>

namespace galibr::drivers::ouster {

enum class ChanField {
  RANGE, RANGE2, SIGNAL, SIGNAL2, REFLECTIVITY, REFLECTIVITY2, NEAR_IR, FLAGS, FLAGS2, WINDOW,
};
const char* to_string(ChanField field);

struct LidarFrame {
  int rows = 0;     // H (pixels_per_column)
  int columns = 0;  // W (columns_per_frame)
  std::uint32_t frame_id = 0;  // packet-header frame id (LEGACY: column 0's)
  // per column (length W); columns never received are all zero
  std::vector<std::uint64_t> timestamp;       // ns, sensor clock
  std::vector<std::uint16_t> measurement_id;
  std::vector<std::uint32_t> status;          // non-legacy u16 status zero-extended; LEGACY u32 footer
  std::vector<std::uint32_t> encoder_count;   // LEGACY only (0 otherwise)
  // per pixel (H*W, row-major, staggered)
  std::vector<std::uint32_t> range, range2;   // mm
  std::vector<std::uint16_t> signal, signal2, near_ir;
  std::vector<std::uint8_t> reflectivity, reflectivity2, flags, flags2, window;
  // assembly accounting (filled by the assembler)
  std::uint32_t packets_received = 0;
  std::uint32_t packets_expected = 0;  // packets covering the column window
  std::uint32_t columns_valid = 0;     // columns received with the valid status bit

  std::uint32_t missing_packets() const {
    return packets_expected > packets_received ? packets_expected - packets_received : 0;
  }
  bool has(ChanField field) const;
};

// A zeroed frame with exactly the fields `info.udp_profile_lidar` carries.
LidarFrame make_frame(const SensorInfo& info);
// Zeroes all arrays and counters of a frame made by make_frame (keeps the allocations).
void clear_frame(LidarFrame& frame);

}  // namespace galibr::drivers::ouster
