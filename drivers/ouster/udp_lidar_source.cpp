#include "drivers/ouster/udp_lidar_source.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/ouster/destagger.hpp"
#include "rt/monotonic_time.hpp"

#include <limits>

namespace galibr::drivers {

std::unique_ptr<galibr::firmware::LidarSource> make_udp_lidar_source(const galibr::firmware::LidarSourceSpec& spec) {
  if (spec.scheme != "udp") throw InputError("--lidar " + spec.scheme, "not a udp source");
  if (spec.metadata_path.empty()) throw InputError("--lidar udp:", "needs --metadata (the sensor's lidar.json)");
  ouster::SensorInfo info = ouster::read_sensor_info(spec.metadata_path);
  ouster::UdpReceiverConfig cfg;
  cfg.bind_host = spec.host.empty() ? std::string("0.0.0.0") : spec.host;
  cfg.lidar_port = spec.port;
  return std::make_unique<ouster::UdpLidarSource>(std::move(info), cfg);
}

namespace ouster {

using galibr::firmware::PollResult;

UdpLidarSource::UdpLidarSource(SensorInfo info, UdpReceiverConfig config, LidarClockFeed* clock)
    : info_(std::move(info)), receiver_(info_, std::move(config)), assembler_(info_), clock_(clock) {}

std::string UdpLidarSource::describe() const {
  return "udp port " + std::to_string(receiver_.lidar_port()) + ", " + info_.prod_line + " " + info_.lidar_mode + " " +
         to_string(info_.udp_profile_lidar) + ", SO_RCVBUF granted " + std::to_string(receiver_.granted_rcvbuf_bytes()) +
         " of " + std::to_string(receiver_.requested_rcvbuf_bytes()) + " B asked";
}

void UdpLidarSource::open() {
  receiver_.open();
  lut_ = XyzLut(info_);
}

void UdpLidarSource::on_packet(const ReceivedPacket& packet) {
  if (packet.kind != PacketKind::Lidar) return;
  try {
    assembler_.add_packet({packet.data, packet.size}, "udp");
  } catch (const InputError&) {
    ++assembler_rejects_;  // e.g. CRC; the receiver already checked size/type/ids
    return;
  }
  last_rx_ns_ = packet.host_rx_ns;
  if (clock_ && packet.sensor_ns > 0) clock_->advance(packet.sensor_ns);
}

PollResult UdpLidarSource::poll(std::int64_t timeout_ns, galibr::LidarScan* scan, std::int64_t* host_arrival_ns) {
  const std::int64_t deadline = rt::monotonic_ns() + timeout_ns;
  for (;;) {
    if (auto frame = assembler_.take_frame()) {
      over_capacity_ += fill_lidar_scan(*frame, info_, lut_, *scan);
      assembler_.recycle(std::move(*frame));
      if (host_arrival_ns) *host_arrival_ns = last_rx_ns_;
      return PollResult::kData;
    }
    const std::int64_t left = deadline - rt::monotonic_ns();
    if (left <= 0) return PollResult::kNothing;
    receiver_.poll(left, *this);
  }
}

galibr::firmware::SourceCounters UdpLidarSource::counters() const {
  const UdpReceiverStats s = receiver_.stats();
  galibr::firmware::SourceCounters c;
  c.packets = s.datagrams;
  c.packets_dropped = s.lost_packets;
  c.bad_packets = s.bad_packets() + s.wrong_source + assembler_rejects_;
  c.items = assembler_.stats().frames;
  return c;
}

}  // namespace ouster
}  // namespace galibr::drivers
