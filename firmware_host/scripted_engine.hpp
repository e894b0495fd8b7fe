#pragma once
// Deterministic CalibrationEngine for state-machine tests and the daemon's `--engine scripted`:
// Collecting after the first item (or the first step when needs_data = false), WaitingAlignment
// after `align_after` items/steps, Refining after `refine_after`, then the final status after
// `finish_after` (converged with `result`, or not_converged/failed with its reason).
#include "firmware_host/calibration_engine.hpp"

namespace galibr::firmware {

struct ScriptedEngineConfig {
  bool needs_data = true;        // progress counts items (scans + frames); else counts step() calls
  int align_after = 10;
  int refine_after = 20;
  int finish_after = 30;
  CalibrationResult result;      // the final result (its status decides the final state)
};

// The canned result used by `galibrd --engine scripted`: converged, a typical forward camera.
CalibrationResult scripted_demo_result();

class ScriptedEngine : public CalibrationEngine {
 public:
  explicit ScriptedEngine(ScriptedEngineConfig config);
  const char* name() const override { return "scripted"; }
  void add_lidar_sample(const LidarGroundSample&) override { feed(); }
  void add_frame(const CameraFrame&) override { feed(); }
  void step() override;
  void finish() override;
  void reset() override;
  CalibratorState state() const override { return state_; }
  double progress_pct() const override;
  const CalibrationResult& result() const override { return result_; }
  int count() const { return count_; }

 private:
  void feed();
  void advance();
  ScriptedEngineConfig config_;
  CalibratorState state_ = CalibratorState::kIdle;
  CalibrationResult result_;
  int count_ = 0;
};

}  // namespace galibr::firmware
