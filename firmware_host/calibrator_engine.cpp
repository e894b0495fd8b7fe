#include "firmware_host/calibrator_engine.hpp"

#include <algorithm>

namespace galibr::firmware {
namespace {

class CalibratorEngine : public CalibrationEngine {
 public:
  CalibratorEngine(const CalibratorConfig& config, const CameraIntrinsics& intrinsics)
      : config_(config), calibrator_(config, intrinsics) {}
  const char* name() const override { return "calibrator"; }
  void add_lidar_sample(const LidarGroundSample& sample) override { calibrator_.add_lidar_sample(sample); }
  void add_frame(const CameraFrame& frame) override { calibrator_.add_frame(frame); }
  void step() override { calibrator_.step(); }
  void finish() override { calibrator_.finish(); }
  void reset() override { calibrator_.reset(); }
  CalibratorState state() const override { return calibrator_.state(); }
  const CalibrationResult& result() const override { return calibrator_.result(); }

  // Coarse progress for the CAN status: collecting 0-40 % (keyframes towards the minimum),
  // waiting for alignment 40-80 % (ground windows filling), refining 80-99 %, concluded 100 %.
  double progress_pct() const override {
    const CalibratorProgress p = calibrator_.progress();
    const double min_kf = std::max(1, config_.pipeline.min_keyframes);
    const double window = std::max(1, config_.pipeline.window_keyframes);
    switch (calibrator_.state()) {
      case CalibratorState::kIdle: return 0;
      case CalibratorState::kCollecting: return 40.0 * std::min(1.0, p.keyframes / min_kf);
      case CalibratorState::kWaitingForAlignment:
        return 40.0 + 40.0 * std::min(1.0, (p.lidar_window_fill + p.camera_window_fill) / (2 * window));
      case CalibratorState::kRefining: return 90;
      default: return 100;
    }
  }

 private:
  CalibratorConfig config_;
  Calibrator calibrator_;
};

}  // namespace

std::unique_ptr<CalibrationEngine> make_calibrator_engine(const CalibratorConfig& config,
                                                          const CameraIntrinsics& intrinsics) {
  return std::make_unique<CalibratorEngine>(config, intrinsics);
}

}  // namespace galibr::firmware
