#include "drivers/ouster/packet_format.hpp"

#include "drivers/io/input_error.hpp"

namespace galibr::drivers::ouster {

namespace {

struct BitField {
  ChanField field;
  int start, bits, upshift;
};

std::vector<BitField> bit_fields(LidarProfile profile) {
  using F = ChanField;
  switch (profile) {
    case LidarProfile::LEGACY:
      return {{F::RANGE, 0, 20, 0}, {F::FLAGS, 28, 4, 0}, {F::REFLECTIVITY, 32, 8, 0},
              {F::SIGNAL, 48, 16, 0}, {F::NEAR_IR, 64, 16, 0}};
    case LidarProfile::RNG19_RFL8_SIG16_NIR16:
      return {{F::RANGE, 0, 19, 0}, {F::FLAGS, 19, 5, 0}, {F::REFLECTIVITY, 32, 8, 0},
              {F::SIGNAL, 48, 16, 0}, {F::NEAR_IR, 64, 16, 0}, {F::WINDOW, 88, 8, 0}};
    case LidarProfile::RNG15_RFL8_NIR8:
      return {{F::RANGE, 0, 15, 3}, {F::FLAGS, 15, 1, 0}, {F::REFLECTIVITY, 16, 8, 0},
              {F::NEAR_IR, 24, 8, 4}};
    case LidarProfile::RNG19_RFL8_SIG16_NIR16_DUAL:
      return {{F::RANGE, 0, 19, 0},   {F::FLAGS, 19, 5, 0},   {F::REFLECTIVITY, 24, 8, 0},
              {F::RANGE2, 32, 19, 0}, {F::FLAGS2, 51, 5, 0},  {F::REFLECTIVITY2, 56, 8, 0},
              {F::SIGNAL, 64, 16, 0}, {F::SIGNAL2, 80, 16, 0}, {F::NEAR_IR, 96, 16, 0},
              {F::WINDOW, 120, 8, 0}};
    case LidarProfile::RNG15_RFL8_NIR8_DUAL:
    case LidarProfile::FUSA_RNG15_RFL8_NIR8_DUAL:
      return {{F::RANGE, 0, 15, 3},   {F::FLAGS, 15, 1, 0},  {F::REFLECTIVITY, 16, 8, 0},
              {F::NEAR_IR, 24, 8, 4}, {F::RANGE2, 32, 15, 3}, {F::FLAGS2, 47, 1, 0},
              {F::REFLECTIVITY2, 48, 8, 0}, {F::WINDOW, 56, 8, 0}};
  }
  return {};
}

int pixel_bytes_of(LidarProfile profile) {
  switch (profile) {
    case LidarProfile::LEGACY:
    case LidarProfile::RNG19_RFL8_SIG16_NIR16: return 12;
    case LidarProfile::RNG15_RFL8_NIR8: return 4;
    case LidarProfile::RNG19_RFL8_SIG16_NIR16_DUAL: return 16;
    case LidarProfile::RNG15_RFL8_NIR8_DUAL:
    case LidarProfile::FUSA_RNG15_RFL8_NIR8_DUAL: return 8;
  }
  return 0;
}

}  // namespace

int FieldLayout::bits() const {
  int b = 0;
  for (std::uint32_t m = mask; m; m >>= 1) ++b;
  return b;
}

PacketFormat::PacketFormat(const SensorInfo& info)
    : PacketFormat(info.udp_profile_lidar, info.header_type, info.pixels_per_column, info.columns_per_packet) {}

PacketFormat::PacketFormat(LidarProfile profile, HeaderType header, int pixels_per_column, int columns_per_packet)
    : profile_(profile), header_(header), rows_(pixels_per_column), cols_(columns_per_packet) {
  pixel_bytes_ = pixel_bytes_of(profile);
  if (legacy()) {
    header_bytes_ = 0;
    col_header_bytes_ = 16;
    col_footer_bytes_ = 4;
    footer_bytes_ = 0;
  } else {
    header_bytes_ = 32;
    col_header_bytes_ = 12;
    col_footer_bytes_ = 0;
    footer_bytes_ = 32;
  }
  column_bytes_ = col_header_bytes_ + rows_ * pixel_bytes_ + col_footer_bytes_;
  packet_bytes_ = static_cast<std::size_t>(header_bytes_) + static_cast<std::size_t>(cols_) * column_bytes_ +
                  static_cast<std::size_t>(footer_bytes_);
  for (const BitField& b : bit_fields(profile)) {
    FieldLayout f;
    f.field = b.field;
    f.byte_offset = b.start / 8;
    f.shift = b.start % 8;
    const int span = f.shift + b.bits;
    f.load_bytes = span <= 8 ? 1 : span <= 16 ? 2 : 4;
    f.mask = b.bits == 32 ? 0xFFFFFFFFu : ((1u << b.bits) - 1u);
    f.upshift = b.upshift;
    fields_.push_back(f);
  }
}

const FieldLayout* PacketFormat::field(ChanField f) const {
  for (const auto& l : fields_)
    if (l.field == f) return &l;
  return nullptr;
}

std::string PacketFormat::describe() const {
  std::string s = std::string(to_string(profile_)) + " " + std::to_string(rows_) + "-channel";
  if (!legacy() && header_ == HeaderType::FUSA) s += " (FUSA header)";
  return s;
}

void PacketFormat::validate(std::span<const std::uint8_t> packet, std::string_view source,
                            std::uint64_t index) const {
  auto where = [&] { return std::string(source) + " packet " + std::to_string(index); };
  if (packet.size() != packet_bytes_)
    throw InputError(where(), std::to_string(packet.size()) + " bytes, expected " +
                                  std::to_string(packet_bytes_) + " for " + describe());
  if (!legacy()) {
    const std::uint16_t type = packet_type(packet.data());
    if (type != 1)
      throw InputError(where(), "packet_type " + std::to_string(type) + ", expected 1 (lidar) for " + describe());
  }
}

std::uint16_t PacketFormat::packet_type(const std::uint8_t* p) const {
  if (legacy()) return 1;
  return header_ == HeaderType::FUSA ? p[0] : load<std::uint16_t>(p);
}

std::uint32_t PacketFormat::frame_id(const std::uint8_t* p) const {
  if (legacy()) return load<std::uint16_t>(p + 10);
  return header_ == HeaderType::FUSA ? load<std::uint32_t>(p + 4) : load<std::uint16_t>(p + 2);
}

std::uint32_t PacketFormat::init_id(const std::uint8_t* p) const {
  if (legacy()) return 0;
  const std::uint8_t* b = header_ == HeaderType::FUSA ? p + 1 : p + 4;
  return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
         static_cast<std::uint32_t>(b[2]) << 16;
}

std::uint64_t PacketFormat::prod_sn(const std::uint8_t* p) const {
  if (legacy()) return 0;
  const std::uint8_t* b = header_ == HeaderType::FUSA ? p + 11 : p + 7;
  std::uint64_t v = 0;
  for (int i = 4; i >= 0; --i) v = v << 8 | b[i];
  return v;
}

std::uint64_t PacketFormat::crc(const std::uint8_t* p) const { return load<std::uint64_t>(p + packet_bytes_ - 8); }

std::uint32_t PacketFormat::col_status(const std::uint8_t* col) const {
  if (legacy()) return load<std::uint32_t>(col + col_header_bytes_ + rows_ * pixel_bytes_);
  return load<std::uint16_t>(col + 10);
}

}  // namespace galibr::drivers::ouster
