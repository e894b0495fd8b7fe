// Live Ouster UDP receiver on loopback: validation, loss counting, source filter, IMU port,
// receive buffer sizing and no allocation after start-up.
#include "drivers/io/input_error.hpp"
#include "drivers/net/udp_endpoint.hpp"
#include "drivers/net/udp_socket.hpp"
#include "drivers/ouster/udp_receiver.hpp"
#include "tests/alloc_counter.hpp"
#include "tests/drivers/test_udp_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>

namespace ou = galibr::drivers::ouster;
namespace net = galibr::drivers::net;

namespace {

constexpr std::uint32_t kLoopback = 0x7F000001;

struct CountingSink : ou::PacketSink {
  std::uint64_t lidar = 0, imu = 0;
  std::set<std::uint32_t> frame_ids;
  std::int64_t last_sensor_ns = 0;
  void on_packet(const ou::ReceivedPacket& p) override {
    if (p.kind == ou::PacketKind::Lidar) {
      ++lidar;
      last_sensor_ns = p.sensor_ns;
      if (frame_ids.size() < 64) frame_ids.insert(p.frame_id);
    } else {
      ++imu;
    }
  }
};

struct NullSink : ou::PacketSink {
  std::uint64_t n = 0;
  void on_packet(const ou::ReceivedPacket&) override { ++n; }
};

ou::UdpReceiverConfig loopback_config() {
  ou::UdpReceiverConfig c;
  c.bind_host = "127.0.0.1";
  c.lidar_port = 0;
  c.rcvbuf_bytes = 4 << 20;
  return c;
}

// Sends `packets` in chunks and polls after each chunk so the socket buffer never overflows.
void send_and_drain(const net::UdpSocket& tx, const net::Endpoint& to,
                    const std::vector<std::vector<std::uint8_t>>& packets, ou::OusterUdpReceiver& rx,
                    ou::PacketSink& sink, std::size_t chunk = 32) {
  for (std::size_t i = 0; i < packets.size(); ++i) {
    ASSERT_TRUE(tx.send_to(to, packets[i].data(), packets[i].size())) << "send " << i;
    if ((i + 1) % chunk == 0 || i + 1 == packets.size()) {
      while (rx.poll(50'000'000, sink) > 0) {
      }
    }
  }
}

}  // namespace

TEST(UdpEndpoint, ParsesHostPortAndRejectsGarbage) {
  const net::Endpoint e = net::parse_endpoint("udp:127.0.0.1:7502");
  EXPECT_EQ(e.address, kLoopback);
  EXPECT_EQ(e.port, 7502);
  EXPECT_EQ(net::to_string(e), "127.0.0.1:7502");
  EXPECT_EQ(net::parse_endpoint("localhost:1").address, kLoopback);
  EXPECT_THROW(net::parse_endpoint("127.0.0.1"), galibr::drivers::InputError);
  EXPECT_THROW(net::parse_endpoint("127.0.0.1:70000"), galibr::drivers::InputError);
  EXPECT_THROW(net::parse_endpoint("sensor.local:7502"), galibr::drivers::InputError);
  EXPECT_THROW(net::parse_endpoint("1.2.3.4:x"), galibr::drivers::InputError);
}

TEST(UdpSocket, ReportsTheReceiveBufferTheKernelGranted) {
  long rmem_max = 0;
  std::ifstream("/proc/sys/net/core/rmem_max") >> rmem_max;
  if (rmem_max < (1 << 20)) GTEST_SKIP() << "net.core.rmem_max = " << rmem_max << " < 1 MiB";
  net::UdpSocket s = net::UdpSocket::bind({kLoopback, 0}, 1 << 20);
  EXPECT_EQ(s.requested_rcvbuf_bytes(), 1 << 20);
  // Linux doubles the value for bookkeeping and reports the doubled size.
  EXPECT_GE(s.granted_rcvbuf_bytes(), 1 << 20);
  EXPECT_GT(s.local_endpoint().port, 0);
  // Asking above rmem_max is capped at it, unless CAP_NET_ADMIN allows SO_RCVBUFFORCE.
  const int ask = static_cast<int>(std::min<long>(2 * rmem_max, 256L << 20));
  net::UdpSocket big = net::UdpSocket::bind({kLoopback, 0}, ask);
  if (big.rcvbuf_forced()) EXPECT_EQ(big.granted_rcvbuf_bytes(), 2 * ask);
  else EXPECT_EQ(big.granted_rcvbuf_bytes(), 2 * rmem_max);
}

