#include "tools/galibr/lib/feed_sequence.hpp"

#include <algorithm>

namespace galibr::tools {

void feed_sequence(drivers::Sequence& seq, Calibrator& cal, std::size_t max_frames) {
  const std::size_t ns = seq.info().lidar_count;
  std::size_t nf = seq.info().frame_count;
  if (max_frames > 0) nf = std::min(nf, max_frames);
  std::size_t si = 0, fi = 0;
  while (si < ns || fi < nf) {
    const bool take_scan = si < ns && (fi >= nf || seq.lidar_stamp_ns(si) <= seq.frame_stamp_ns(fi));
    if (take_scan) {
      if (fi >= nf) break;
      cal.add_scan(seq.lidar(si++));
    } else {
      cal.add_frame(seq.frame(fi++));
    }
    cal.step();
  }
}

}  // namespace galibr::tools
