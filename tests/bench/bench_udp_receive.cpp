// UDP receive throughput of the live Ouster receiver on loopback: each iteration sends a burst of
// OS0-128 RNG19 packets (24 832 B, 1024x10) from one socket and drains them through
// OusterUdpReceiver::poll (recvmmsg batch + validation + loss tracking). The time covers the send
// AND the receive in one thread, so it is a lower bound of the receiver's own rate.
// Sensor rate for comparison: 640 packets/s (1024x10), 1280 packets/s (2048x10 / 1024x20).
#include "drivers/net/udp_socket.hpp"
#include "drivers/ouster/lidar_packet_encoder.hpp"
#include "drivers/ouster/udp_receiver.hpp"

#include <benchmark/benchmark.h>

namespace ou = galibr::drivers::ouster;
namespace net = galibr::drivers::net;

namespace {

ou::SensorInfo bench_info() {
  ou::SensorInfo info;
  info.prod_line = "OS-0-128";
  info.columns_per_frame = 1024;
  info.columns_per_packet = 16;
  info.pixels_per_column = 128;
  info.column_window = {0, 1023};
  info.udp_profile_lidar = ou::LidarProfile::RNG19_RFL8_SIG16_NIR16;
  info.lidar_mode = "1024x10";
  for (int r = 0; r < 128; ++r) {
    info.pixel_shift_by_row.push_back(0);
    info.beam_altitude_angles.push_back(45.0 - r * 90.0 / 127);
    info.beam_azimuth_angles.push_back(0);
  }
  return info;
}

struct NullSink : ou::PacketSink {
  std::uint64_t n = 0;
  void on_packet(const ou::ReceivedPacket&) override { ++n; }
};

void BM_UdpReceiveOs0128(benchmark::State& state) {
  const auto burst = static_cast<std::size_t>(state.range(0));
  const ou::SensorInfo info = bench_info();
  ou::LidarFrame frame = ou::make_frame(info);
  for (int m = 0; m < 1024; ++m) frame.timestamp[static_cast<std::size_t>(m)] = 1'000'000'000ULL + m * 97'656ULL;
  const auto packets = ou::encode_lidar_packets(info, frame);
  ou::UdpReceiverConfig cfg;
  cfg.bind_host = "127.0.0.1";
  cfg.lidar_port = 0;
  cfg.rcvbuf_bytes = 8 << 20;
  ou::OusterUdpReceiver rx(info, cfg);
  rx.open();
  net::UdpSocket tx = net::UdpSocket::sender(4 << 20);
  const net::Endpoint to{0x7F000001, static_cast<std::uint16_t>(rx.lidar_port())};
  NullSink sink;
  std::size_t next = 0;
  std::uint64_t sent = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < burst; ++i) {
      const auto& p = packets[next];
      next = (next + 1) % packets.size();
      if (tx.send_to(to, p.data(), p.size())) ++sent;
    }
    while (sink.n < sent && rx.poll(100'000'000, sink) > 0) {
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(sink.n));
  state.SetBytesProcessed(static_cast<std::int64_t>(sink.n * packets[0].size()));
  const auto s = rx.stats();
  state.counters["lost"] = static_cast<double>(s.lost_packets);
  state.counters["bad"] = static_cast<double>(s.bad_packets());
  state.counters["rcvbuf_granted"] = rx.granted_rcvbuf_bytes();
}
BENCHMARK(BM_UdpReceiveOs0128)->Arg(16)->Arg(64)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
