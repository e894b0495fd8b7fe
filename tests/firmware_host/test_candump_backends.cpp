#include "drivers/can/can_backend.hpp"
#include "drivers/can/can_layout.hpp"
#include "drivers/can/candump_format.hpp"
#include "drivers/can/candump_log_bus.hpp"
#include "drivers/can/galibr_messages.hpp"
#include "drivers/can/gs_usb_bus.hpp"
#include "drivers/can/socketcan_bus.hpp"
#include "drivers/can/udp_can_bus.hpp"

#include "tests/alloc_counter.hpp"
#include "tests/test_support.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

namespace galibr::drivers::can {
namespace {

TEST(CandumpFormat, FormatsLikeCandump) {
  CanFrame f;
  f.can_id = 0x123;
  f.len = 4;
  const std::uint8_t bytes[] = {0xDE, 0xAD, 0xBE, 0xEF};
  std::memcpy(f.data, bytes, 4);
  char line[96];
  const std::size_t n = format_candump_line(line, sizeof line, 1700000000123456LL, "can0", f);
  EXPECT_EQ(std::string(line, n), "(1700000000.123456) can0 123#DEADBEEF\n");
  CanFrame e;
  e.can_id = 0x12345678u | kEffFlag;
  e.len = 0;
  format_candump_line(line, sizeof line, 5, "vcan1", e);
  EXPECT_STREQ(line, "(0000000000.000005) vcan1 12345678#\n");
  CanFrame r;
  r.can_id = 0x7FF | kRtrFlag;
  format_candump_line(line, sizeof line, 0, "can0", r);
  EXPECT_STREQ(line, "(0000000000.000000) can0 7FF#R\n");
  CanFrame err;
  err.can_id = kErrFlag | 0x004;
  err.len = 8;
  err.data[1] = 0x04;
  format_candump_line(line, sizeof line, 0, "can0", err);
  EXPECT_STREQ(line, "(0000000000.000000) can0 20000004#0004000000000000\n");
  EXPECT_EQ(format_candump_line(line, 10, 0, "can0", f), 0u);  // too small: refused, no overflow
}

TEST(CandumpFormat, ParsesWhatItFormatsAndRejectsGarbage) {
  CandumpRecord rec;
  ASSERT_TRUE(parse_candump_line("(1702500000.123456) can0 500#0312A40000000F7C", &rec));
  EXPECT_EQ(rec.unix_time_us, 1702500000123456LL);
  EXPECT_STREQ(rec.iface, "can0");
  EXPECT_EQ(rec.frame.id(), 0x500u);
  EXPECT_EQ(rec.frame.len, 8);
  EXPECT_EQ(rec.frame.data[7], 0x7C);
  ASSERT_TRUE(parse_candump_line("(0000000001.000000) can1 1ABCDEF0#11.22 T\n", &rec));
  EXPECT_TRUE(rec.frame.extended());
  EXPECT_EQ(rec.frame.id(), 0x1ABCDEF0u);
  EXPECT_EQ(rec.frame.len, 2);
  ASSERT_TRUE(parse_candump_line("(0000000001.000000) can0 20000004#0004000000000000", &rec));
  EXPECT_TRUE(rec.frame.error());
  ASSERT_TRUE(parse_candump_line("(0000000001.000000) can0 123#R", &rec));
  EXPECT_TRUE(rec.frame.remote());
  for (const char* bad : {"", "garbage", "(1.5) can0 123#00", "(0000000001.000000) can0 123##1112233",
                          "(0000000001.000000) can0 800#00", "(0000000001.000000) can0 123#0",
                          "(0000000001.000000) can0 123#001122334455667788",
                          "DROPCOUNT: dropped 3 CAN frame(s) on 'can0' socket (total drops 3)",
                          "(0000000001.000000) can0 12#00", "(0000000001.000000) can0 123#XY"}) {
    EXPECT_FALSE(parse_candump_line(bad, &rec)) << bad;
  }
  // Round trip of every Galibr message.
  char line[96];
  const CanFrame frames[] = {encode_status(StatusSignals{}, 3), encode_command(Command::kClear, 4)};
  for (const CanFrame& f : frames) {
    format_candump_line(line, sizeof line, 42, "can0", f);
    ASSERT_TRUE(parse_candump_line(line, &rec)) << line;
    EXPECT_EQ(rec.frame, f);
  }
}

TEST(CandumpLogBus, WritesOneLinePerFrameWithoutAllocating) {
  const auto dir = test::temp_dir("canlog");
  const auto path = dir / "out.log";
  {
    CandumpLogBus bus(path.string());
    const CanFrame f = encode_status(StatusSignals{}, 0);
    bus.send(f);  // warm-up
    test::AllocCountScope scope;
    for (int i = 0; i < 100; ++i) EXPECT_TRUE(bus.send(encode_status(StatusSignals{}, static_cast<std::uint8_t>(i))));
    EXPECT_EQ(scope.allocations(), 0);
    CanFrame rx[4];
    EXPECT_EQ(bus.receive(rx, 4), 0);
    EXPECT_EQ(bus.stats().tx_frames, 101u);
  }
  std::ifstream in(path);
  std::string line;
  int count = 0;
  while (std::getline(in, line)) {
    CandumpRecord rec;
    ASSERT_TRUE(parse_candump_line(line, &rec)) << line;
    EXPECT_EQ(alive_counter(rec.frame), count == 0 ? 0 : (count - 1) % 16);  // warm-up frame first
    EXPECT_EQ(check(rec.frame), CheckResult::kOk);
    ++count;
  }
  EXPECT_EQ(count, 101);
  EXPECT_THROW(CandumpLogBus("/nonexistent-dir/x.log"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(UdpCanBus, LoopbackFramesBothWays) {
  // A receiver socket on an ephemeral loopback port plays the robot controller.
  const int peer = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(peer, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(peer, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  socklen_t len = sizeof addr;
  ::getsockname(peer, reinterpret_cast<sockaddr*>(&addr), &len);
  const int port = ntohs(addr.sin_port);
  UdpCanBus bus("127.0.0.1", port);
  const CanFrame status = encode_status(StatusSignals{}, 9);
  ASSERT_TRUE(bus.send(status));
  pollfd p{peer, POLLIN, 0};
  ASSERT_EQ(::poll(&p, 1, 5000), 1);
  std::uint8_t bytes[64];
  sockaddr_in from{};
  socklen_t from_len = sizeof from;
  const ssize_t n = ::recvfrom(peer, bytes, sizeof bytes, 0, reinterpret_cast<sockaddr*>(&from), &from_len);
  ASSERT_EQ(n, 16);
  CanFrame got;
  ASSERT_TRUE(decode_udp_frame(bytes, 16, &got));
  EXPECT_EQ(got, status);
  EXPECT_EQ(ntohs(from.sin_port), bus.local_port());
  // Reply with a command and a malformed datagram; the bus delivers the command only.
  std::uint8_t cmd[16];
  encode_udp_frame(encode_command(Command::kStart, 1), cmd);
  ::sendto(peer, "junk", 4, 0, reinterpret_cast<sockaddr*>(&from), from_len);
  ::sendto(peer, cmd, 16, 0, reinterpret_cast<sockaddr*>(&from), from_len);
  CanFrame rx[4];
  int received = 0;
  for (int tries = 0; tries < 500 && received == 0; ++tries) {
    received = bus.receive(rx, 4);
    if (received == 0) ::poll(nullptr, 0, 10);
  }
  ASSERT_EQ(received, 1);
  Command c;
  ASSERT_TRUE(decode_command(rx[0], &c));
  EXPECT_EQ(c, Command::kStart);
  EXPECT_EQ(bus.stats().rx_dropped, 1u);
  ::close(peer);
  EXPECT_THROW(UdpCanBus("not-an-ip", 1), std::runtime_error);
}

TEST(CanBackend, ParsesSpecsAndRejectsMalformed) {
  auto s = parse_can_backend("socketcan:can0");
  EXPECT_EQ(s.kind, "socketcan");
  EXPECT_EQ(s.target, "can0");
  s = parse_can_backend("gs_usb");
  EXPECT_EQ(s.kind, "gs_usb");
  EXPECT_EQ(s.target, "");
  s = parse_can_backend("gs_usb:004A00123");
  EXPECT_EQ(s.target, "004A00123");
  s = parse_can_backend("log:/tmp/x.log");
  EXPECT_EQ(s.target, "/tmp/x.log");
  s = parse_can_backend("udp:127.0.0.1:15000");
  EXPECT_EQ(s.target, "127.0.0.1");
  EXPECT_EQ(s.port, 15000);
  for (const char* bad : {"", "can0", "socketcan:", "udp:127.0.0.1", "udp:127.0.0.1:x", "udp:1.2.3.4:70000",
                          "serial:/dev/ttyUSB0", "log:"}) {
    EXPECT_THROW(parse_can_backend(bad), std::invalid_argument) << bad;
  }
}

// On this machine the kernel has no AF_CAN: the real code path must fail with a clear message.
// On a machine with CAN support but no such interface it fails at if_nametoindex instead.
TEST(SocketCanBus, RealCodePathReportsMissingKernelSupportClearly) {
  try {
    SocketCanBus bus("galibr-nocan0", {kCommandId});
    ADD_FAILURE() << "an interface named galibr-nocan0 should not exist";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    std::printf("[ socketcan ] %s\n", msg.c_str());
    EXPECT_NE(msg.find("socketcan galibr-nocan0"), std::string::npos) << msg;
    EXPECT_TRUE(msg.find("EAFNOSUPPORT") != std::string::npos || msg.find("if_nametoindex") != std::string::npos)
        << msg;
  }
}

TEST(GsUsbBus, NoDeviceIsReportedNotFatal) {
  try {
    GsUsbBus bus("galibr-test-serial-that-does-not-exist", 500000);
    ADD_FAILURE() << "no gs_usb adapter with that serial should exist";
  } catch (const std::runtime_error& e) {
    std::printf("[ gs_usb ] %s\n", e.what());
    EXPECT_NE(std::string(e.what()).find("gs_usb"), std::string::npos);
  }
}

TEST(GsUsbBitTiming, CandleLight48MHzAt500k) {
  GsUsbBitTiming bt;
  ASSERT_TRUE(gs_usb_bit_timing(48000000, 500000, 16, 8, 1024, &bt));
  const std::uint32_t tq = 1 + bt.prop_seg + bt.phase_seg1 + bt.phase_seg2;
  EXPECT_EQ(48000000u / (bt.brp * tq), 500000u);
  EXPECT_EQ(48000000u % (bt.brp * tq), 0u);
  EXPECT_NEAR(static_cast<double>(1 + bt.prop_seg + bt.phase_seg1) / tq, 0.875, 0.02);
  EXPECT_FALSE(gs_usb_bit_timing(48000000, 0, 16, 8, 1024, &bt));
  EXPECT_FALSE(gs_usb_bit_timing(1000, 500000, 16, 8, 1024, &bt));
}

}  // namespace
}  // namespace galibr::drivers::can
