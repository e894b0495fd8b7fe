#pragma once
// Configuration of the whole calibrator as plain structs, one per stage. Loaded from config/*.yaml
// by drivers/io/config_loader.* ; defaults are sensible for both the quadruped and KITTI rigs.
// Stages own their config struct in their own header and it is aggregated here.
#include "core/camera/monocular_sfm.hpp"
#include "core/gpinit/camera_ground.hpp"
#include "core/gpinit/ground_corridor.hpp"
#include "core/gpinit/initial_extrinsic.hpp"
#include "core/gpinit/lidar_frontend.hpp"
#include "core/refine/edge_refiner.hpp"

namespace galibr {

// GP-init's own gates: a GP-init-only result is `converged` only when all of them pass.
struct GpInitGateConfig {
  double max_sigma_roll_pitch_rad = 0.5 * 3.14159265358979323846 / 180.0;
  double max_sigma_yaw_rad = 1.0 * 3.14159265358979323846 / 180.0;
  double max_sigma_translation_m = 0.03;  // every axis; x/y without turns fail this honestly
  // GP-init alone is not `converged` on a translation axis its motion rows observe (source
  // "motion", "ground+motion", "hand-eye"): their lever arm carries the LiDAR odometry's systematic
  // error, which no residual scatter shows (sim quadruped_forest, 1 s chords: lateral 5.9 / 9.6 cm
  // at sigma 2.9 / 3.5 cm on seeds 2 / 4). Such an axis waits for refinement.
  bool motion_translation_converges = false;
};

struct CalibratorPipelineConfig {
  int min_keyframes = 12;            // ready keyframes (both sensors) before GP-init is tried
  int window_keyframes = 8;          // paper's window: this many consecutive keyframes ...
  double window_max_mean_dot = 0.05; // ... with camera planes and mean |v^c · n^c| below this
  int rerun_every_keyframes = 10;    // online: re-run GP-init after this many new keyframes ...
  double rerun_every_s = 2.0;        // ... and this much data time (bounds the online cost of GP-init
                                     // when keyframes come fast; finish() always runs it on everything)
  // Camera plane motion check: the motion direction is the mean over ± this (s) of keyframes, so
  // that it averages a gait cycle (legged robots step at 1-3 Hz) yet stays local on curved paths.
  double ground_motion_half_span_s = 0.5;
  double collapse_ratio = 0.3;       // SfM step vs LiDAR step: |ratio / median - 1| above = collapse
  // Metric scale over keyframe chords of at least this duration (s; 0: single keyframe steps): a
  // walking robot's LiDAR odometry adds +-3-5 cm of gait-periodic error per 0.1 s step, which the
  // per-step ratio counted as path (sim quadruped_forest: scale +2.6 to +6.5 %).
  double scale_chord_s = 1.0;
  // A keyframe step whose LiDAR span holds a scan with an unconstrained translation direction within
  // 60 deg of the travel (|cos| >= this) is not used for the scale nor by GP-init: at least half of
  // that direction's drift goes into the step length. Directions further off tilt the step's
  // direction by at most drift x sin / step; the motion-direction consensus handles those.
  // Above 1: only scans with no odometry update at all count.
  double degenerate_travel_min_cos = 0.5;
  double min_travel_m = 0.5;         // less LiDAR travel = standing still
  double pure_rotation_rad = 0.17;   // turned at least this much without travelling = pure rotation
  int lidar_ground_points = 3000;    // LiDAR ground points kept per scan (subsample)
  int max_lidar_samples = 4000;      // LiDAR history kept (per-scan samples)
  // GP-init history kept (keyframes with both sensors; the oldest are dropped beyond this), so that
  // memory and each GP-init run's cost stay bounded on a robot that drives for hours without the
  // ground windows holding. ~80 kB each (LiDAR ground points + camera points): 600 = ~50 MB.
  int max_gp_keyframes = 600;
  // Refinement keyframes (images + accumulated non-ground LiDAR) handed to core/refine.
  int max_refine_keyframes = 16;
  double refine_accumulate_s = 0.3;  // accumulate non-ground scans within ± this of the image
  int refine_points_per_scan = 20000;
  // How well the LiDAR-camera time offset is known: refine.time_offset_sigma_s (one value for both).
  // Online use (galibrd, `galibr calibrate --online`): data never ends, so conclude as soon as
  // GP-init holds (both ground windows), online_refine_keyframes refinement keyframes are held and
  // the LiDAR has travelled online_min_travel_m (the held keyframes are spread over the whole
  // history, so travel is what gives them different views): refine, then report. Offline (false):
  // GP-init is re-run as data arrives and refinement waits for finish().
  bool conclude_online = false;
  int online_refine_keyframes = 12;
  double online_min_travel_m = 10.0;
};

struct CalibratorConfig {
  // Which stage to stop after: "gp-init" or "refine".
  const char* stop_after = "refine";
  camera::SfmConfig sfm;
  gpinit::CameraGroundConfig camera_ground;
  gpinit::GroundCorridorConfig ground_corridor;  // camera ground candidates: the driven strip only
  gpinit::InitialExtrinsicConfig initial_extrinsic;
  GpInitGateConfig gpinit_gates;
  CalibratorPipelineConfig pipeline;
  refine::RefineConfig refine;
  // The LiDAR front end (odometry, ground, window) that add_scan() runs.
  gpinit::LidarFrontendConfig lidar;
};

}  // namespace galibr
