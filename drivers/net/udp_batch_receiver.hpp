#pragma once
// Batched UDP receive with recvmmsg(2) into buffers preallocated at construction: receive() does
// not allocate. Each slot is 65536 bytes (the largest UDP payload + 1), so an oversized datagram is
// seen with its real length (MSG_TRUNC) instead of being silently cut.
#include "drivers/net/udp_endpoint.hpp"

#include <sys/socket.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace galibr::drivers::net {

struct ReceivedDatagram {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;      // bytes stored in `data`
  std::size_t wire_size = 0; // datagram length on the wire (> size when truncated)
  bool truncated = false;
  Endpoint source;
};

class UdpBatchReceiver {
 public:
  static constexpr std::size_t kSlotBytes = 65536;
  explicit UdpBatchReceiver(std::size_t batch = 32);

  // Non-blocking: receives up to `batch` datagrams already queued on `fd`. Returns how many
  // (0 when none; -1 with errno set on a socket error other than EAGAIN/EINTR).
  int receive(int fd);
  const ReceivedDatagram& operator[](std::size_t i) const { return out_[i]; }
  std::size_t batch() const { return out_.size(); }

 private:
  std::vector<std::uint8_t> storage_;
  std::vector<iovec> iov_;
  std::vector<sockaddr_in> addrs_;
  std::vector<mmsghdr> msgs_;
  std::vector<ReceivedDatagram> out_;
};

}  // namespace galibr::drivers::net
