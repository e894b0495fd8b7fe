#pragma once
// SocketCAN raw socket backend: socket(PF_CAN, SOCK_RAW, CAN_RAW), bound to one interface,
// CAN_RAW_FILTER = the ids we accept (GALIBR_COMMAND), CAN_RAW_ERR_FILTER = kDefaultErrorMask so
// error frames arrive and are decoded into stats().errors; SO_RXQ_OVFL counts socket drops.
// Non-blocking: a full TX queue (ENOBUFS/EAGAIN, e.g. during bus-off) drops the frame and counts.
// On a kernel without CAN (this project's CI machine) the constructor throws with
// "...Address family not supported by protocol (EAFNOSUPPORT)...".
#include "drivers/can/can_bus.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace galibr::drivers::can {

class SocketCanBus : public CanBus {
 public:
  // rx_ids: 11-bit ids to receive (exact match); empty = receive no data frames (TX only).
  SocketCanBus(const std::string& iface, const std::vector<std::uint32_t>& rx_ids,
               std::uint32_t error_mask = kDefaultErrorMask);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  const std::string& describe() const override { return description_; }
  bool send(const CanFrame& frame) override;
  int receive(CanFrame* out, int max) override;
  CanBusStats stats() const override { return stats_; }

 private:
  int fd_ = -1;
  std::string description_;
  CanBusStats stats_;
  std::uint32_t last_overflow_ = 0;
};

}  // namespace galibr::drivers::can
