#pragma once
// CalibrationEngine over the pipeline's galibr::Calibrator (core/pipeline/calibrator.hpp).
#include "firmware_host/calibration_engine.hpp"

#include <memory>

namespace galibr::firmware {

std::unique_ptr<CalibrationEngine> make_calibrator_engine(const CalibratorConfig& config,
                                                          const CameraIntrinsics& intrinsics);

}  // namespace galibr::firmware
