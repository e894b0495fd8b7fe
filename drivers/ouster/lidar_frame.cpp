#include "drivers/ouster/lidar_frame.hpp"

#include "drivers/ouster/packet_format.hpp"

#include <algorithm>

namespace galibr::drivers::ouster {

const char* to_string(ChanField field) {
  switch (field) {
    case ChanField::RANGE: return "RANGE";
    case ChanField::RANGE2: return "RANGE2";
    case ChanField::SIGNAL: return "SIGNAL";
    case ChanField::SIGNAL2: return "SIGNAL2";
    case ChanField::REFLECTIVITY: return "REFLECTIVITY";
    case ChanField::REFLECTIVITY2: return "REFLECTIVITY2";
    case ChanField::NEAR_IR: return "NEAR_IR";
    case ChanField::FLAGS: return "FLAGS";
    case ChanField::FLAGS2: return "FLAGS2";
    case ChanField::WINDOW: return "WINDOW";
  }
  return "?";
}

bool LidarFrame::has(ChanField field) const {
  switch (field) {
    case ChanField::RANGE: return !range.empty();
    case ChanField::RANGE2: return !range2.empty();
    case ChanField::SIGNAL: return !signal.empty();
    case ChanField::SIGNAL2: return !signal2.empty();
    case ChanField::REFLECTIVITY: return !reflectivity.empty();
    case ChanField::REFLECTIVITY2: return !reflectivity2.empty();
    case ChanField::NEAR_IR: return !near_ir.empty();
    case ChanField::FLAGS: return !flags.empty();
    case ChanField::FLAGS2: return !flags2.empty();
    case ChanField::WINDOW: return !window.empty();
  }
  return false;
}

LidarFrame make_frame(const SensorInfo& info) {
  LidarFrame f;
  f.rows = info.pixels_per_column;
  f.columns = info.columns_per_frame;
  const auto w = static_cast<std::size_t>(f.columns);
  const std::size_t n = static_cast<std::size_t>(f.rows) * w;
  f.timestamp.assign(w, 0);
  f.measurement_id.assign(w, 0);
  f.status.assign(w, 0);
  f.encoder_count.assign(w, 0);
  const PacketFormat format(info);
  for (const FieldLayout& l : format.fields()) {
    switch (l.field) {
      case ChanField::RANGE: f.range.assign(n, 0); break;
      case ChanField::RANGE2: f.range2.assign(n, 0); break;
      case ChanField::SIGNAL: f.signal.assign(n, 0); break;
      case ChanField::SIGNAL2: f.signal2.assign(n, 0); break;
      case ChanField::REFLECTIVITY: f.reflectivity.assign(n, 0); break;
      case ChanField::REFLECTIVITY2: f.reflectivity2.assign(n, 0); break;
      case ChanField::NEAR_IR: f.near_ir.assign(n, 0); break;
      case ChanField::FLAGS: f.flags.assign(n, 0); break;
      case ChanField::FLAGS2: f.flags2.assign(n, 0); break;
      case ChanField::WINDOW: f.window.assign(n, 0); break;
    }
  }
  return f;
}

void clear_frame(LidarFrame& f) {
  auto zero = [](auto& v) { std::fill(v.begin(), v.end(), 0); };
  zero(f.timestamp);
  zero(f.measurement_id);
  zero(f.status);
  zero(f.encoder_count);
  zero(f.range);
  zero(f.range2);
  zero(f.signal);
  zero(f.signal2);
  zero(f.near_ir);
  zero(f.reflectivity);
  zero(f.reflectivity2);
  zero(f.flags);
  zero(f.flags2);
  zero(f.window);
  f.frame_id = 0;
  f.packets_received = f.packets_expected = f.columns_valid = 0;
}

}  // namespace galibr::drivers::ouster
