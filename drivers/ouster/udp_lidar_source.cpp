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

std::size_t fill_lidar_scan(const LidarFrame& frame, const SensorInfo& info, const XyzLut& lut, galibr::LidarScan& scan) {
  const int h = frame.rows, w = frame.columns;
  scan.points.clear();
  scan.frame_id = frame.frame_id;
  scan.rings = h;
  scan.columns = w;
  scan.missing_packets = frame.missing_packets();
  scan.stamp_ns = 0;
  std::uint64_t first = std::numeric_limits<std::uint64_t>::max();
  for (int m = 0; m < w; ++m)
    if (frame.status[static_cast<std::size_t>(m)] != 0 && frame.timestamp[static_cast<std::size_t>(m)] < first)
      first = frame.timestamp[static_cast<std::size_t>(m)];
  if (first == std::numeric_limits<std::uint64_t>::max()) return 0;
  scan.stamp_ns = static_cast<std::int64_t>(first);
  const auto& refl = frame.reflectivity;
  std::size_t dropped = 0;
  for (int u = 0; u < h; ++u) {
    const int shift = info.pixel_shift_by_row[static_cast<std::size_t>(u)];
    for (int m = 0; m < w; ++m) {
      if (frame.status[static_cast<std::size_t>(m)] == 0) continue;
      const std::size_t i = static_cast<std::size_t>(u) * static_cast<std::size_t>(w) + static_cast<std::size_t>(m);
      const std::uint32_t r = frame.range[i];
      if (r == 0) continue;
      if (scan.points.size() == scan.points.capacity()) {
        ++dropped;
        continue;
      }
      const Eigen::Vector3f p = lut.point(u, m, r);
      galibr::LidarPoint pt;
      pt.x = p.x();
      pt.y = p.y();
      pt.z = p.z();
      pt.intensity = !refl.empty() ? static_cast<float>(refl[i])
                     : !frame.signal.empty() ? static_cast<float>(frame.signal[i]) : 0.0f;
      pt.time_s = static_cast<float>(static_cast<double>(frame.timestamp[static_cast<std::size_t>(m)] - first) * 1e-9);
      pt.ring = static_cast<std::uint16_t>(u);
      pt.column = static_cast<std::uint16_t>(destaggered_column(m, shift, w));
      scan.points.push_back(pt);
    }
  }
  return dropped;
}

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
