#include "firmware_host/scripted_engine.hpp"
#include "firmware_host/state_machine.hpp"

#include <gtest/gtest.h>

namespace galibr::firmware {
namespace {

using drivers::can::Command;

// Drives machine + scripted engine the way the calibration thread does.
struct Harness {
  StateMachine machine;
  ScriptedEngine engine;
  int concluded_events = 0;
  Harness(bool auto_start, ScriptedEngineConfig c) : machine(auto_start), engine(c) {}
  void feed(int n) {
    for (int i = 0; i < n; ++i) {
      if (machine.feeding()) engine.add_lidar_sample(LidarGroundSample{});
      if (machine.stepping()) engine.step();
      if (machine.on_engine_state(engine.state())) ++concluded_events;
    }
  }
  void command(Command c) {
    const unsigned a = machine.on_command(c);
    if (a & kActionResetEngine) engine.reset();
    machine.on_engine_state(engine.state());
  }
};

ScriptedEngineConfig script(CalibrationStatus final_status) {
  ScriptedEngineConfig c;
  c.align_after = 3;
  c.refine_after = 6;
  c.finish_after = 9;
  c.result = scripted_demo_result();
  c.result.status = final_status;
  if (final_status != CalibrationStatus::kConverged) c.result.reason_code = ReasonCode::kNoEdges;
  return c;
}

TEST(StateMachine, FullProgressionToConverged) {
  Harness h(true, script(CalibrationStatus::kConverged));
  EXPECT_EQ(h.machine.state(), DaemonState::kIdle);
  h.feed(1);
  EXPECT_EQ(h.machine.state(), DaemonState::kCollecting);
  h.feed(2);
  EXPECT_EQ(h.machine.state(), DaemonState::kWaitingAlignment);
  h.feed(3);
  EXPECT_EQ(h.machine.state(), DaemonState::kRefining);
  h.feed(3);
  EXPECT_EQ(h.machine.state(), DaemonState::kConverged);
  EXPECT_EQ(h.concluded_events, 1);
  EXPECT_FALSE(h.machine.feeding());
  h.feed(10);  // concluded: no more data fed, no second event
  EXPECT_EQ(h.engine.count(), 9);
  EXPECT_EQ(h.concluded_events, 1);
  EXPECT_EQ(to_wire(h.machine.state()), drivers::can::WireState::kConverged);
}

TEST(StateMachine, NotConvergedAndFailedAreTerminalUntilReset) {
  for (auto status : {CalibrationStatus::kNotConverged, CalibrationStatus::kFailed}) {
    Harness h(true, script(status));
    h.feed(9);
    EXPECT_EQ(h.machine.state(),
              status == CalibrationStatus::kFailed ? DaemonState::kFailed : DaemonState::kNotConverged);
    EXPECT_EQ(h.concluded_events, 1);
    h.command(Command::kReset);
    EXPECT_EQ(h.machine.state(), DaemonState::kIdle);
    EXPECT_TRUE(h.machine.feeding());
    h.feed(1);
    EXPECT_EQ(h.machine.state(), DaemonState::kCollecting);
  }
}

TEST(StateMachine, WaitsForStartWhenNotAutoStarted) {
  Harness h(false, script(CalibrationStatus::kConverged));
  h.feed(5);
  EXPECT_EQ(h.machine.state(), DaemonState::kIdle);
  EXPECT_EQ(h.engine.count(), 0);
  h.command(Command::kFreeze);  // nothing to freeze yet
  EXPECT_EQ(h.machine.state(), DaemonState::kIdle);
  h.command(Command::kStart);
  h.feed(4);
  EXPECT_EQ(h.machine.state(), DaemonState::kWaitingAlignment);
}

TEST(StateMachine, FreezeStopsProgressAndStartResumes) {
  Harness h(true, script(CalibrationStatus::kConverged));
  h.feed(4);
  EXPECT_EQ(h.machine.state(), DaemonState::kWaitingAlignment);
  h.command(Command::kFreeze);
  EXPECT_EQ(h.machine.state(), DaemonState::kFrozen);
  h.feed(20);
  EXPECT_EQ(h.engine.count(), 4);
  EXPECT_EQ(h.machine.state(), DaemonState::kFrozen);
  h.command(Command::kStart);
  EXPECT_EQ(h.machine.state(), DaemonState::kWaitingAlignment);
  h.feed(5);
  EXPECT_EQ(h.machine.state(), DaemonState::kConverged);
  h.command(Command::kFreeze);  // freezing a concluded calibration keeps it frozen and reported
  EXPECT_EQ(h.machine.state(), DaemonState::kFrozen);
  h.command(Command::kStart);
  EXPECT_EQ(h.machine.state(), DaemonState::kConverged);
}

TEST(StateMachine, ResetWhileFrozenUnfreezesAndClearAsksForStoreClear) {
  Harness h(true, script(CalibrationStatus::kConverged));
  h.feed(7);
  h.command(Command::kFreeze);
  h.command(Command::kReset);
  EXPECT_EQ(h.machine.state(), DaemonState::kIdle);
  EXPECT_FALSE(h.machine.frozen());
  StateMachine m(true);
  const unsigned a = m.on_command(Command::kClear);
  EXPECT_TRUE(a & kActionClearStore);
  EXPECT_TRUE(a & kActionDropLiveResult);
  EXPECT_FALSE(a & kActionResetEngine);
  EXPECT_EQ(m.on_command(Command::kNone), static_cast<unsigned>(kActionNone));
}

}  // namespace
}  // namespace galibr::firmware
