#include "drivers/can/udp_can_bus.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace galibr::drivers::can {

void encode_udp_frame(const CanFrame& frame, std::uint8_t out[kUdpFrameSize]) {
  std::memset(out, 0, kUdpFrameSize);
  for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(frame.can_id >> (8 * i));
  out[4] = frame.len > 8 ? 8 : frame.len;
  std::memcpy(out + 8, frame.data, out[4]);
}

bool decode_udp_frame(const std::uint8_t* bytes, std::size_t size, CanFrame* out) {
  if (size != kUdpFrameSize || bytes[4] > 8) return false;
  CanFrame f;
  for (int i = 0; i < 4; ++i) f.can_id |= static_cast<std::uint32_t>(bytes[i]) << (8 * i);
  f.len = bytes[4];
  std::memcpy(f.data, bytes + 8, f.len);
  *out = f;
  return true;
}

UdpCanBus::UdpCanBus(const std::string& host, int port)
    : description_("udp:" + host + ":" + std::to_string(port)) {
  if (port <= 0 || port > 65535) throw std::runtime_error("can udp: bad port " + std::to_string(port));
  sockaddr_in peer{};
  peer.sin_family = AF_INET;
  peer.sin_port = htons(static_cast<std::uint16_t>(port));
  const std::string numeric = host == "localhost" ? "127.0.0.1" : host;
  if (inet_pton(AF_INET, numeric.c_str(), &peer.sin_addr) != 1)
    throw std::runtime_error("can udp: '" + host + "' is not a numeric IPv4 address");
  static_assert(sizeof peer <= sizeof peer_);
  std::memcpy(peer_, &peer, sizeof peer);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("can udp: socket failed: ") + std::strerror(errno));
  sockaddr_in local{};
  local.sin_family = AF_INET;
  local.sin_addr.s_addr = htonl(INADDR_ANY);
  local.sin_port = 0;
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error("can udp: bind failed: " + err);
  }
  socklen_t len = sizeof local;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&local), &len);
  local_port_ = ntohs(local.sin_port);
}

UdpCanBus::~UdpCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpCanBus::send(const CanFrame& frame) {
  std::uint8_t bytes[kUdpFrameSize];
  encode_udp_frame(frame, bytes);
  const ssize_t n = ::sendto(fd_, bytes, sizeof bytes, MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(peer_),
                             sizeof(sockaddr_in));
  if (n != static_cast<ssize_t>(sizeof bytes)) {
    ++stats_.tx_dropped;
    return false;
  }
  ++stats_.tx_frames;
  return true;
}

int UdpCanBus::receive(CanFrame* out, int max) {
  int count = 0;
  while (count < max) {
    std::uint8_t bytes[64];
    const ssize_t n = ::recv(fd_, bytes, sizeof bytes, MSG_DONTWAIT);
    if (n < 0) break;  // EAGAIN (nothing more) or ECONNREFUSED from an earlier send: both benign
    CanFrame f;
    if (!decode_udp_frame(bytes, static_cast<std::size_t>(n), &f)) {
      ++stats_.rx_dropped;
      continue;
    }
    if (f.error()) {
      account_error_frame(f, &stats_.errors);
      continue;
    }
    out[count++] = f;
    ++stats_.rx_frames;
  }
  return count;
}

}  // namespace galibr::drivers::can
