#include "drivers/can/can_error.hpp"

namespace galibr::drivers::can {

void account_error_frame(const CanFrame& frame, CanErrorCounters* c) {
  if (!frame.error()) return;
  const std::uint32_t cls = frame.can_id & kEffMask;
  ++c->error_frames;
  if (cls & kErrClassTxTimeout) ++c->tx_timeout;
  if (cls & kErrClassLostArb) ++c->lost_arbitration;
  if (cls & kErrClassCrtl) {
    ++c->controller;
    const std::uint8_t d1 = frame.len > 1 ? frame.data[1] : 0;
    if (d1 & 0x01) ++c->rx_overflow;
    if (d1 & 0x02) ++c->tx_overflow;
    if (d1 & (0x04 | 0x08)) ++c->warning;
    if (d1 & (0x10 | 0x20)) ++c->passive;
  }
  if (cls & kErrClassProt) ++c->protocol;
  if (cls & kErrClassTrx) ++c->transceiver;
  if (cls & kErrClassAck) ++c->no_ack;
  if (cls & kErrClassBusOff) ++c->bus_off;
  if (cls & kErrClassBusError) ++c->bus_error;
  if (cls & kErrClassRestarted) ++c->restarted;
  if ((cls & kErrClassCnt) && frame.len >= 8) {
    c->tx_error_counter = frame.data[6];
    c->rx_error_counter = frame.data[7];
  }
}

}  // namespace galibr::drivers::can
