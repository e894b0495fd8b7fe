#pragma once
// What the calibration thread publishes for the CAN thread (through an rt::Mailbox): the signal
// values of every cyclic message. Trivially copyable, so publishing never allocates.
#include "drivers/can/galibr_messages.hpp"

#include <type_traits>

namespace galibr::firmware {

struct StatusSnapshot {
  drivers::can::StatusSignals status;
  drivers::can::HealthSignals health;
  drivers::can::ResultSignals result;
  drivers::can::QualitySignals quality;
  drivers::can::FitSignals fit;
};
static_assert(std::is_trivially_copyable_v<StatusSnapshot>);

}  // namespace galibr::firmware
