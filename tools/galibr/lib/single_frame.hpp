#pragma once
// The edge refinement on ONE LiDAR + camera frame (drivers/opencalib), started from displaced copies
// of the frame's reference extrinsic: what `galibr frame` runs and prints. The LiDAR side is the
// calibrator's (front end on the one scan, its ground / non-ground split); the refiner gets the one
// keyframe with the halves check off (one frame has no halves) and never sees the reference, only
// the starts made from it. Errors are measured against the reference (camera axes, refined minus
// reference).
#include "core/geometry/se3.hpp"
#include "core/refine/edge_refiner.hpp"
#include "drivers/opencalib/opencalib_frame.hpp"

#include <vector>

namespace galibr::tools {

struct SingleFrameOptions {
  int starts = 8;
  double perturb_m = 0.05;    // each start: this translation ...
  double perturb_deg = 1.0;   // ... and this rotation off the reference, in random directions
  unsigned seed = 1;
  bool levels = false;  // also the estimate's error after each coarse-to-fine level (one rerun per level)
};

struct SingleFrameStart {
  Isometry3 T_start = Isometry3::Identity();
  geometry::ExtrinsicError start_error, refined_error;
  refine::RefineResult result;
  std::vector<geometry::ExtrinsicError> level_errors;  // after each level (options.levels), else empty
};

struct SingleFrameReport {
  LidarScan scan;                 // the frame's cloud as a scan (no per-point times: motion unknown)
  int rings = 0;
  double line_spacing_rad = 0;
  bool ground_plane_found = false;
  double ground_height_m = 0;
  std::size_t non_ground_points = 0, ground_points = 0;
  int clusters = 0;
  std::vector<SingleFrameStart> starts;
};

SingleFrameReport refine_single_frame(const drivers::OpenCalibFrame& frame, const SingleFrameOptions& options);

}  // namespace galibr::tools
