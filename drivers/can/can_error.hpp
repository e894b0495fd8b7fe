#pragma once
// Decoding of SocketCAN error frames (linux/can/error.h layout, also used by gs_usb devices)
// into counters for health reporting.
#include "drivers/can/can_frame.hpp"

#include <cstdint>

namespace galibr::drivers::can {

struct CanErrorCounters {
  std::uint64_t error_frames = 0;
  std::uint64_t tx_timeout = 0;
  std::uint64_t lost_arbitration = 0;
  std::uint64_t controller = 0;        // CRTL class (any)
  std::uint64_t rx_overflow = 0;       // controller RX/TX buffer overflow
  std::uint64_t tx_overflow = 0;
  std::uint64_t warning = 0;           // RX/TX warning level reached
  std::uint64_t passive = 0;           // RX/TX error passive reached
  std::uint64_t protocol = 0;          // PROT class (bit, form, stuff ...)
  std::uint64_t transceiver = 0;
  std::uint64_t no_ack = 0;
  std::uint64_t bus_off = 0;
  std::uint64_t bus_error = 0;
  std::uint64_t restarted = 0;
  std::uint8_t tx_error_counter = 0;   // last reported (CNT class, data[6])
  std::uint8_t rx_error_counter = 0;   // data[7]
};

// Counts one error frame (frame.error() must be true; other frames are ignored).
void account_error_frame(const CanFrame& frame, CanErrorCounters* counters);

// Error classes the daemon subscribes to (CAN_RAW_ERR_FILTER): everything except BUSERROR,
// which may flood.
inline constexpr std::uint32_t kErrClassTxTimeout = 0x001, kErrClassLostArb = 0x002, kErrClassCrtl = 0x004,
                               kErrClassProt = 0x008, kErrClassTrx = 0x010, kErrClassAck = 0x020,
                               kErrClassBusOff = 0x040, kErrClassBusError = 0x080,
                               kErrClassRestarted = 0x100, kErrClassCnt = 0x200;
inline constexpr std::uint32_t kDefaultErrorMask = kErrClassTxTimeout | kErrClassLostArb | kErrClassCrtl |
                                                   kErrClassProt | kErrClassTrx | kErrClassAck |
                                                   kErrClassBusOff | kErrClassRestarted | kErrClassCnt;

}  // namespace galibr::drivers::can
