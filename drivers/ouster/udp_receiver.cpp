#include "drivers/ouster/udp_receiver.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/ouster/imu_packet.hpp"
#include "rt/monotonic_time.hpp"

#include <poll.h>

#include <algorithm>
#include <cerrno>

namespace galibr::drivers::ouster {

OusterUdpReceiver::OusterUdpReceiver(const SensorInfo& info, UdpReceiverConfig config)
    : info_(info),
      config_(std::move(config)),
      format_(info),
      imu_bytes_(ImuPacketDecoder(info).packet_bytes()),
      batch_(static_cast<std::size_t>(std::max(1, config_.batch))),
      loss_(info, format_.max_frame_id()) {
  expected_init_id_ = config_.check_init_id ? info.init_id : 0;
  if (config_.check_prod_sn && !info.prod_sn.empty() &&
      info.prod_sn.find_first_not_of("0123456789") == std::string::npos && info.prod_sn.size() < 20)
    expected_sn_ = std::stoull(info.prod_sn);
  if (!config_.sensor_host.empty()) {
    filter_source_ = true;
    sensor_addr_ = net::parse_ipv4(config_.sensor_host, "sensor address");
  }
}

void OusterUdpReceiver::open() {
  const std::uint32_t bind_addr = net::parse_ipv4(config_.bind_host, "bind address");
  lidar_ = net::UdpSocket::bind({bind_addr, static_cast<std::uint16_t>(config_.lidar_port)}, config_.rcvbuf_bytes);
  lidar_port_ = lidar_.local_endpoint().port;
  if (config_.imu_port >= 0) {
    imu_ = net::UdpSocket::bind({bind_addr, static_cast<std::uint16_t>(config_.imu_port)}, 1 << 20);
    imu_port_ = imu_.local_endpoint().port;
  }
}

void OusterUdpReceiver::close() {
  lidar_.close();
  imu_.close();
}

bool OusterUdpReceiver::source_ok(const net::ReceivedDatagram& d) {
  if (filter_source_ && d.source.address != sensor_addr_) {
    wrong_source_.add();
    return false;
  }
  return true;
}

void OusterUdpReceiver::handle_lidar(const net::ReceivedDatagram& d, std::int64_t rx_ns, PacketSink& sink,
                                     int& delivered) {
  if (!source_ok(d)) return;
  if (d.truncated || d.size != format_.packet_bytes()) {
    size_errors_.add();
    return;
  }
  const std::uint8_t* p = d.data;
  if (!format_.legacy()) {
    if (format_.packet_type(p) != 1) {
      type_errors_.add();
      return;
    }
    if (expected_init_id_ != 0 && format_.init_id(p) != expected_init_id_) {
      init_mismatch_.add();
      return;
    }
    if (expected_sn_ != 0 && format_.prod_sn(p) != expected_sn_) {
      sn_mismatch_.add();
      return;
    }
  }
  ReceivedPacket out;
  out.kind = PacketKind::Lidar;
  out.data = p;
  out.size = d.size;
  out.host_rx_ns = rx_ns;
  out.frame_id = format_.frame_id(p);
  // Loss tracking and clock offset from the first valid column (columns outside an azimuth
  // window are sent with the valid bit clear).
  const int cpp = format_.columns_per_packet();
  for (int c = 0; c < cpp; ++c) {
    const std::uint8_t* col = format_.column(p, c);
    if (!format_.col_valid(col)) continue;
    const int m = format_.col_measurement_id(col);
    out.sensor_ns = static_cast<std::int64_t>(format_.col_timestamp(col));
    const std::uint64_t oo_before = loss_.out_of_order();
    lost_.add(loss_.observe(out.frame_id, ((m - c) / cpp) * cpp));
    if (loss_.out_of_order() != oo_before) out_of_order_.add();
    frames_.set(loss_.frames());
    resyncs_.set(loss_.resyncs());
    clock_.observe(out.sensor_ns, rx_ns);
    break;
  }
  lidar_ok_.add();
  ++delivered;
  sink.on_packet(out);
}

void OusterUdpReceiver::handle_imu(const net::ReceivedDatagram& d, std::int64_t rx_ns, PacketSink& sink,
                                   int& delivered) {
  if (!source_ok(d)) return;
  if (d.truncated || d.size != imu_bytes_) {
    size_errors_.add();
    return;
  }
  if (imu_bytes_ != 48) {  // non-legacy IMU packets share the lidar packet header
    const std::uint8_t* p = d.data;
    if (PacketFormat::load<std::uint16_t>(p) != 2 && (p[0] != 2 || format_.header_type() != HeaderType::FUSA)) {
      type_errors_.add();
      return;
    }
  }
  ReceivedPacket out;
  out.kind = PacketKind::Imu;
  out.data = d.data;
  out.size = d.size;
  out.host_rx_ns = rx_ns;
  imu_ok_.add();
  ++delivered;
  sink.on_packet(out);
}

int OusterUdpReceiver::poll(std::int64_t timeout_ns, PacketSink& sink) {
  if (!lidar_.is_open()) return 0;
  pollfd fds[2] = {{lidar_.fd(), POLLIN, 0}, {imu_.fd(), POLLIN, 0}};
  const nfds_t n = imu_.is_open() ? 2 : 1;
  const int timeout_ms = timeout_ns <= 0 ? 0 : static_cast<int>((timeout_ns + 999'999) / 1'000'000);
  const int pr = ::poll(fds, n, timeout_ms);
  if (pr <= 0) {
    if (pr < 0 && errno != EINTR) socket_errors_.add();
    return 0;
  }
  int delivered = 0;
  for (nfds_t i = 0; i < n; ++i) {
    if (!(fds[i].revents & POLLIN)) continue;
    const int got = batch_.receive(fds[i].fd);
    if (got < 0) {
      socket_errors_.add();
      continue;
    }
    const std::int64_t rx_ns = rt::monotonic_ns();
    datagrams_.add(static_cast<std::uint64_t>(got));
    for (int k = 0; k < got; ++k) {
      const net::ReceivedDatagram& d = batch_[static_cast<std::size_t>(k)];
      if (i == 0) handle_lidar(d, rx_ns, sink, delivered);
      else handle_imu(d, rx_ns, sink, delivered);
    }
  }
  return delivered;
}

UdpReceiverStats OusterUdpReceiver::stats() const {
  UdpReceiverStats s;
  s.datagrams = datagrams_.get();
  s.lidar_packets = lidar_ok_.get();
  s.imu_packets = imu_ok_.get();
  s.size_errors = size_errors_.get();
  s.type_errors = type_errors_.get();
  s.init_id_mismatch = init_mismatch_.get();
  s.prod_sn_mismatch = sn_mismatch_.get();
  s.wrong_source = wrong_source_.get();
  s.lost_packets = lost_.get();
  s.out_of_order = out_of_order_.get();
  s.frames = frames_.get();
  s.resyncs = resyncs_.get();
  s.socket_errors = socket_errors_.get();
  return s;
}

}  // namespace galibr::drivers::ouster
