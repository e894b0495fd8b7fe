#include "drivers/ouster/lidar_packet_encoder.hpp"

#include "drivers/ouster/crc64.hpp"
#include "drivers/ouster/field_access.hpp"
#include "drivers/ouster/packet_format.hpp"
#include "drivers/ouster/packet_window.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace galibr::drivers::ouster {

namespace {

template <typename T>
void store(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

std::uint64_t serial_number(const std::string& sn) {
  if (sn.empty() || sn.find_first_not_of("0123456789") != std::string::npos) return 0;
  return std::stoull(sn) & 0xFFFFFFFFFFULL;
}

void write_header(const PacketFormat& fmt, const SensorInfo& info, std::uint32_t frame_id, std::uint8_t* p) {
  if (fmt.legacy()) return;
  const std::uint64_t sn = serial_number(info.prod_sn);
  std::uint8_t* id = nullptr;
  std::uint8_t* snp = nullptr;
  if (fmt.header_type() == HeaderType::FUSA) {
    p[0] = 1;
    id = p + 1;
    store<std::uint32_t>(p + 4, frame_id);
    snp = p + 11;
  } else {
    store<std::uint16_t>(p, 1);
    store<std::uint16_t>(p + 2, static_cast<std::uint16_t>(frame_id));
    id = p + 4;
    snp = p + 7;
  }
  for (int i = 0; i < 3; ++i) id[i] = static_cast<std::uint8_t>(info.init_id >> (8 * i));
  for (int i = 0; i < 5; ++i) snp[i] = static_cast<std::uint8_t>(sn >> (8 * i));
}

void put_field(std::uint8_t* pixel, const FieldLayout& f, std::uint32_t value, bool quantize, int row, int col) {
  std::uint32_t wire = value >> f.upshift;
  if (quantize) {
    if (wire > f.mask) wire = f.mask;
  } else if (wire > f.mask || (wire << f.upshift) != value) {
    throw std::invalid_argument(std::string("encode_lidar_packets: ") + to_string(f.field) + " value " +
                                std::to_string(value) + " at row " + std::to_string(row) + ", column " +
                                std::to_string(col) + " is not representable (" + std::to_string(f.bits()) +
                                " bits, upshift " + std::to_string(f.upshift) + ")");
  }
  std::uint32_t raw = 0;
  std::memcpy(&raw, pixel + f.byte_offset, static_cast<std::size_t>(f.load_bytes));
  raw = (raw & ~(f.mask << f.shift)) | (wire << f.shift);
  std::memcpy(pixel + f.byte_offset, &raw, static_cast<std::size_t>(f.load_bytes));
}

}  // namespace

std::vector<std::vector<std::uint8_t>> encode_lidar_packets(const SensorInfo& info, const LidarFrame& frame,
                                                            const EncodeConfig& config) {
  const PacketFormat fmt(info);
  const int h = info.pixels_per_column, w = info.columns_per_frame, c_per = info.columns_per_packet;
  if (frame.rows != h || frame.columns != w || frame.timestamp.size() != static_cast<std::size_t>(w))
    throw std::invalid_argument("encode_lidar_packets: frame is " + std::to_string(frame.rows) + "x" +
                                std::to_string(frame.columns) + ", metadata says " + std::to_string(h) + "x" +
                                std::to_string(w));
  LidarFrame& src = const_cast<LidarFrame&>(frame);  // read only; field_storage is non-const
  struct Src {
    const FieldLayout* layout;
    FieldStorage storage;
  };
  std::vector<Src> fields;
  for (const FieldLayout& l : fmt.fields()) {
    const FieldStorage s = field_storage(src, l.field);
    if (s.data && src.has(l.field)) fields.push_back({&l, s});
  }
  const auto first_packets = packets_covering_window(info);
  std::vector<std::vector<std::uint8_t>> packets;
  packets.reserve(first_packets.size());
  for (const int first : first_packets) {
    std::vector<std::uint8_t> pkt(fmt.packet_bytes(), 0);
    write_header(fmt, info, frame.frame_id, pkt.data());
    for (int c = 0; c < c_per; ++c) {
      const int m = first + c;
      if (m >= w) break;
      std::uint8_t* col = fmt.column(pkt.data(), c);
      bool valid = column_in_window(info, m);
      if (config.use_frame_status) valid = valid && (fmt.legacy() ? frame.status[m] == 0xFFFFFFFFu : (frame.status[m] & 1u));
      if (!valid) continue;  // an all-zero column: invalid status, like the sensor outside its window
      store<std::uint64_t>(col, frame.timestamp[m]);
      store<std::uint16_t>(col + 8, static_cast<std::uint16_t>(m));
      if (fmt.legacy()) {
        store<std::uint16_t>(col + 10, static_cast<std::uint16_t>(frame.frame_id));
        store<std::uint32_t>(col + 12, static_cast<std::uint32_t>(static_cast<std::uint64_t>(m) * 90112u / w));
        store<std::uint32_t>(col + fmt.column_header_bytes() + h * fmt.pixel_bytes(), 0xFFFFFFFFu);
      } else {
        store<std::uint16_t>(col + 10, 1);
      }
      for (const Src& f : fields) {
        for (int row = 0; row < h; ++row) {
          const std::size_t i = static_cast<std::size_t>(row) * w + m;
          put_field(fmt.pixel(col, row), *f.layout, read_elem(f.storage, i), config.quantize, row, m);
        }
      }
    }
    if (fmt.has_crc() && config.write_crc) {
      const std::uint64_t crc = crc64_xz(pkt.data(), pkt.size() - 8);
      store<std::uint64_t>(pkt.data() + pkt.size() - 8, crc);
    }
    packets.push_back(std::move(pkt));
  }
  return packets;
}

}  // namespace galibr::drivers::ouster
