#pragma once
// Which columns a (possibly windowed, possibly wrapping) column_window covers, and which
// columns_per_packet-aligned packets a sensor sends for it.
#include "drivers/ouster/sensor_info.hpp"

#include <vector>

namespace galibr::drivers::ouster {

inline bool column_in_window(const SensorInfo& info, int m) {
  const int a = info.column_window[0], b = info.column_window[1];
  return a <= b ? (m >= a && m <= b) : (m >= a || m <= b);
}

// First measurement id of every packet of a frame, in emission order (starting at the window's
// first column, wrapping at W). Packets are aligned to multiples of columns_per_packet.
std::vector<int> packets_covering_window(const SensorInfo& info);

}  // namespace galibr::drivers::ouster