TEST(UdpSocket, BindingAPortInUseIsAClearError) {
  net::UdpSocket a = net::UdpSocket::bind({kLoopback, 0});
  // SO_REUSEADDR does not allow two unicast UDP sockets on one port unless both set REUSEPORT.
  try {
    net::UdpSocket b = net::UdpSocket::bind({kLoopback, a.local_endpoint().port});
    (void)b;
    FAIL() << "a second receiver could bind the same port";
  } catch (const galibr::drivers::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bind()"), std::string::npos);
  }
}

TEST(OusterUdpReceiver, ReceivesTwoFramesOnLoopbackWithoutLoss) {
  const ou::SensorInfo info = galibr::test::udp_test_info();
  ou::OusterUdpReceiver rx(info, loopback_config());
  rx.open();
  ASSERT_GT(rx.lidar_port(), 0);
  const auto packets = galibr::test::udp_test_packets(info, 2, 7);
  ASSERT_EQ(packets.size(), 128u);
  ASSERT_EQ(packets[0].size(), rx.format().packet_bytes());
  net::UdpSocket tx = net::UdpSocket::sender();
  CountingSink sink;
  send_and_drain(tx, {kLoopback, static_cast<std::uint16_t>(rx.lidar_port())}, packets, rx, sink);
  const ou::UdpReceiverStats s = rx.stats();
  EXPECT_EQ(sink.lidar, 128u);
  EXPECT_EQ(s.lidar_packets, 128u);
  EXPECT_EQ(s.lost_packets, 0u);
  EXPECT_EQ(s.bad_packets(), 0u);
  EXPECT_EQ(s.frames, 2u);
  EXPECT_EQ(sink.frame_ids, (std::set<std::uint32_t>{7, 8}));
  EXPECT_TRUE(rx.clock_offset().valid());
}

TEST(OusterUdpReceiver, CountsPacketsMissingInsideAndAcrossFrames) {
  const ou::SensorInfo info = galibr::test::udp_test_info();
  ou::OusterUdpReceiver rx(info, loopback_config());
  rx.open();
  auto all = galibr::test::udp_test_packets(info, 4, 65534);  // frame ids 65534, 65535, 0, 1 (wrap)
  std::vector<std::vector<std::uint8_t>> sent;
  std::uint64_t withheld = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const bool drop = i == 5 || i == 6 || (i >= 60 && i < 70) || (i >= 128 + 64 - 1 && i < 128 + 64 + 1);
    if (drop) ++withheld;
    else sent.push_back(all[i]);
  }
  net::UdpSocket tx = net::UdpSocket::sender();
  CountingSink sink;
  send_and_drain(tx, {kLoopback, static_cast<std::uint16_t>(rx.lidar_port())}, sent, rx, sink);
  const ou::UdpReceiverStats s = rx.stats();
  EXPECT_EQ(s.lidar_packets, sent.size());
  EXPECT_EQ(s.lost_packets, withheld) << "2 inside the first frame, 10 across frames 1/2, 2 across frames 3/4 (ids wrap 65535->0)";
  EXPECT_EQ(s.frames, 4u);
  EXPECT_EQ(s.resyncs, 0u);
}

TEST(OusterUdpReceiver, RejectsBadPacketsWithCountersAndKeepsTheGoodOnes) {
  ou::SensorInfo info = galibr::test::udp_test_info();
  auto good = galibr::test::udp_test_packets(info, 1, 3);
  ou::SensorInfo other = info;
  other.init_id = 777;
  auto wrong_init = galibr::test::udp_test_packets(other, 1, 3);
  other = info;
  other.prod_sn = "1234";
  auto wrong_sn = galibr::test::udp_test_packets(other, 1, 3);

  ou::OusterUdpReceiver rx(info, loopback_config());
  rx.open();
  const net::Endpoint to{kLoopback, static_cast<std::uint16_t>(rx.lidar_port())};
  net::UdpSocket tx = net::UdpSocket::sender();
  std::vector<std::vector<std::uint8_t>> mix;
  mix.push_back(std::vector<std::uint8_t>(good[0].begin(), good[0].end() - 1));  // one byte short
  mix.push_back(std::vector<std::uint8_t>(100, 0));                              // tiny
  std::vector<std::uint8_t> imu_type = good[1];
  imu_type[0] = 2;  // packet_type = IMU on the lidar port
  mix.push_back(imu_type);
  mix.push_back(wrong_init[2]);
  mix.push_back(wrong_sn[3]);
  for (int i = 0; i < 10; ++i) mix.push_back(good[static_cast<std::size_t>(i)]);
  CountingSink sink;
  send_and_drain(tx, to, mix, rx, sink);
  const ou::UdpReceiverStats s = rx.stats();
  EXPECT_EQ(s.datagrams, mix.size());
  EXPECT_EQ(s.size_errors, 2u);
  EXPECT_EQ(s.type_errors, 1u);
  EXPECT_EQ(s.init_id_mismatch, 1u);
  EXPECT_EQ(s.prod_sn_mismatch, 1u);
  EXPECT_EQ(sink.lidar, 10u);
  EXPECT_EQ(s.lost_packets, 0u) << "rejected packets must not disturb loss tracking";
}

