#pragma once
// What the daemon's calibration thread drives. The production implementation wraps
// galibr::Calibrator (core/pipeline/calibrator.hpp); tests and the HIL harness can use the
// scripted engine (scripted_engine.hpp), whose progression is known in advance.
#include "core/pipeline/calibration_result.hpp"
#include "core/pipeline/calibrator.hpp"
#include "core/types.hpp"

#include <memory>
#include <string>

namespace galibr::firmware {

class CalibrationEngine {
 public:
  virtual ~CalibrationEngine() = default;
  virtual const char* name() const = 0;
  // One LiDAR front-end result per scan (the daemon runs the front end in its own thread).
  virtual void add_lidar_sample(const LidarGroundSample& sample) = 0;
  virtual void add_frame(const CameraFrame& frame) = 0;
  virtual void step() = 0;     // deferred work (GP-init / refinement) when conditions hold
  virtual void finish() = 0;   // end of data: conclude
  virtual void reset() = 0;
  virtual CalibratorState state() const = 0;
  virtual double progress_pct() const = 0;  // 0..100
  virtual const CalibrationResult& result() const = 0;
};

// A stand-in that accepts data and never concludes (used when no calibrator is linked).
std::unique_ptr<CalibrationEngine> make_idle_engine();

}  // namespace galibr::firmware
