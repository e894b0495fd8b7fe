#pragma once
// The CAN thread's work: every period, drain received frames (valid GALIBR_COMMAND frames with a
// new alive counter become commands for the calibration thread), read the newest status snapshot
// and send every cyclic message with its own alive counter. tick() allocates nothing.
#include "drivers/can/can_bus.hpp"
#include "drivers/can/galibr_messages.hpp"
#include "firmware_host/status_snapshot.hpp"
#include "rt/counter.hpp"
#include "rt/mailbox.hpp"
#include "rt/spsc_ring.hpp"

#include <atomic>
#include <cstdint>

namespace galibr::firmware {

struct CanReporterCounters {
  rt::Counter ticks;
  rt::Counter frames_sent;
  rt::Counter frames_refused;
  rt::Counter commands_accepted;
  rt::Counter commands_rejected;   // bad CRC / length / unknown command / repeated counter
  rt::Counter commands_dropped;    // command ring full
  rt::Counter overruns;            // periods skipped because the thread was late
};

class CanReporter {
 public:
  CanReporter(drivers::can::CanBus& bus, rt::Mailbox<StatusSnapshot>& snapshots,
              rt::SpscRing<drivers::can::Command>& commands, CanReporterCounters& counters)
      : bus_(bus), snapshots_(snapshots), commands_(commands), counters_(counters) {}

  // One cycle (receive + send all messages). now_ns: CLOCK_MONOTONIC.
  void tick(std::int64_t now_ns);
  // Periodic loop until `stop`, then one final status transmission.
  void run(std::int64_t period_ns, const std::atomic<bool>& stop);

 private:
  void receive();
  void send_all(std::int64_t now_ns);

  drivers::can::CanBus& bus_;
  rt::Mailbox<StatusSnapshot>& snapshots_;
  rt::SpscRing<drivers::can::Command>& commands_;
  CanReporterCounters& counters_;
  StatusSnapshot snapshot_{};
  std::uint8_t alive_[6] = {};
  int last_command_alive_ = -1;
  std::uint64_t error_frames_at_window_ = 0;
  std::int64_t error_window_start_ = 0;
  bool recent_bus_errors_ = false;
};

}  // namespace galibr::firmware
