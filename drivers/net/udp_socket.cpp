#include "drivers/net/udp_socket.hpp"

#include "drivers/io/input_error.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

namespace galibr::drivers::net {

namespace {
std::string errno_text() { return std::strerror(errno); }
}  // namespace

UdpSocket::~UdpSocket() { close(); }

UdpSocket::UdpSocket(UdpSocket&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      requested_rcvbuf_(other.requested_rcvbuf_),
      granted_rcvbuf_(other.granted_rcvbuf_),
      forced_(other.forced_) {}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
    requested_rcvbuf_ = other.requested_rcvbuf_;
    granted_rcvbuf_ = other.granted_rcvbuf_;
    forced_ = other.forced_;
  }
  return *this;
}

void UdpSocket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

UdpSocket UdpSocket::bind(const Endpoint& local, int rcvbuf_bytes) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw InputError("udp " + to_string(local), "socket(): " + errno_text());
  UdpSocket sock(fd);
  // No SO_REUSEADDR: two receivers on one UDP port would silently split the packets.
  sock.requested_rcvbuf_ = rcvbuf_bytes;
  auto granted_now = [fd] {
    int granted = 0;
    socklen_t len = sizeof granted;
    return ::getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &granted, &len) == 0 ? granted : 0;
  };
  if (rcvbuf_bytes > 0) {
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf_bytes, sizeof rcvbuf_bytes);
    // Capped by net.core.rmem_max; with CAP_NET_ADMIN the cap can be overridden.
    if (granted_now() < rcvbuf_bytes &&
        ::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf_bytes, sizeof rcvbuf_bytes) == 0)
      sock.forced_ = true;
  }
  sock.granted_rcvbuf_ = granted_now();
  const sockaddr_in addr = to_sockaddr(local);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0)
    throw InputError("udp " + to_string(local), "bind(): " + errno_text());
  return sock;
}

UdpSocket UdpSocket::sender(int sndbuf_bytes) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw InputError("udp sender", "socket(): " + errno_text());
  UdpSocket sock(fd);
  if (sndbuf_bytes > 0) ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &sndbuf_bytes, sizeof sndbuf_bytes);
  return sock;
}

Endpoint UdpSocket::local_endpoint() const {
  sockaddr_in addr{};
  socklen_t len = sizeof addr;
  if (fd_ < 0 || ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return {};
  return from_sockaddr(addr);
}

bool UdpSocket::send_to(const Endpoint& to, const void* data, std::size_t size) const {
  const sockaddr_in addr = to_sockaddr(to);
  const ssize_t n = ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
  return n == static_cast<ssize_t>(size);
}

}  // namespace galibr::drivers::net
