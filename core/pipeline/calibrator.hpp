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

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace galibr {

// The LiDAR front end's output for one scan, as the calibrator keeps it. add_scan() produces it
// with the built-in LiDAR stage (core/gpinit/lidar_frontend); add_lidar_sample() accepts it from
// a LiDAR stage that runs elsewhere (tests, external odometry).
struct LidarGroundSample {
  std::int64_t stamp_ns = 0;                 // time of T_world_lidar and of the points
  Isometry3 T_world_lidar = Isometry3::Identity();
  bool plane_ok = false;
  Vec3 normal = Vec3::UnitZ();               // ground plane n.x + d = 0, LiDAR frame, n up
  double d = 0;                              // LiDAR height above the plane
  int window_fill = 0;                       // scans holding in the LiDAR ground window after this one
  std::vector<Eigen::Vector3f> ground;       // ground points (subsampled), LiDAR frame
  std::vector<Eigen::Vector3f> non_ground;   // non-ground points (subsampled), for refinement
  // Degeneracy of this scan's odometry update (lidar::OdometryResult::weak): the translation
  // directions it did not constrain (unit, LiDAR frame), or no update at all (too few matches:
  // every direction follows the motion model).
  int weak_translation_count = 0;
  std::array<Vec3, 3> weak_translation{};
  bool odometry_unconstrained = false;
  // The sensor's scan-line spacing in elevation the odometry measured (rad; 0 = unknown): the
  // refinement's ring-step model of object tops (refine::OcclusionEdgeConfig::ring_step_rad).
  double line_spacing_rad = 0;
};

// True when `s`'s odometry update left a translation direction unconstrained that lies within
// acos(min_cos) of `direction_world` (any direction, unit or not, in the world frame), or made no
// update at all: a step through this scan has its LiDAR translation along `direction_world`
// from the motion model, not from the measurement.
bool degenerate_along(const LidarGroundSample& s, const Vec3& direction_world, double min_cos);

namespace gpinit {
class LidarFrontend;
struct LidarFrameResult;
}  // namespace gpinit

// What add_scan() keeps of one LiDAR front-end result (ground and non-ground points subsampled to
// the pipeline's caps). Public so that a caller running the front end itself (e.g. a test caching
// its outputs) produces exactly the samples add_scan() would.
LidarGroundSample make_lidar_sample(const gpinit::LidarFrontend& frontend, const gpinit::LidarFrameResult& r,
                                    const CalibratorPipelineConfig& config);
// The same, into an existing sample: allocates nothing when `out`'s point vectors already hold
// lidar_ground_points / refine_points_per_scan of capacity (the daemon's preallocated slots).
void fill_lidar_sample(const gpinit::LidarFrontend& frontend, const gpinit::LidarFrameResult& r,
                       const CalibratorPipelineConfig& config, LidarGroundSample* out);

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
// Converged, not converged or failed: the calibrator has given its answer.
bool is_concluded(CalibratorState state);
// The concluded state that reports a result of this status.
CalibratorState concluded_state(CalibrationStatus status);

struct CalibratorProgress {
  int scans = 0;
  int frames = 0;
  int lidar_window_fill = 0;   // frames in the LiDAR ground window that currently hold
  int camera_window_fill = 0;
  int keyframes = 0;
  double residual_px = -1;     // last refinement residual, -1 when none
  std::string phase;           // human-readable phase for progress output
};

// One camera keyframe of the metric camera trajectory (see Calibrator::camera_trajectory()).
struct CameraTrajectoryPose {
  std::int64_t stamp_ns = 0;
  std::uint32_t frame_index = 0;
  int segment = 0;       // SfM scale segment
  bool scaled = false;   // false: no metric scale for its segment (pose chained by LiDAR motion)
  Isometry3 T_world_camera = Isometry3::Identity();  // world = first keyframe's camera frame
  // The inputs of T_world_camera, for evaluation: the SfM pose in its own segment frame and scale,
  // the metric scale applied to it (0 when not scaled), and the LiDAR odometry at the keyframe time.
  Isometry3 T_segment_camera = Isometry3::Identity();
  double scale = 0;
  Isometry3 T_world_lidar = Isometry3::Identity();
};

class Calibrator {
 public:
  Calibrator(const CalibratorConfig& config, const CameraIntrinsics& intrinsics);
  ~Calibrator();
  Calibrator(const Calibrator&) = delete;
  Calibrator& operator=(const Calibrator&) = delete;

  void add_scan(const LidarScan& scan);
  void add_frame(const CameraFrame& frame);
  // Alternative to add_scan() when the LiDAR stage runs outside (one sample per scan, in order).
  void add_lidar_sample(const LidarGroundSample& sample);
  void step();
  CalibrationResult finish();
  void reset();

  CalibratorState state() const;
  CalibratorProgress progress() const;
  const CalibrationResult& result() const;
  // Metric camera trajectory of the keyframes seen so far (SfM scaled by the LiDAR odometry over the
  // same intervals; SfM segments chained by the LiDAR motion through the current extrinsic).
  std::vector<CameraTrajectoryPose> camera_trajectory() const;
  // The keyframes the last GP-init run used (metric camera side, LiDAR side), for diagnostics and tests.
  const std::vector<gpinit::GpKeyframe>& gp_keyframes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace galibr
