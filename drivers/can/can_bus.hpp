#pragma once
// Transport-neutral CAN interface used by the daemon's CAN thread. Implementations: SocketCAN
// raw socket, gs_usb over libusb, candump log sink, UDP datagrams (tests). Both calls are
// non-blocking and must not allocate after construction (gs_usb: see gs_usb_bus.hpp).
#include "drivers/can/can_error.hpp"
#include "drivers/can/can_frame.hpp"

#include <cstdint>
#include <string>

namespace galibr::drivers::can {

struct CanBusStats {
  std::uint64_t tx_frames = 0;    // handed to the transport
  std::uint64_t tx_dropped = 0;   // refused (queue full, bus-off, no peer) — never retried
  std::uint64_t rx_frames = 0;    // data frames delivered by receive()
  std::uint64_t rx_dropped = 0;   // lost in the transport (socket queue overflow, malformed)
  CanErrorCounters errors;        // decoded error frames
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  virtual const std::string& describe() const = 0;
  // Queues one frame; false when it could not be sent now (counted in tx_dropped).
  virtual bool send(const CanFrame& frame) = 0;
  // Drains up to `max` received data frames into `out`; error frames are decoded into
  // stats().errors and not returned. Returns the number of frames written (0 when none).
  virtual int receive(CanFrame* out, int max) = 0;
  virtual CanBusStats stats() const = 0;
};

}  // namespace galibr::drivers::can
