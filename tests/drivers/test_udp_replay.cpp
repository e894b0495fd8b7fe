// Replay over loopback into the live receiver: a 1024x10 OS0-128 stream at 1x loses nothing.
#include "drivers/io/pcap_writer.hpp"
#include "drivers/net/udp_replay.hpp"
#include "drivers/ouster/packet_format.hpp"
#include "drivers/ouster/udp_receiver.hpp"
#include "tests/drivers/test_udp_support.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace ou = galibr::drivers::ouster;
namespace net = galibr::drivers::net;

namespace {

struct Counting : ou::PacketSink {
  std::uint64_t n = 0;
  void on_packet(const ou::ReceivedPacket&) override { ++n; }
};

// Writes `frames` frames of 1024x10 packets, captured at their first column's timestamp.
std::filesystem::path write_pcap(const ou::SensorInfo& info, int frames, const std::filesystem::path& dir) {
  const auto packets = galibr::test::udp_test_packets(info, frames);
  const ou::PacketFormat fmt(info);
  const auto path = dir / "lidar.pcap";
  galibr::drivers::PcapWriter w(path);
  for (const auto& p : packets)
    w.write_udp(static_cast<std::int64_t>(fmt.col_timestamp(fmt.column(p.data(), 0))), 7502, 7502, p);
  w.close();
  return path;
}

struct Outcome {
  net::ReplayProgress sent;
  ou::UdpReceiverStats received;
  std::uint64_t delivered = 0;
};

Outcome replay_into_receiver(const ou::SensorInfo& info, const std::filesystem::path& pcap, double rate) {
  ou::UdpReceiverConfig rc;
  rc.bind_host = "127.0.0.1";
  rc.lidar_port = 0;
  rc.rcvbuf_bytes = 8 << 20;
  ou::OusterUdpReceiver rx(info, rc);
  rx.open();
  net::ReplayConfig cfg;
  cfg.lidar_to = {0x7F000001, static_cast<std::uint16_t>(rx.lidar_port())};
  cfg.lidar_port = 7502;
  cfg.rate = rate;
  std::atomic<bool> done{false};
  Outcome out;
  std::thread sender([&] {
    out.sent = net::replay_pcap(pcap, cfg);
    done = true;
  });
  Counting sink;
  // Receive until the sender finished and the socket stayed empty for 200 ms (bounded).
  int idle = 0;
  while (!done || idle < 4) {
    if (rx.poll(50'000'000, sink) == 0) ++idle;
    else idle = 0;
    if (!done) idle = 0;
  }
  sender.join();
  out.received = rx.stats();
  out.delivered = sink.n;
  return out;
}

}  // namespace

TEST(UdpReplay, Os0128At1024x10RealTimeLosesNoPacketOnLoopback) {
  const ou::SensorInfo info = galibr::test::udp_test_info(128, 1024);
  const auto dir = galibr::test::temp_dir("udp_replay");
  const auto pcap = write_pcap(info, 20, dir);  // 2 s of data, 1280 packets of 24 832 B
  const Outcome o = replay_into_receiver(info, pcap, 1.0);
  EXPECT_EQ(o.sent.lidar_sent, 1280u);
  EXPECT_EQ(o.sent.send_errors, 0u);
  EXPECT_EQ(o.delivered, 1280u);
  EXPECT_EQ(o.received.lost_packets, 0u);
  EXPECT_EQ(o.received.bad_packets(), 0u);
  EXPECT_EQ(o.received.frames, 20u);
  // Absolute deadlines: the replay can never run ahead of the capture's own timing.
  EXPECT_GE(o.sent.elapsed_ns, o.sent.capture_span_ns);
  std::printf("[ figure ] 1024x10 1x loopback: %llu/%llu packets, lost %llu, replay %.3f s for %.3f s of capture, "
              "max lateness %.3f ms\n",
              static_cast<unsigned long long>(o.delivered), static_cast<unsigned long long>(o.sent.lidar_sent),
              static_cast<unsigned long long>(o.received.lost_packets), o.sent.elapsed_ns * 1e-9,
              o.sent.capture_span_ns * 1e-9, o.sent.max_lateness_ns * 1e-6);
  std::filesystem::remove_all(dir);
}

TEST(UdpReplay, RateScalesTheTimelineAndSkipsForeignPorts) {
  const ou::SensorInfo info = galibr::test::udp_test_info(16, 512);
  const auto dir = galibr::test::temp_dir("udp_replay_rate");
  const auto packets = galibr::test::udp_test_packets(info, 10);  // 1 s of capture
  const ou::PacketFormat fmt(info);
  {
    galibr::drivers::PcapWriter w(dir / "lidar.pcap");
    for (const auto& p : packets) {
      const auto t = static_cast<std::int64_t>(fmt.col_timestamp(fmt.column(p.data(), 0)));
      w.write_udp(t, 7502, 7502, p);
      w.write_udp(t, 7503, 9999, std::vector<std::uint8_t>(10, 0));  // not ours
    }
    w.close();
  }
  const Outcome o = replay_into_receiver(info, dir / "lidar.pcap", 4.0);
  EXPECT_EQ(o.sent.lidar_sent, packets.size());
  EXPECT_EQ(o.sent.skipped, packets.size());
  EXPECT_EQ(o.delivered, packets.size());
  EXPECT_EQ(o.received.lost_packets, 0u);
  EXPECT_GE(o.sent.elapsed_ns, o.sent.capture_span_ns / 4);
  std::filesystem::remove_all(dir);
}
