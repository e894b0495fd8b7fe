#pragma once
// Internal: a type-erased view of one pixel field of a LidarFrame (data pointer + element size),
// so decoder and encoder can walk PacketFormat::fields() generically.
#include "drivers/ouster/lidar_frame.hpp"

#include <cstdint>

namespace galibr::drivers::ouster {

struct FieldStorage {
  void* data = nullptr;
  int elem_bytes = 0;  // 1, 2 or 4
};

inline FieldStorage field_storage(LidarFrame& f, ChanField field) {
  auto view = [](auto& v) { return FieldStorage{v.empty() ? nullptr : v.data(), static_cast<int>(sizeof(v[0]))}; };
  switch (field) {
    case ChanField::RANGE: return view(f.range);
    case ChanField::RANGE2: return view(f.range2);
    case ChanField::SIGNAL: return view(f.signal);
    case ChanField::SIGNAL2: return view(f.signal2);
    case ChanField::REFLECTIVITY: return view(f.reflectivity);
    case ChanField::REFLECTIVITY2: return view(f.reflectivity2);
    case ChanField::NEAR_IR: return view(f.near_ir);
    case ChanField::FLAGS: return view(f.flags);
    case ChanField::FLAGS2: return view(f.flags2);
    case ChanField::WINDOW: return view(f.window);
  }
  return {};
}

inline std::uint32_t read_elem(const FieldStorage& s, std::size_t i) {
  switch (s.elem_bytes) {
    case 1: return static_cast<const std::uint8_t*>(s.data)[i];
    case 2: return static_cast<const std::uint16_t*>(s.data)[i];
    default: return static_cast<const std::uint32_t*>(s.data)[i];
  }
}

}  // namespace galibr::drivers::ouster
