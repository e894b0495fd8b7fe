#include "firmware_host/engine_factory.hpp"

#include "firmware_host/calibrator_engine.hpp"
#include "firmware_host/scripted_engine.hpp"

#include <ostream>

namespace galibr::firmware {

std::unique_ptr<CalibrationEngine> make_engine(const std::string& name, const CameraIntrinsics& intrinsics,
                                               std::ostream& log) {
  if (name == "scripted") {
    ScriptedEngineConfig c;
    c.needs_data = false;  // progresses with steps, no sensors needed
    c.align_after = 50;
    c.refine_after = 100;
    c.finish_after = 150;
    c.result = scripted_demo_result();
    return std::make_unique<ScriptedEngine>(c);
  }
  if (name == "calibrator") {
    if (intrinsics.fx <= 0 || intrinsics.width <= 0)
      log << "galibrd: warning: no camera intrinsics (camera.intrinsics in the config); the calibrator cannot "
             "use camera frames\n";
    CalibratorConfig config;
    config.pipeline.conclude_online = true;  // live data never ends: conclude when ready
    return make_calibrator_engine(config, intrinsics);
  }
  return make_idle_engine();
}

}  // namespace galibr::firmware
