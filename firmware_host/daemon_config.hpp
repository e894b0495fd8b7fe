#pragma once
// galibrd settings as plain structs, loaded from a rig config YAML (config/*.yaml). Unknown keys
// outside `daemon`, `lidar`, `camera` are left to other loaders. Every error names the file and
// the key: "config/x.yaml: daemon.threads.can.priority: expected an integer in 1..99, got 'high'".
#include "core/types.hpp"
#include "rt/thread_setup.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>

namespace galibr::firmware {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ThreadSettings {
  rt::SchedPolicy policy = rt::SchedPolicy::kOther;
  int priority = 0;
  int nice = 0;
  int cpu = -1;
};

struct DaemonConfig {
  std::string rig;
  // lidar
  std::string lidar_source;     // e.g. udp:0.0.0.0:7502 ("" = none)
  std::string lidar_metadata;
  double lidar_rate_hz = 10;
  std::size_t max_points = 131072;
  // camera
  std::string camera_source;    // v4l2:/dev/videoN | frames:DIR ("" = none)
  int camera_width = 0, camera_height = 0;
  double camera_fps = 30;
  bool camera_gray = true;
  CameraIntrinsics intrinsics;
  // daemon
  std::string state_dir = "./galibr-state";
  bool auto_start = true;
  std::string can_backend = "log:galibr-can.log";
  std::uint32_t can_bitrate = 500000;
  int can_period_ms = 100;
  ThreadSettings can_thread{rt::SchedPolicy::kFifo, 80, 0, -1};
  ThreadSettings lidar_thread{rt::SchedPolicy::kFifo, 70, 0, -1};
  ThreadSettings camera_thread{rt::SchedPolicy::kFifo, 65, 0, -1};
  // LiDAR front end (odometry, ground): compute, not latency; above the calibration thread.
  ThreadSettings lidar_frontend_thread{rt::SchedPolicy::kOther, 0, 0, -1};
  ThreadSettings calibration_thread{rt::SchedPolicy::kOther, 0, 5, -1};
  bool lock_memory = false;
  int scan_slots = 8;  // 0.8 s of 10 Hz scans: a calibrator needs every scan (a gap breaks the odometry), not low latency
  int frame_slots = 16;
  int sample_slots = 16;  // LiDAR front-end results (front-end thread -> calibration)
  int command_slots = 16;
  int lidar_timeout_ms = 300;
  int camera_timeout_ms = 200;
  bool estimate_clock_offset = true;  // time_sync.mode: estimate | none
  double max_offset_jitter_ms = 5;
  double max_abs_offset_ms = 20;
  // Replay (HIL, --end-when-idle): a stream silent this long after its first item has ended
  // (0 = live: a silent sensor is a health problem, not the end of the data).
  int end_when_idle_ms = 0;
};

// Throws ConfigError naming the file and key.
DaemonConfig load_daemon_config(const std::string& path);
DaemonConfig parse_daemon_config(const std::string& yaml_text, const std::string& where);

}  // namespace galibr::firmware