TEST(OusterUdpReceiver, FiltersBySourceAddress) {
  const ou::SensorInfo info = galibr::test::udp_test_info();
  auto cfg = loopback_config();
  cfg.bind_host = "0.0.0.0";
  cfg.sensor_host = "127.0.0.2";
  ou::OusterUdpReceiver rx(info, cfg);
  rx.open();
  auto packets = galibr::test::udp_test_packets(info, 1);
  const net::Endpoint to{kLoopback, static_cast<std::uint16_t>(rx.lidar_port())};
  net::UdpSocket stranger = net::UdpSocket::bind({kLoopback, 0});          // 127.0.0.1
  net::UdpSocket sensor = net::UdpSocket::bind({0x7F000002, 0});           // 127.0.0.2
  CountingSink sink;
  std::vector<std::vector<std::uint8_t>> first(packets.begin(), packets.begin() + 5);
  std::vector<std::vector<std::uint8_t>> rest(packets.begin() + 5, packets.begin() + 20);
  send_and_drain(stranger, to, first, rx, sink);
  send_and_drain(sensor, to, rest, rx, sink);
  EXPECT_EQ(rx.stats().wrong_source, 5u);
  EXPECT_EQ(sink.lidar, 15u);
}

TEST(OusterUdpReceiver, ValidatesImuPacketsOnTheirOwnPort) {
  const ou::SensorInfo info = galibr::test::udp_test_info();
  auto cfg = loopback_config();
  cfg.imu_port = 0;
  ou::OusterUdpReceiver rx(info, cfg);
  rx.open();
  ASSERT_GT(rx.imu_port(), 0);
  ASSERT_NE(rx.imu_port(), rx.lidar_port());
  EXPECT_EQ(rx.imu_packet_bytes(), 48u);  // LEGACY IMU profile
  const net::Endpoint to{kLoopback, static_cast<std::uint16_t>(rx.imu_port())};
  net::UdpSocket tx = net::UdpSocket::sender();
  std::vector<std::vector<std::uint8_t>> imu(5, std::vector<std::uint8_t>(48, 1));
  imu.push_back(std::vector<std::uint8_t>(47, 1));
  CountingSink sink;
  send_and_drain(tx, to, imu, rx, sink);
  EXPECT_EQ(sink.imu, 5u);
  EXPECT_EQ(rx.stats().size_errors, 1u);
  EXPECT_EQ(sink.lidar, 0u);
}

TEST(OusterUdpReceiver, PollAllocatesNothingAfterStartup) {
  const ou::SensorInfo info = galibr::test::udp_test_info();
  ou::OusterUdpReceiver rx(info, loopback_config());
  rx.open();
  const auto packets = galibr::test::udp_test_packets(info, 3);
  const net::Endpoint to{kLoopback, static_cast<std::uint16_t>(rx.lidar_port())};
  net::UdpSocket tx = net::UdpSocket::sender();
  NullSink sink;
  for (int i = 0; i < 16; ++i) tx.send_to(to, packets[static_cast<std::size_t>(i)].data(), packets[0].size());
  while (rx.poll(50'000'000, sink) > 0) {
  }
  std::int64_t allocations = 0;
  for (std::size_t i = 16; i < packets.size(); ++i) {
    tx.send_to(to, packets[i].data(), packets[i].size());
    galibr::test::AllocCountScope scope;
    while (rx.poll(20'000'000, sink) > 0) {
    }
    allocations += scope.allocations();
  }
  EXPECT_EQ(sink.n, packets.size());
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(rx.stats().lost_packets, 0u);
}
