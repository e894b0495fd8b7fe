#include "drivers/ouster/packet_window.hpp"

namespace galibr::drivers::ouster {

std::vector<int> packets_covering_window(const SensorInfo& info) {
  const int w = info.columns_per_frame, c = info.columns_per_packet;
  const int blocks = (w + c - 1) / c;
  const int start_block = info.column_window[0] / c;
  std::vector<int> firsts;
  for (int k = 0; k < blocks; ++k) {
    const int first = ((start_block + k) % blocks) * c;
    bool any = false;
    for (int m = first; m < first + c && m < w && !any; ++m) any = column_in_window(info, m);
    if (any) firsts.push_back(first);
  }
  return firsts;
}

}  // namespace galibr::drivers::ouster
