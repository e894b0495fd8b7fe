#include "drivers/ouster/scan_assembler.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/ouster/crc64.hpp"
#include "drivers/ouster/lidar_packet_decoder.hpp"
#include "drivers/ouster/packet_window.hpp"

#include <sstream>
#include <string>

namespace galibr::drivers::ouster {

namespace {
// Signed difference a - b of two frame ids on a ring of size max + 1.
std::int64_t frame_id_difference(std::uint32_t a, std::uint32_t b, std::uint32_t max) {
  const std::uint64_t ring = static_cast<std::uint64_t>(max) + 1;
  std::uint64_t d = (static_cast<std::uint64_t>(a) + ring - b) % ring;
  return d > ring / 2 ? static_cast<std::int64_t>(d) - static_cast<std::int64_t>(ring) : static_cast<std::int64_t>(d);
}

std::string hex(std::uint64_t v) {
  std::ostringstream ss;
  ss << "0x" << std::hex << v;
  return ss.str();
}
}  // namespace

ScanAssembler::ScanAssembler(const SensorInfo& info, AssemblerConfig config)
    : info_(info), config_(config), format_(info) {
  if (!info.prod_sn.empty() && info.prod_sn.find_first_not_of("0123456789") == std::string::npos)
    expected_sn_ = std::stoull(info.prod_sn);
  packets_per_frame_ = static_cast<std::uint32_t>(packets_covering_window(info).size());
}

LidarFrame ScanAssembler::fresh_frame() {
  if (!spare_.empty()) {
    LidarFrame f = std::move(spare_.back());
    spare_.pop_back();
    clear_frame(f);
    return f;
  }
  return make_frame(info_);
}

void ScanAssembler::recycle(LidarFrame&& frame) {
  if (frame.rows == info_.pixels_per_column && frame.columns == info_.columns_per_frame && spare_.size() < 4)
    spare_.push_back(std::move(frame));
}

void ScanAssembler::add_packet(std::span<const std::uint8_t> packet, std::string_view source, std::uint64_t index) {
  format_.validate(packet, source, index);
  const std::uint8_t* p = packet.data();
  auto where = [&] { return std::string(source) + " packet " + std::to_string(index); };
  if (!format_.legacy()) {
    if (config_.check_init_id && info_.init_id != 0 && format_.init_id(p) != info_.init_id)
      throw InputError(where(), "init_id " + std::to_string(format_.init_id(p)) +
                                    ", expected the metadata's initialization_id " + std::to_string(info_.init_id) +
                                    " (packets from another sensor start-up than the metadata)");
    if (config_.check_prod_sn && expected_sn_ != 0 && format_.prod_sn(p) != expected_sn_)
      throw InputError(where(), "prod_sn " + std::to_string(format_.prod_sn(p)) + ", expected the metadata's " +
                                    std::to_string(expected_sn_));
    if (config_.check_crc && format_.has_crc()) {
      const std::uint64_t want = crc64_xz(p, packet.size() - 8);
      if (format_.crc(p) != want)
        throw InputError(where(), "CRC-64 " + hex(format_.crc(p)) + ", computed " + hex(want));
    }
  }
  const std::uint32_t id = format_.frame_id(p);
  if (have_last_) {
    const std::int64_t d = frame_id_difference(id, last_frame_id_, format_.max_frame_id());
    if (d < 0 || (d == 0 && !have_current_)) {
      ++stats_.late_packets;
      return;
    }
    if (d > 0 && have_current_) finish_current();
  }
  if (!have_current_) {
    current_ = fresh_frame();
    current_.frame_id = id;
    current_.packets_expected = packets_per_frame_;
    have_current_ = true;
  }
  have_last_ = true;
  last_frame_id_ = id;
  ++stats_.packets;
  current_.columns_valid += static_cast<std::uint32_t>(decode_lidar_packet(format_, p, current_));
  ++current_.packets_received;
  if (current_.packets_received >= current_.packets_expected) finish_current();
}

void ScanAssembler::finish_current() {
  if (!have_current_) return;
  have_current_ = false;
  ++stats_.frames;
  stats_.missing_packets += current_.missing_packets();
  ready_.push_back(std::move(current_));
}

void ScanAssembler::flush() { finish_current(); }

std::optional<LidarFrame> ScanAssembler::take_frame() {
  if (ready_.empty()) return std::nullopt;
  LidarFrame f = std::move(ready_.front());
  ready_.pop_front();
  return f;
}

}  // namespace galibr::drivers::ouster
