#pragma once
// The calibrator: one object, driven the same way by the daemon and by `galibr calibrate`.
// Feed it LiDAR scans and camera frames in time order (both on the LiDAR clock); it runs the
// LiDAR stage (deskew, IESKF odometry, TRAVEL ground, plane, ground window), the camera stage
// (tracking, SfM, ground plane, window), GP-init when both windows hold, and refinement when
// enough keyframes are held. No I/O, no threads: the caller decides where work runs.
//
// Contract (owned by the pipeline; stages plug in behind it):
//   Calibrator cal(config, intrinsics);
//   cal.add_scan(scan);  cal.add_frame(frame);   // any interleaving, each stream in time order
//   cal.step();          // runs deferred work (GP-init / refinement) when conditions hold
//   cal.state(); cal.progress(); cal.result();
//   cal.finish();        // end of data: run what can run, then give the final result
#include "core/pipeline/calibration_result.hpp"
#include "core/pipeline/calibrator_config.hpp"
#include "core/types.hpp"

#include <memory>
#include <string>

namespace galibr {

enum class CalibratorState {
  kIdle,                 // nothing received yet
  kCollecting,           // data arriving, windows not yet holding
  kWaitingForAlignment,  // enough data, waiting for the ground windows to hold
  kRefining,             // GP-init done, refinement pending/running
  kConverged,
  kNotConverged,
  kFailed,
};
const char* to_string(CalibratorState state);

struct CalibratorProgress {
  int scans = 0;
  int frames = 0;
  int lidar_window_fill = 0;   // frames in the LiDAR ground window that currently hold
  int camera_window_fill = 0;
  int keyframes = 0;
  double residual_px = -1;     // last refinement residual, -1 when none
  std::string phase;           // human-readable phase for progress output
};

class Calibrator {
 public:
  Calibrator(const CalibratorConfig& config, const CameraIntrinsics& intrinsics);
  ~Calibrator();
  Calibrator(const Calibrator&) = delete;
  Calibrator& operator=(const Calibrator&) = delete;

  void add_scan(const LidarScan& scan);
  void add_frame(const CameraFrame& frame);
  void step();
  CalibrationResult finish();
  void reset();

  CalibratorState state() const;
  CalibratorProgress progress() const;
  const CalibrationResult& result() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace galibr
