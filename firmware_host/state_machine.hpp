#pragma once
// The daemon's state machine. States (reported as GALIBR_STATUS.State):
//   idle -> collecting -> waiting_alignment -> refining -> converged | not_converged | failed
//   any non-idle state -> frozen (FREEZE), frozen -> previous state (START)
// The calibrating states follow the engine (E's Calibrator); the machine adds start/freeze and
// turns commands into actions the daemon carries out:
//   START  : not started -> started (data is fed from now on); frozen -> unfrozen
//   RESET  : engine reset, live result dropped, unfrozen (the persisted calibration stays)
//   FREEZE : stop feeding and stepping the engine; keep reporting what we have
//   CLEAR  : forget the persisted calibration (files renamed *.cleared) and the live result
// Data is fed only while started, not frozen and not concluded; a concluded engine stays
// concluded until RESET.
#include "core/pipeline/calibrator.hpp"
#include "drivers/can/galibr_messages.hpp"

#include <cstdint>

namespace galibr::firmware {

enum class DaemonState : std::uint8_t {
  kIdle,
  kCollecting,
  kWaitingAlignment,
  kRefining,
  kConverged,
  kNotConverged,
  kFailed,
  kFrozen,
};
const char* to_string(DaemonState state);
drivers::can::WireState to_wire(DaemonState state);

enum Action : unsigned {
  kActionNone = 0,
  kActionResetEngine = 1u << 0,
  kActionDropLiveResult = 1u << 1,
  kActionClearStore = 1u << 2,
};

class StateMachine {
 public:
  explicit StateMachine(bool auto_start) : started_(auto_start) {}

  // Returns the actions to carry out (bitwise or of Action).
  unsigned on_command(drivers::can::Command command);
  // Call after every engine step with the engine's state; returns true once when the engine has
  // just concluded (converged / not converged / failed).
  bool on_engine_state(CalibratorState engine);

  DaemonState state() const;
  bool started() const { return started_; }
  bool frozen() const { return frozen_; }
  bool concluded() const;
  bool feeding() const { return started_ && !frozen_ && !concluded(); }
  bool stepping() const { return feeding(); }

 private:
  bool started_;
  bool frozen_ = false;
  CalibratorState engine_ = CalibratorState::kIdle;
};

}  // namespace galibr::firmware
