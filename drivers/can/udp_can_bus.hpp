#pragma once
// CAN over UDP for tests and bench setups without a CAN interface: every frame is one 16-byte
// datagram laid out like Linux struct can_frame on little-endian hosts:
//   bytes 0-3 can_id (u32 little-endian, SocketCAN flag bits), byte 4 len (0..8),
//   bytes 5-7 zero, bytes 8-15 data (unused bytes zero).
// Frames are sent to HOST:PORT (numeric IPv4 or "localhost"); datagrams arriving on the same
// socket (from any sender, e.g. a test replying to our source port) are received as frames.
#include "drivers/can/can_bus.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

namespace galibr::drivers::can {

inline constexpr std::size_t kUdpFrameSize = 16;
void encode_udp_frame(const CanFrame& frame, std::uint8_t out[kUdpFrameSize]);
bool decode_udp_frame(const std::uint8_t* bytes, std::size_t size, CanFrame* out);

class UdpCanBus : public CanBus {
 public:
  // Throws std::runtime_error on a bad address or socket failure.
  UdpCanBus(const std::string& host, int port);
  ~UdpCanBus() override;
  UdpCanBus(const UdpCanBus&) = delete;
  UdpCanBus& operator=(const UdpCanBus&) = delete;

  const std::string& describe() const override { return description_; }
  bool send(const CanFrame& frame) override;
  int receive(CanFrame* out, int max) override;
  CanBusStats stats() const override { return stats_; }
  int local_port() const { return local_port_; }

 private:
  int fd_ = -1;
  int local_port_ = 0;
  unsigned char peer_[16] = {};  // sockaddr_in
  std::string description_;
  CanBusStats stats_;
};

}  // namespace galibr::drivers::can
