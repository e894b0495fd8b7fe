#pragma once
// galibrd's runtime: five threads wired by rings and pools.
//   LiDAR thread  (SCHED_FIFO): LidarSource -> scan pool channel
//   LiDAR front end (SCHED_OTHER): scans -> core LiDAR front end (deskew, IESKF, TRAVEL, plane,
//                  window) -> LiDAR sample pool channel
//   camera thread (SCHED_FIFO): CameraSource -> frame pool channel
//   calibration   (SCHED_OTHER, nice +5): commands -> state machine; samples/frames -> engine
//                  (camera tracking + SfM run here); engine.step() (deferred GP-init /
//                  refinement); persistence; health; status snapshot -> mailbox
//   CAN thread    (SCHED_FIFO): mailbox -> cyclic frames; received commands -> command ring
// Threads that cannot get their real-time settings run anyway (reported, RtDegraded flag).
#include "drivers/can/can_bus.hpp"
#include "firmware_host/calibration_engine.hpp"
#include "firmware_host/calibration_store.hpp"
#include "firmware_host/can_reporter.hpp"
#include "firmware_host/daemon_config.hpp"
#include "firmware_host/sensor_stages.hpp"
#include "firmware_host/sources.hpp"

#include <atomic>
#include <iosfwd>
#include <memory>
#include <string>

namespace galibr::firmware {

struct DaemonRunOptions {
  double exit_after_s = 0;     // > 0: stop after this long
  bool exit_when_done = false; // stop once the calibration has concluded (and was persisted)
};

struct DaemonSummary {
  std::string final_state;
  std::uint64_t can_ticks = 0;
  std::uint64_t can_frames_sent = 0;
  std::uint64_t commands_accepted = 0;
  std::uint64_t scans = 0, frames = 0;
  std::uint64_t scans_dropped = 0, frames_dropped = 0;  // at the scan / frame channel
  std::uint64_t samples_dropped = 0;                     // LiDAR samples, at the sample channel
  std::uint64_t scans_processed = 0;                     // by the LiDAR front end
  double frontend_mean_ms = 0, frontend_max_ms = 0;      // LiDAR front end per scan (wall)
  bool persisted = false;
};

class Daemon {
 public:
  // Sources may be null (not configured). Everything is preallocated here.
  Daemon(const DaemonConfig& config, std::unique_ptr<drivers::can::CanBus> bus, std::unique_ptr<LidarSource> lidar,
         std::unique_ptr<CameraSource> camera, std::unique_ptr<CalibrationEngine> engine, std::ostream& log);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Runs until `stop` becomes true (signal) or an exit condition of `options` holds; joins all
  // threads (the CAN thread sends a final status) and returns a summary.
  DaemonSummary run(const std::atomic<bool>& stop, const DaemonRunOptions& options);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace galibr::firmware
