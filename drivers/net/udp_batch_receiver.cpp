#include "drivers/net/udp_batch_receiver.hpp"

#include <cerrno>
#include <cstring>

namespace galibr::drivers::net {

UdpBatchReceiver::UdpBatchReceiver(std::size_t batch)
    : storage_(kSlotBytes * (batch == 0 ? 1 : batch)),
      iov_(batch == 0 ? 1 : batch),
      addrs_(iov_.size()),
      msgs_(iov_.size()),
      out_(iov_.size()) {
  for (std::size_t i = 0; i < iov_.size(); ++i) {
    iov_[i].iov_base = storage_.data() + i * kSlotBytes;
    iov_[i].iov_len = kSlotBytes;
    out_[i].data = storage_.data() + i * kSlotBytes;
  }
}

int UdpBatchReceiver::receive(int fd) {
  for (std::size_t i = 0; i < msgs_.size(); ++i) {
    std::memset(&msgs_[i], 0, sizeof msgs_[i]);
    msgs_[i].msg_hdr.msg_iov = &iov_[i];
    msgs_[i].msg_hdr.msg_iovlen = 1;
    msgs_[i].msg_hdr.msg_name = &addrs_[i];
    msgs_[i].msg_hdr.msg_namelen = sizeof(sockaddr_in);
  }
  int n;
  do {
    n = ::recvmmsg(fd, msgs_.data(), static_cast<unsigned>(msgs_.size()), MSG_DONTWAIT, nullptr);
  } while (n < 0 && errno == EINTR);
  if (n < 0) return (errno == EAGAIN || errno == EWOULDBLOCK) ? 0 : -1;
  for (int i = 0; i < n; ++i) {
    ReceivedDatagram& d = out_[static_cast<std::size_t>(i)];
    const mmsghdr& m = msgs_[static_cast<std::size_t>(i)];
    d.truncated = (m.msg_hdr.msg_flags & MSG_TRUNC) != 0;
    d.size = m.msg_len > kSlotBytes ? kSlotBytes : m.msg_len;
    d.wire_size = m.msg_len;
    d.source = from_sockaddr(addrs_[static_cast<std::size_t>(i)]);
  }
  return n;
}

}  // namespace galibr::drivers::net
