#include "firmware_host/can_reporter.hpp"

#include "drivers/can/can_layout.hpp"
#include "rt/monotonic_time.hpp"
#include "rt/periodic_timer.hpp"

namespace galibr::firmware {

using namespace drivers::can;

void CanReporter::receive() {
  CanFrame frames[8];
  for (;;) {
    const int n = bus_.receive(frames, 8);
    for (int i = 0; i < n; ++i) {
      if (frames[i].id() != kCommandId || frames[i].extended()) continue;  // not for us
      Command command;
      if (!decode_command(frames[i], &command)) {
        counters_.commands_rejected.add();
        continue;
      }
      const int alive = alive_counter(frames[i]);
      if (alive == last_command_alive_) {  // repeated frame: already honoured
        counters_.commands_rejected.add();
        continue;
      }
      last_command_alive_ = alive;
      if (commands_.try_push(command)) counters_.commands_accepted.add();
      else counters_.commands_dropped.add();
    }
    if (n < 8) break;
  }
}

void CanReporter::send_all(std::int64_t now_ns) {
  snapshots_.read(&snapshot_);
  // Bus errors are known here only (this thread owns the bus): flag them for one second.
  const CanBusStats stats = bus_.stats();
  if (now_ns - error_window_start_ >= 1'000'000'000) {
    recent_bus_errors_ = stats.errors.error_frames != error_frames_at_window_;
    error_frames_at_window_ = stats.errors.error_frames;
    error_window_start_ = now_ns;
  }
  snapshot_.status.can_bus_errors = recent_bus_errors_ || stats.errors.bus_off > 0;
  const CanFrame frames[6] = {
      encode_status(snapshot_.status, alive_[0]),       encode_health(snapshot_.health, alive_[1]),
      encode_result_trans(snapshot_.result, alive_[2]), encode_result_rot(snapshot_.result, alive_[3]),
      encode_quality(snapshot_.quality, alive_[4]),     encode_fit(snapshot_.fit, alive_[5]),
  };
  for (int i = 0; i < 6; ++i) {
    alive_[i] = static_cast<std::uint8_t>((alive_[i] + 1) & 0x0F);
    if (bus_.send(frames[i])) counters_.frames_sent.add();
    else counters_.frames_refused.add();
  }
}

void CanReporter::tick(std::int64_t now_ns) {
  receive();
  send_all(now_ns);
  counters_.ticks.add();
}

void CanReporter::run(std::int64_t period_ns, const std::atomic<bool>& stop) {
  rt::PeriodicTimer timer(period_ns, rt::monotonic_ns());
  while (!stop.load(std::memory_order_acquire)) {
    tick(rt::monotonic_ns());
    const std::uint32_t skipped = timer.wait();
    if (skipped) counters_.overruns.add(skipped);
  }
  tick(rt::monotonic_ns());  // final status after shutdown was requested
}

}  // namespace galibr::firmware
