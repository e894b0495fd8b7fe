#include "drivers/ouster/lidar_packet_decoder.hpp"

#include "drivers/ouster/field_access.hpp"

#include <algorithm>
#include <array>
#include <cstring>

namespace galibr::drivers::ouster {

namespace {

constexpr int kMaxColumnsPerPacket = 64;  // SensorInfo enforces columns_per_packet <= 64

template <typename Load, typename Elem>
void decode_field(const PacketFormat& fmt, const FieldLayout& f, const std::uint8_t* const* cols, const int* ms,
                  int n, int rows, int width, Elem* dst) {
  const int pixel = fmt.pixel_bytes();
  const std::size_t header = static_cast<std::size_t>(fmt.column_header_bytes()) + f.byte_offset;
  const auto mask = static_cast<Load>(f.mask);
  const int shift = f.shift, up = f.upshift;
  // Row outer, column inner: writes are contiguous within a row (a column-major walk strides by
  // W elements, which aliases into one L1 set for power-of-two widths).
  for (int row = 0; row < rows; ++row) {
    const std::size_t in = header + static_cast<std::size_t>(row) * pixel;
    Elem* out = dst + static_cast<std::size_t>(row) * width;
    for (int k = 0; k < n; ++k) {
      Load raw;
      std::memcpy(&raw, cols[k] + in, sizeof(Load));
      out[ms[k]] = static_cast<Elem>(static_cast<std::uint32_t>((raw >> shift) & mask) << up);
    }
  }
}

template <typename Elem>
void decode_field_elem(const PacketFormat& fmt, const FieldLayout& f, const std::uint8_t* const* cols,
                       const int* ms, int n, int rows, int width, Elem* dst) {
  switch (f.load_bytes) {
    case 1: decode_field<std::uint8_t>(fmt, f, cols, ms, n, rows, width, dst); break;
    case 2: decode_field<std::uint16_t>(fmt, f, cols, ms, n, rows, width, dst); break;
    default: decode_field<std::uint32_t>(fmt, f, cols, ms, n, rows, width, dst); break;
  }
}

}  // namespace

int decode_lidar_packet(const PacketFormat& fmt, const std::uint8_t* packet, LidarFrame& frame) {
  const int w = frame.columns, h = frame.rows;
  std::array<const std::uint8_t*, kMaxColumnsPerPacket> cols{};
  std::array<int, kMaxColumnsPerPacket> ms{};
  int n = 0;
  const int per_packet = std::min(fmt.columns_per_packet(), kMaxColumnsPerPacket);
  for (int c = 0; c < per_packet; ++c) {
    const std::uint8_t* col = fmt.column(packet, c);
    if (!fmt.col_valid(col)) continue;
    const int m = fmt.col_measurement_id(col);
    if (m >= w) continue;
    frame.timestamp[m] = fmt.col_timestamp(col);
    frame.measurement_id[m] = static_cast<std::uint16_t>(m);
    frame.status[m] = fmt.col_status(col);
    frame.encoder_count[m] = fmt.col_encoder_count(col);
    cols[n] = col;
    ms[n] = m;
    ++n;
  }
  for (const FieldLayout& f : fmt.fields()) {
    const FieldStorage s = field_storage(frame, f.field);
    if (!s.data) continue;
    if (s.elem_bytes == 1) decode_field_elem(fmt, f, cols.data(), ms.data(), n, h, w, static_cast<std::uint8_t*>(s.data));
    else if (s.elem_bytes == 2) decode_field_elem(fmt, f, cols.data(), ms.data(), n, h, w, static_cast<std::uint16_t*>(s.data));
    else decode_field_elem(fmt, f, cols.data(), ms.data(), n, h, w, static_cast<std::uint32_t*>(s.data));
  }
  return n;
}

}  // namespace galibr::drivers::ouster
