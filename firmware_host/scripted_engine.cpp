#include "firmware_host/scripted_engine.hpp"

#include <algorithm>

namespace galibr::firmware {
namespace {

class IdleEngine : public CalibrationEngine {
 public:
  const char* name() const override { return "idle"; }
  void add_lidar_sample(const LidarGroundSample&) override { state_ = CalibratorState::kCollecting; }
  void add_frame(const CameraFrame&) override { state_ = CalibratorState::kCollecting; }
  void step() override {}
  void finish() override {
    result_ = CalibrationResult{};
    result_.status = CalibrationStatus::kNotConverged;
    result_.reason_code = ReasonCode::kNotEnoughData;
    result_.reason = "no calibrator linked into this build";
    state_ = CalibratorState::kNotConverged;
  }
  void reset() override {
    state_ = CalibratorState::kIdle;
    result_ = CalibrationResult{};
  }
  CalibratorState state() const override { return state_; }
  double progress_pct() const override { return 0; }
  const CalibrationResult& result() const override { return result_; }

 private:
  CalibratorState state_ = CalibratorState::kIdle;
  CalibrationResult result_;
};

}  // namespace

std::unique_ptr<CalibrationEngine> make_idle_engine() { return std::make_unique<IdleEngine>(); }

CalibrationResult scripted_demo_result() {
  CalibrationResult r;
  r.status = CalibrationStatus::kConverged;
  r.reason_code = ReasonCode::kNone;
  r.reason = "scripted engine (test harness): canned result";
  r.stage = "refine";
  Mat4 m;
  m << 0, -1, 0, 0.05, 0, 0, -1, -0.08, 1, 0, 0, -0.12, 0, 0, 0, 1;
  r.T_camera_lidar.matrix() = m;
  r.sigma = {0.004, 0.006, 0.005, 0.002, 0.003, 0.004};
  r.quality["residual_px"] = 1.25;
  r.quality["inlier_ratio"] = 0.8;
  r.lidar_frames_used = 120;
  r.camera_frames_used = 360;
  return r;
}

ScriptedEngine::ScriptedEngine(ScriptedEngineConfig config) : config_(std::move(config)) {}

void ScriptedEngine::feed() {
  if (config_.needs_data) advance();
}

void ScriptedEngine::step() {
  if (!config_.needs_data) advance();
}

void ScriptedEngine::advance() {
  if (is_concluded(state_)) return;
  ++count_;
  if (count_ >= config_.finish_after) {
    finish();
  } else if (count_ >= config_.refine_after) {
    state_ = CalibratorState::kRefining;
  } else if (count_ >= config_.align_after) {
    state_ = CalibratorState::kWaitingForAlignment;
  } else {
    state_ = CalibratorState::kCollecting;
  }
}

void ScriptedEngine::finish() {
  result_ = config_.result;
  state_ = concluded_state(result_.status);
}

void ScriptedEngine::reset() {
  state_ = CalibratorState::kIdle;
  count_ = 0;
  result_ = CalibrationResult{};
}

double ScriptedEngine::progress_pct() const {
  if (is_concluded(state_)) return 100;
  return std::clamp(100.0 * count_ / std::max(1, config_.finish_after), 0.0, 99.5);
}

}  // namespace galibr::firmware
