#include "drivers/can/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace galibr::drivers::can {
namespace {

std::string errno_text(int err) {
  std::string name = err == EAFNOSUPPORT ? " (EAFNOSUPPORT: this kernel has no CAN support; load can/can-raw "
                                           "modules or use --can log:FILE / udp:HOST:PORT)"
                     : err == ENODEV ? " (ENODEV)"
                     : err == EPERM ? " (EPERM)"
                                    : "";
  return std::string(std::strerror(err)) + name;
}

}  // namespace

SocketCanBus::SocketCanBus(const std::string& iface, const std::vector<std::uint32_t>& rx_ids,
                           std::uint32_t error_mask)
    : description_("socketcan:" + iface) {
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    throw std::runtime_error("socketcan " + iface + ": socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: " +
                             errno_text(errno));
  }
  auto fail = [&](const std::string& what) {
    const std::string msg = "socketcan " + iface + ": " + what + " failed: " + errno_text(errno);
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(msg);
  };
  const unsigned ifindex = if_nametoindex(iface.c_str());
  if (ifindex == 0) fail("if_nametoindex(" + iface + ")");
  std::vector<can_filter> filters;
  for (std::uint32_t id : rx_ids) {
    can_filter f{};
    f.can_id = id & CAN_SFF_MASK;
    f.can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
    filters.push_back(f);
  }
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, filters.empty() ? nullptr : filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0)
    fail("setsockopt(CAN_RAW_FILTER)");
  can_err_mask_t err_mask = error_mask & CAN_ERR_MASK;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0)
    fail("setsockopt(CAN_RAW_ERR_FILTER)");
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);  // optional: drop counter
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(ifindex);
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) fail("bind");
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

bool SocketCanBus::send(const CanFrame& frame) {
  can_frame f{};
  f.can_id = frame.can_id;
  f.len = frame.len > 8 ? 8 : frame.len;
  std::memcpy(f.data, frame.data, f.len);
  const ssize_t n = ::write(fd_, &f, sizeof f);
  if (n != static_cast<ssize_t>(sizeof f)) {  // EAGAIN / ENOBUFS (queue full, bus-off), ENETDOWN
    ++stats_.tx_dropped;
    return false;
  }
  ++stats_.tx_frames;
  return true;
}

int SocketCanBus::receive(CanFrame* out, int max) {
  int count = 0;
  while (count < max) {
    can_frame f{};
    iovec iov{&f, sizeof f};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) break;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        if (drops > last_overflow_) stats_.rx_dropped += drops - last_overflow_;
        last_overflow_ = drops;
      }
    }
    if (n != static_cast<ssize_t>(sizeof f)) {
      ++stats_.rx_dropped;
      continue;
    }
    CanFrame frame;
    frame.can_id = f.can_id;
    frame.len = f.len > 8 ? 8 : f.len;
    std::memcpy(frame.data, f.data, frame.len);
    if (frame.error()) {
      account_error_frame(frame, &stats_.errors);
      continue;
    }
    out[count++] = frame;
    ++stats_.rx_frames;
  }
  return count;
}

}  // namespace galibr::drivers::can
