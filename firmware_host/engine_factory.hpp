#pragma once
// --engine NAME -> CalibrationEngine: "calibrator" (galibr::Calibrator, default configuration),
// "scripted" (test harness: canned converged result after ~150 steps, no sensors needed), "idle".
#include "firmware_host/calibration_engine.hpp"

#include <iosfwd>
#include <memory>
#include <string>

namespace galibr::firmware {

std::unique_ptr<CalibrationEngine> make_engine(const std::string& name, const CameraIntrinsics& intrinsics,
                                               std::ostream& log);

}  // namespace galibr::firmware
