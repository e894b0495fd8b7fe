#pragma once
// Byte layout of one Ouster lidar packet for a (profile, header type, H, columns per packet):
// sizes, header/column-header accessors and the bit position of every pixel field. All values
// little-endian (ouster_packets.md §3-4, ouster_digest.md §3-4).
#include "drivers/ouster/lidar_frame.hpp"
#include "drivers/ouster/sensor_info.hpp"

#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace galibr::drivers::ouster {

// A pixel field: value = ((load(pixel + byte_offset) >> shift) & mask) << upshift, where load
// reads `load_bytes` (1, 2 or 4) little-endian bytes.
struct FieldLayout {
  ChanField field;
  int byte_offset = 0;
  int load_bytes = 4;
  int shift = 0;
  std::uint32_t mask = 0;
  int upshift = 0;
  int bits() const;  // width on the wire
};

class PacketFormat {
 public:
  PacketFormat() = default;
  explicit PacketFormat(const SensorInfo& info);
  PacketFormat(LidarProfile profile, HeaderType header, int pixels_per_column, int columns_per_packet);

  LidarProfile profile() const { return profile_; }
  HeaderType header_type() const { return header_; }
  bool legacy() const { return profile_ == LidarProfile::LEGACY; }
  int pixels_per_column() const { return rows_; }
  int columns_per_packet() const { return cols_; }
  int pixel_bytes() const { return pixel_bytes_; }
  int column_bytes() const { return column_bytes_; }
  std::size_t packet_bytes() const { return packet_bytes_; }
  const std::vector<FieldLayout>& fields() const { return fields_; }
  const FieldLayout* field(ChanField f) const;
  bool has_crc() const { return !legacy() && header_ == HeaderType::STANDARD; }
  // "RNG19_RFL8_SIG16_NIR16 128-channel"
  std::string describe() const;
  std::uint32_t max_frame_id() const { return header_ == HeaderType::FUSA && !legacy() ? 0xFFFFFFFFu : 0xFFFFu; }

  // Throws InputError("<source> packet <index>", ...) when the size or packet type is wrong.
  void validate(std::span<const std::uint8_t> packet, std::string_view source, std::uint64_t index) const;

  // --- accessors on a packet of packet_bytes() bytes ---------------------------------------
  std::uint16_t packet_type(const std::uint8_t* p) const;  // 1 for LEGACY (no header)
  std::uint32_t frame_id(const std::uint8_t* p) const;     // LEGACY: column 0's
  std::uint32_t init_id(const std::uint8_t* p) const;      // 0 for LEGACY
  std::uint64_t prod_sn(const std::uint8_t* p) const;      // 0 for LEGACY
  std::uint64_t crc(const std::uint8_t* p) const;          // stored CRC (has_crc() only)

  const std::uint8_t* column(const std::uint8_t* p, int c) const {
    return p + header_bytes_ + static_cast<std::size_t>(c) * column_bytes_;
  }
  std::uint8_t* column(std::uint8_t* p, int c) const {
    return p + header_bytes_ + static_cast<std::size_t>(c) * column_bytes_;
  }
  std::uint64_t col_timestamp(const std::uint8_t* col) const { return load<std::uint64_t>(col); }
  std::uint16_t col_measurement_id(const std::uint8_t* col) const { return load<std::uint16_t>(col + 8); }
  std::uint32_t col_status(const std::uint8_t* col) const;
  bool col_valid(const std::uint8_t* col) const {
    return legacy() ? col_status(col) == 0xFFFFFFFFu : (col_status(col) & 1u) != 0;
  }
  std::uint32_t col_encoder_count(const std::uint8_t* col) const { return legacy() ? load<std::uint32_t>(col + 12) : 0; }
  std::uint16_t col_frame_id(const std::uint8_t* col) const { return legacy() ? load<std::uint16_t>(col + 10) : 0; }
  const std::uint8_t* pixel(const std::uint8_t* col, int row) const {
    return col + col_header_bytes_ + static_cast<std::size_t>(row) * pixel_bytes_;
  }
  std::uint8_t* pixel(std::uint8_t* col, int row) const {
    return col + col_header_bytes_ + static_cast<std::size_t>(row) * pixel_bytes_;
  }
  static std::uint32_t field_value(const std::uint8_t* pixel, const FieldLayout& f) {
    std::uint32_t raw = 0;
    std::memcpy(&raw, pixel + f.byte_offset, static_cast<std::size_t>(f.load_bytes));
    return ((raw >> f.shift) & f.mask) << f.upshift;
  }

  template <typename T>
  static T load(const std::uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
  }

  // Layout constants (offsets inside packet / column).
  int header_bytes() const { return header_bytes_; }
  int column_header_bytes() const { return col_header_bytes_; }

 private:
  LidarProfile profile_ = LidarProfile::LEGACY;
  HeaderType header_ = HeaderType::STANDARD;
  int rows_ = 0, cols_ = 0;
  int pixel_bytes_ = 0, column_bytes_ = 0;
  int header_bytes_ = 0, col_header_bytes_ = 0, col_footer_bytes_ = 0, footer_bytes_ = 0;
  std::size_t packet_bytes_ = 0;
  std::vector<FieldLayout> fields_;
};

}  // namespace galibr::drivers::ouster
