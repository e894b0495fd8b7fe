#pragma once
// Edge-matching refinement (paper §III-C): LiDAR occlusion edges (camera view) against ELSED image
// segments, point-to-line distance, Huber kernel, Levenberg-Marquardt on se(3) with the left
// perturbation T <- exp(xi) * T, over many keyframes, with re-association coarse to fine (search radius
// shrinking; occlusion edges recomputed with the updated estimate at each level). Per-axis sigma from
// the Gauss-Newton Hessian (cluster-robust, scaled by the residuals), a per-DOF observability figure,
// and the quality gates (quality_gates.hpp) deciding converged / not_converged.
//
// Entry point for the pipeline (E):
//   refine::RefineResult r = refine::refine_extrinsic(cfg, intrinsics, keyframes, T_init);
#include "core/pipeline/calibration_result.hpp"
#include "core/refine/elsed_detector.hpp"
#include "core/refine/occlusion_edges.hpp"
#include "core/refine/quality_gates.hpp"
#include "core/types.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <array>
#include <map>
#include <string>
#include <vector>

namespace galibr::refine {

// One keyframe: the camera image and the non-ground LiDAR points (already accumulated over nearby
// scans with odometry and expressed in THIS keyframe's LiDAR frame, time-aligned to the image).
struct RefineKeyframe {
  cv::Mat image;                            // 8-bit gray or BGR, raw (distorted) camera image
  std::vector<Eigen::Vector3f> points;      // non-ground points, LiDAR frame at the image time
  std::vector<Eigen::Vector3f> ground;      // optional: ground points (occupy depth, never edges)
  std::int64_t stamp_ns = 0;
  // The LiDAR's motion at the image time, in the LiDAR frame at that time (m/s, rad/s). If the
  // image was really taken at stamp + dt (a LiDAR-camera time offset), a point p is seen where the
  // LiDAR frame at stamp + dt has it: p - dt * (velocity + angular_velocity x p) to first order.
  // has_motion = false: not known; the time offset is then not estimated (see RefineConfig).
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
  bool has_motion = false;
};

struct RefineConfig {
  ElsedConfig elsed;
  OcclusionEdgeConfig occlusion;
  QualityGateConfig gates;
  std::vector<double> search_radii_px{30, 15, 8, 4};  // coarse-to-fine association radii
  double max_angle_rad = 0.35;       // edge tangent vs segment direction
  double min_segment_length_px = 20; // shorter ELSED segments are not used
  double segment_end_margin_px = 3;  // a point may project this far beyond a segment end
  double huber_fraction = 0.25;      // Huber threshold = max(huber_min_px, fraction * radius)
  double huber_min_px = 1.0;
  bool cauchy = true;                // Cauchy kernel (redescending) instead of Huber, same scale
  double rotation_only_above_px = 20;  // levels with a larger radius solve for the rotation only
  // Coarse levels from the start's sigma (refine_extrinsic with a start sigma; off by default). The
  // coarse levels above solve for the rotation because a start 1.5-2 deg off dominates the pixel
  // offsets there. GP-init's start is the other way round: its rotation is known to 0.1-0.2 deg, its
  // horizontal lever arm not at all (a zero prior, sigma ~0.9 m), and a rotation-only level turns the
  // lever-arm error into a rotation error (simulated car_rural 9: heading 0.04 -> 0.52 deg at the
  // 30 px level with the forward 23 cm off; the translation levels then follow the x / heading valley
  // to x +25 cm). With this on and a start sigma given, the coarse levels solve for the start's weak
  // translation axes (sigma above coarse_weak_translation_sigma_m) with the rotation held at the
  // start, when there is such an axis; otherwise for the rotation as before. Not the default: on
  // KITTI both halves then agree on a forward / lateral error of 3 cm at a model sigma of ~1 cm and
  // the run is reported converged 3.05 cm off (README "Edge refinement", thirteenth session).
  bool coarse_levels_solve_weak_translation = false;
  double coarse_weak_translation_sigma_m = 0.05;
  int iterations_per_level = 20;
  // A level ends when a step taken with fresh associations is below both (0.5 mm / 0.003 deg: 40x
  // below the 2 cm / 0.3 deg target
  // (the earlier 1e-5 m / 1e-6 rad was never reached with re-association each
  // iteration, so every level ran its 20 iterations).
  double step_tolerance_m = 5e-4;
  double step_tolerance_rad = 5e-5;
  int reassociate_every = 3;         // LM steps between re-associations within a level
  int step_extensions = 3;           // an accepted step is repeated up to this often while the cost falls
  int max_points_per_keyframe = 4000;  // edge points kept per keyframe (uniform subsample)
  // Diagnostic: false drops the silhouette points whose background lies above them in the image
  // (object tops: normal within ~45 deg of image up), where the topmost LiDAR ring sits below the
  // true edge. Used to test whether the tops cause the camera-down (y) bias; default on (all edges).
  bool use_top_silhouettes = true;
  bool check_subsets = true;         // refine two disjoint keyframe halves and compare
  // How the keyframes (in time order) are split into the two halves. Interleaved (even / odd
  // keyframes, default): each half spans the whole run. Chronological: the first half of the run
  // against the second; it sees an extrinsic that changed during the run (a bumped sensor), which
  // even / odd halves share (simulated car_urban seed 1 with a mid-run bump: refined 7.9 cm / 1.5 deg
  // off, halves 3.2 cm apart against the 3 cm limit; chronological 6.1 cm / 1.8 deg), but each half
  // then sees only part of the route: on KITTI the two GP-init-sized starts that converge within
  // 1.5 cm with even / odd halves end with sigma x 8.1 / 2.2 cm from the chronological floor
  // (seventh session). Opt-in until a bump can be told from a weak half.
  enum class SubsetSplit { kInterleaved, kChronological };
  SubsetSplit subset_split = SubsetSplit::kInterleaved;
  // The halves start from the start extrinsic displaced by +/- these on every axis (camera frame,
  // left perturbation): 2 x 4 cm x sqrt(3) = 14 cm and 0.7 deg apart, well above the subset gate
  // (3 cm / 0.3 deg), so they agree only where the edges pull both to the same place.
  double subset_start_offset_m = 0.04;
  double subset_start_offset_rad = 0.2 * 3.14159265358979323846 / 180.0;
  int min_keyframes = 2;
  // Where the halves' displaced starts are centred: the full solution (true) or the start extrinsic.
  bool subset_start_from_solution = false;
  // Sigma per axis is at least half the halves' disagreement on that axis (see refine_extrinsic).
  bool subset_sigma_floor = true;
  // The LiDAR-camera time offset dt (s) is a 7th parameter with a Gaussian prior N(0, sigma^2)
  // whenever every keyframe has its motion (RefineKeyframe::has_motion) and sigma > 0 (0 = dt fixed
  // at 0). sigma is how well the rig's LiDAR-camera time offset is known: 5 ms is the daemon's
  // clock-offset jitter bound (daemon.time_sync.max_offset_jitter_ms). The translation sigma is then
  // the marginal with dt free: along a constant straight motion it stays ~ speed * sigma (the edges
  // cannot tell a lever arm from a time offset there); speed changes and turns separate them. When
  // dt cannot be estimated, the calibrator bounds the translation by speed * sigma instead
  // (core/refine/time_offset_confound.hpp).
  double time_offset_sigma_s = 0.005;
  // Whether dt is estimated at all (else held at 0 and the calibrator bounds the translation by
  // speed * time_offset_sigma_s). Off by default: on the simulator, whose true offset is 0, the
  // estimate came out at -5...+16 ms and absorbed other model errors; on car_urban seed 1 (60 scans)
  // it gave dt 15.5 +- 1.8 ms and a translation 7 cm off that both halves shared, reported as
  // converged. It stays off until its bias is understood. Seventh session (200 scans, 32 keyframes):
  // dt -4.1...+3.2 ms on nine simulations with a true offset of 0 (4 of 9 beyond 2 sigma), 7.9 +- 1.9 ms
  // for a true 15 ms, and on KITTI it reported converged 4.7 cm / 0.31 deg off (dt -9 ms, both halves
  // in the same x/heading minimum), where with dt held at 0 the run is not converged.
  bool estimate_time_offset = false;
  // In the LM cost the prior is weighted as (prior_px / sigma)^2 * dt^2 / 2 against the residuals
  // (px^2): prior_px is the pixel noise the prior is scaled to. The reported sigma uses the
  // residuals' own scale and the cluster sandwich (see uncertainty()).
  double time_offset_prior_px = 1.0;
  double max_time_offset_step_s = 0.005;  // trust region of one LM step on dt
  // Basin search over the start's weak translation axes (refine_extrinsic with a start sigma).
  // GP-init gives the horizontal lever arm as a zero prior with a large sigma (~0.5 m per LiDAR
  // axis): 40 cm forward is 15-25 px at the image sides on near objects, outside the basin of the
  // point-to-line LM. After the rotation-only levels, every camera-frame translation axis whose
  // start sigma exceeds basin_search_min_sigma_m is searched over +-basin_search_range_sigma sigma
  // (at most +-basin_search_max_m) by a truncated, orientation-binned chamfer cost of the level's
  // edge points against the image segments (distance transforms, no association), first on a grid
  // of basin_search_coarse_step_m, then of basin_search_fine_step_m around the best; the finer
  // levels start from the best. The halves of the subset check run the same search from their own
  // displaced starts, so their agreement still tests the data, not the search.
  // Off by default: on fresh car simulations it brought the full solution's forward error from
  // 17-40 cm to 0.2-0.7 cm, but on KITTI (no initial guess) it took both halves into the same
  // x/heading-coupled minimum (x 5.9 cm, heading 0.44 deg) and that was reported converged; searched
  // before the rotation-only level instead, KITTI still ended 5.2 cm off (not converged).
  bool basin_search = false;
  double basin_search_min_sigma_m = 0.05;
  double basin_search_range_sigma = 2.0;
  double basin_search_max_m = 1.0;
  double basin_search_coarse_step_m = 0.10;
  double basin_search_fine_step_m = 0.025;
  double basin_search_truncation_px = 8.0;  // chamfer distance cap (a point farther is "no edge")
  int basin_search_points_per_keyframe = 600;
};

// What one coarse-to-fine level ended with (diagnostics).
struct LevelStats {
  double radius_px = 0;
  int edge_points = 0;  // occlusion edge points extracted with the level's start estimate
  int matches = 0;      // associated at the end of the level
  double rms_px = -1;   // RMS point-to-line distance of the matches
  int iterations = 0;   // LM iterations the level ran
};

struct RefineResult {
  CalibrationStatus status = CalibrationStatus::kNotConverged;
  ReasonCode reason_code = ReasonCode::kNotEnoughData;
  std::string reason;
  Isometry3 T_camera_lidar = Isometry3::Identity();
  // 1-sigma of the error E = T_est * T_true^-1: translation x y z (m), roll pitch yaw (rad), i.e.
  // in the axes the paper's error metric (geometry::extrinsic_error) uses.
  std::array<double, 6> sigma{{-1, -1, -1, -1, -1, -1}};
  // Per-DOF observability in [0,1]: sqrt of the axis' marginal information (1 / (H^-1)_ii) relative
  // to the mean diagonal information of its group (translations / rotations); 0 = not observable.
  // Also the smallest eigenvalue of the normalised Hessian D H D, D = diag(H)^-1/2.
  std::array<double, 6> observability{{0, 0, 0, 0, 0, 0}};
  double min_normalised_eigenvalue = 0;
  // The estimated LiDAR-camera time offset (the points are taken at image stamp + dt) and its
  // 1-sigma; estimated = false when it was held at 0 (no motion given or no prior configured).
  bool time_offset_estimated = false;
  double time_offset_s = 0;
  double time_offset_sigma_s = -1;
  QualityFigures figures;
  int keyframes_used = 0;
  int levels_run = 0;
  int iterations = 0;
  std::vector<LevelStats> level_stats;  // full problem, one per level run
  // Basin search of the full problem (when run): the translation offset it chose (camera frame, m,
  // left perturbation after the rotation-only levels) and the candidates it scored.
  bool basin_searched = false;
  Vec3 basin_offset_m = Vec3::Zero();
  int basin_candidates = 0;
  Isometry3 T_half_a = Isometry3::Identity();  // subset check results (when run)
  Isometry3 T_half_b = Isometry3::Identity();
  std::map<std::string, double> quality;  // flat figures for CalibrationResult::quality
};

RefineResult refine_extrinsic(const RefineConfig& config, const CameraIntrinsics& intrinsics,
                              const std::vector<RefineKeyframe>& keyframes,
                              const Isometry3& T_camera_lidar_init);
// The same with the start's 1-sigma per axis (x y z m, roll pitch yaw rad; camera axes of the error,
// as RefineResult::sigma): translation axes above config.basin_search_min_sigma_m are searched
// (RefineConfig::basin_search). The overload above searches nothing.
RefineResult refine_extrinsic(const RefineConfig& config, const CameraIntrinsics& intrinsics,
                              const std::vector<RefineKeyframe>& keyframes,
                              const Isometry3& T_camera_lidar_init, const std::array<double, 6>& start_sigma);

// Copies status, reason and quality into a CalibrationResult; T, sigma and translation sources
// ("edges") only when converged (otherwise the earlier estimate is kept and the reason says why).
void apply_to_result(const RefineResult& refine, CalibrationResult& result);

}  // namespace galibr::refine
