#pragma once
// A bound, non-blocking IPv4 UDP socket with a sized receive buffer, and a sender.
// The kernel may grant less SO_RCVBUF than asked (net.core.rmem_max); `granted_rcvbuf_bytes()`
// reports what it actually gave: the getsockopt value, which Linux doubles for its bookkeeping
// (so 2 x min(asked, rmem_max)); with CAP_NET_ADMIN the cap is overridden by SO_RCVBUFFORCE.
#include "drivers/net/udp_endpoint.hpp"

#include <cstddef>
#include <cstdint>

namespace galibr::drivers::net {

class UdpSocket {
 public:
  UdpSocket() = default;
  ~UdpSocket();
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  // Binds to `local` (port 0 = any free port) with SO_RCVBUF = rcvbuf_bytes (0 = kernel default).
  // SO_RCVBUF first; if the kernel capped it, SO_RCVBUFFORCE (works only with CAP_NET_ADMIN).
  // Throws InputError on failure (e.g. the port is in use).
  static UdpSocket bind(const Endpoint& local, int rcvbuf_bytes = 0);
  // An unbound socket for sending (SO_SNDBUF = sndbuf_bytes when > 0).
  static UdpSocket sender(int sndbuf_bytes = 0);

  int fd() const { return fd_; }
  bool is_open() const { return fd_ >= 0; }
  Endpoint local_endpoint() const;  // the bound address/port (port resolved when 0 was asked)
  int requested_rcvbuf_bytes() const { return requested_rcvbuf_; }
  int granted_rcvbuf_bytes() const { return granted_rcvbuf_; }
  bool rcvbuf_forced() const { return forced_; }  // SO_RCVBUFFORCE was needed and allowed
  void close();

  // Sends one datagram; returns false (errno set) when the kernel refuses (e.g. ENOBUFS).
  bool send_to(const Endpoint& to, const void* data, std::size_t size) const;

 private:
  explicit UdpSocket(int fd) : fd_(fd) {}
  int fd_ = -1;
  int requested_rcvbuf_ = 0;
  int granted_rcvbuf_ = 0;
  bool forced_ = false;
};

}  // namespace galibr::drivers::net
