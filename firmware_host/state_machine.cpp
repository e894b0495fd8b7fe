#include "firmware_host/state_machine.hpp"

namespace galibr::firmware {

using drivers::can::Command;
using drivers::can::WireState;

const char* to_string(DaemonState state) {
  switch (state) {
    case DaemonState::kIdle: return "idle";
    case DaemonState::kCollecting: return "collecting";
    case DaemonState::kWaitingAlignment: return "waiting_alignment";
    case DaemonState::kRefining: return "refining";
    case DaemonState::kConverged: return "converged";
    case DaemonState::kNotConverged: return "not_converged";
    case DaemonState::kFailed: return "failed";
    case DaemonState::kFrozen: return "frozen";
  }
  return "unknown";
}

WireState to_wire(DaemonState state) {
  switch (state) {
    case DaemonState::kIdle: return WireState::kIdle;
    case DaemonState::kCollecting: return WireState::kCollecting;
    case DaemonState::kWaitingAlignment: return WireState::kWaitingAlignment;
    case DaemonState::kRefining: return WireState::kRefining;
    case DaemonState::kConverged: return WireState::kConverged;
    case DaemonState::kNotConverged: return WireState::kNotConverged;
    case DaemonState::kFailed: return WireState::kFailed;
    case DaemonState::kFrozen: return WireState::kFrozen;
  }
  return WireState::kSna;
}

unsigned StateMachine::on_command(Command command) {
  switch (command) {
    case Command::kNone: return kActionNone;
    case Command::kStart:
      if (frozen_) frozen_ = false;
      else started_ = true;
      return kActionNone;
    case Command::kReset:
      frozen_ = false;
      engine_ = CalibratorState::kIdle;
      return kActionResetEngine | kActionDropLiveResult;
    case Command::kFreeze:
      if (state() != DaemonState::kIdle || started_) frozen_ = true;
      return kActionNone;
    case Command::kClear: return kActionClearStore | kActionDropLiveResult;
  }
  return kActionNone;
}

bool StateMachine::on_engine_state(CalibratorState engine) {
  const bool was = concluded();
  engine_ = engine;
  return !was && concluded();
}

bool StateMachine::concluded() const { return is_concluded(engine_); }

DaemonState StateMachine::state() const {
  if (frozen_) return DaemonState::kFrozen;
  switch (engine_) {
    case CalibratorState::kIdle: return DaemonState::kIdle;
    case CalibratorState::kCollecting: return DaemonState::kCollecting;
    case CalibratorState::kWaitingForAlignment: return DaemonState::kWaitingAlignment;
    case CalibratorState::kRefining: return DaemonState::kRefining;
    case CalibratorState::kConverged: return DaemonState::kConverged;
    case CalibratorState::kNotConverged: return DaemonState::kNotConverged;
    case CalibratorState::kFailed: return DaemonState::kFailed;
  }
  return DaemonState::kIdle;
}

}  // namespace galibr::firmware
