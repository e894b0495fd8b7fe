#include "core/refine/edge_refiner.hpp"

namespace galibr::refine {

// Placeholder until the refiner lands (same commit series): never claims convergence.
RefineResult refine_extrinsic(const RefineConfig&, const CameraIntrinsics&,
                              const std::vector<RefineKeyframe>&, const Isometry3& T_init) {
  RefineResult r;
  r.T_camera_lidar = T_init;
  r.status = CalibrationStatus::kNotConverged;
  r.reason_code = ReasonCode::kInternalError;
  r.reason = "edge refinement not implemented yet";
  return r;
}

void apply_to_result(const RefineResult& refine, CalibrationResult& result) {
  result.status = refine.status;
  result.reason_code = refine.reason_code;
  result.reason = refine.reason;
  result.T_camera_lidar = refine.T_camera_lidar;
  result.sigma = refine.sigma;
  for (const auto& [k, v] : refine.quality) result.quality[k] = v;
  result.stage = "refine";
}

}  // namespace galibr::refine
