#pragma once
// GP-init, combined (paper §III-C, generalised to a window): the initial T_camera_lidar from
// the ground planes and motions both sensors observed at the same keyframe times.
//   - rotation: Wahba over paired directions - ground normals n^l <-> n^c, motion directions
//     v^l <-> v^c with the lever-arm term removed, and rotation axes of turns (hand-eye);
//     consensus over keyframes rejects wrong camera planes (vehicle sides, rocks) and bad steps;
//   - translation: linear least squares in [t_lidar_camera, camera scale correction] from
//     (a) the camera's own ground points compared with the LiDAR ground where the camera sees
//     it (one row per keyframe: the local LiDAR plane under the camera's ground points),
//     (b) hand-eye rows on every motion (informative along the lever arm only when turning),
//     (c) no prior in the solve: the eigen-directions the rows do not observe (sigma above
//     observed_sigma_m) keep t = 0 / scale = 1 and get the prior's sigma;
//   - sigma from the residual scatter, inflated for the correlation between keyframes.
// The paper's two-pose form is kept as ground_pose() / combine_ground_poses().
#include "core/pipeline/calibration_result.hpp"
#include "core/types.hpp"

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace galibr::gpinit {

// Everything GP-init needs about one camera keyframe and the LiDAR at the same time.
struct GpKeyframe {
  std::int64_t stamp_ns = 0;
  // LiDAR side (odometry pose interpolated at the keyframe time; plane in that LiDAR frame).
  Isometry3 T_world_lidar = Isometry3::Identity();
  bool lidar_plane_ok = false;
  Vec3 n_l = Vec3::UnitZ();   // unit, up; n·x + d = 0
  double d_l = 0;             // LiDAR height above its ground plane
  std::vector<Vec3> lidar_ground;  // LiDAR ground points (subsampled), LiDAR frame at this time
  // False: the LiDAR odometry was degenerate along the travel in the span of the step from the
  // previous keyframe; that step's LiDAR translation is not used (no motion row, no direction).
  bool lidar_step_ok = true;
  // Camera side (SfM, already metric).
  int segment = 0;
  Isometry3 T_world_camera = Isometry3::Identity();
  bool camera_plane_ok = false;
  Vec3 n_c = -Vec3::UnitY();
  double d_c = 0;
  std::vector<Vec3> camera_ground;  // inliers of the camera plane, camera frame, metric
  int camera_candidates = 0;        // ground candidates of the camera plane fit
  std::string camera_plane_why;     // why the camera plane was rejected (empty when ok)
};

struct InitialExtrinsicConfig {
  double normal_sigma_rad = 0.015;       // starting sigmas (re-estimated from the residuals)
  double motion_sigma_rad = 0.03;
  double axis_sigma_rad_at_1rad = 0.002; // rotation-axis sigma x turn angle
  double min_turn_rad = 0.05;            // a motion counts as a turn above this
  double min_step_m = 0.05;              // shorter LiDAR steps give no direction
  // Motion rows (directions, hand-eye, turn axes) over chords of at least this duration between
  // keyframes of one segment (0: consecutive keyframes). 1 s: a walking robot's LiDAR odometry step
  // error is gait-periodic (cm per 0.1 s step) and averages out over a chord of a few gait cycles;
  // its residual is ~2 x amplitude / chord length for a gait period that does not divide the chord.
  double motion_chord_s = 1.0;
  double consensus_rad = 0.14;           // first pass: camera normals this far off the median are out
  double reject_sigmas = 3.0;            // later passes: residual > max(k·sigma, floor) is out
  double reject_floor_rad = 0.01;
  double local_radius_m = 1.0;           // LiDAR ground near the camera's ground points
  bool local_normals = true;             // rotation from the LiDAR normal of that local ground too
  int min_local_points = 10;
  // Ground rows compare every camera ground point with the LiDAR plane within local_radius_m of that
  // point alone (the LiDAR surface at the point), averaged over the points, instead of the mean
  // camera point with one plane through the LiDAR ground under all of them. `galibr gpdiag` (sim
  // car_rural 1 / 6): the union plane misses the terrain under the camera points by -2.25 / -6.74 cm
  // on the mean, the pointwise planes by 0.04 / 0.07 cm. Off: measured (tenth session, scale still
  // corrected by the rows, car_rural seeds 1-8) h 2.93 / 1.30 / 1.11 / 1.18 / 2.64 / 8.53 / 3.40 /
  // 6.02 -> 3.62 / 1.35 / 1.77 / 1.86 / 4.31 / 13.04 / 2.84 / 5.38 cm: the union plane's bias had been
  // offsetting the rotation's part (pitch x 10 m) and the scale trade; not re-measured with the scale held.
  bool pointwise_ground_rows = false;
  double step_sigma_m = 0.01;            // hand-eye rows: sigma = step_sigma + step_sigma_rel·|p_l|
  double step_sigma_rel = 0.02;
  double prior_sigma_m = 0.5;            // zero prior on the lever arm: the variance reported along the
                                         // directions the data leave unobserved (camera within ~1 m, 2 sigma)
  double scale_prior_sigma = 0.2;        // prior on the camera scale correction (1)
  double keyframe_correlation = 3.0;     // a point is seen by several keyframes: inflate variances
  double observed_sigma_m = 0.1;         // an axis with a larger sigma is reported as source "none"
  // Agreement of the two sensors under the solved rotation (bounds that do not adapt to the data;
  // a solution outside them is not an init: reason subset_disagreement).
  double max_normal_rms_rad = 0.0524;    // 3 deg: kept ground-normal pairs (local patch, both sensors)
  double max_motion_rms_rad = 0.0873;    // 5 deg: kept motion-direction pairs (lever arm removed)
  double max_split_half_rad = 0.0524;    // 3 deg: rotation from the first vs the second half of the keyframes
  int min_planes = 6;
  int min_motions = 5;
  int iterations = 8;
  // Rotation, lever arm and scale solved jointly from every keyframe motion after each alternation
  // (joint_motion.hpp). Off: the alternation's Wahba rotation and its translation (the old result).
  bool joint_lever_arm = true;
  // The joint solve's ground rows relinearised at its own rotation and the solve repeated (3 passes):
  // the height is the one for the reported rotation, but the rows do not pull the rotation.
  // Opt-in (README "Camera GP-init"): with pointwise_ground_rows it meets sim car_rural 1-8 but
  // KITTI h 0.15 -> 0.81 cm and unseen car_urban mean |h| 2.40 -> 3.22 cm.
  bool ground_rows_follow_rotation = false;
  // The joint solve decides its lever-arm directions from turns: tilts (roll/pitch wobble of the
  // motions and of the ground normals) below min_turn_rad are no lever-arm information; unsolved
  // directions get the prior's variance (JointMotionConfig::lever_arm_min_turn_rad,
  // unsolved_variance_is_prior). Sim rover_yard: lateral 10.1 / 1.4 / 0.3 / -8.2 / 13.7 cm at sigma
  // 5.9-8.6 cm -> held at zero (-3.7 / 3.4 / -4.8 / -3.0 / -4.1 cm, sigma 86 cm).
  bool lever_arm_from_turns = true;
  bool unsolved_variance_is_prior = true;
  // Add the height differences of two other ground models (quality gpinit_model_rows_height_m:
  // the ground rows at the reported rotation; gpinit_model_pointwise_height_m: each camera point
  // against the LiDAR plane at that point; both written either way) in quadrature to the height
  // sigma (camera y). The estimate is unchanged. Thirteenth session, `galibr calibrate --stage
  // gp-init` over 54 sims (18 own, 36 of the lead's unseen 100-scan runs): |err_y| / sigma_y > 3 in
  // 4 -> 0 runs, > 2 in 8 -> 4, median 0.44 -> 0.40 (sim car_rural 6: sigma 3.5 -> 12.3 cm for a
  // 7.1 cm error); sigma_y > 5 cm 5 -> 12 runs; with --stage refine all 55 runs and KITTI end
  // identical; KITTI sigma_y 3.04 -> 3.43 cm (README "Camera GP-init").
  bool sigma_model_height = true;
  // Add the joint solve's rotation minus the alternation's (quality gpinit_model_rotation_*_deg,
  // camera axes) in quadrature to the rotation sigmas (the pitch bias of the SfM step directions
  // moves the two apart; quality gpinit_model_elevation_deg is reported, not added). The estimate
  // is unchanged. Thirteenth session, `galibr calibrate --stage gp-init` over 61 sims (12 of the
  // lead's unseen seeds 21-22): |err| / sigma about camera x > 3 in 10 -> 1 runs, > 2 in 21 -> 7,
  // median sigma 0.051 -> 0.086 deg; KITTI sigma about camera y 0.137 -> 0.352 deg (error 0.356);
  // --stage refine identical on KITTI + 11 sims (README "Camera GP-init").
  bool sigma_model_rotation = true;
};

struct InitialExtrinsic {
  bool ok = false;
  ReasonCode reason_code = ReasonCode::kNotEnoughData;
  std::string reason;
  Isometry3 T_camera_lidar = Isometry3::Identity();
  // 1-sigma: translation x y z (m, camera axes), roll pitch yaw (rad) of E = T_est * T_true^-1.
  std::array<double, 6> sigma{{-1, -1, -1, -1, -1, -1}};
  std::array<std::string, 3> translation_source{{"none", "none", "none"}};
  double scale_correction = 1;  // multiply the camera metric by this
  int planes_used = 0, planes_rejected = 0, motions_used = 0, turns_used = 0;
  double max_turn_rad = 0;
  Isometry3 T_ground_lidar = Isometry3::Identity();   // window means, paper's T_g^l and T_g^c
  Isometry3 T_ground_camera = Isometry3::Identity();
  std::vector<bool> plane_kept;  // per input keyframe
  std::map<std::string, double> quality;
};

InitialExtrinsic solve_initial_extrinsic(const std::vector<GpKeyframe>& keyframes,
                                         const InitialExtrinsicConfig& config = {});

// T_ground_sensor of a sensor whose ground plane has unit up-normal `normal` and height `height`
// in its frame, moving along `motion` (ground frame: z = normal, x = motion projected on the
// plane, origin on the plane below the sensor).
Isometry3 ground_pose(const Vec3& normal, double height, const Vec3& motion);

// Paper §III-C: T_camera_lidar = (T_ground_camera)^-1 * T_ground_lidar. Horizontal offsets are
// not observable this way (both ground origins sit below their sensors).
Isometry3 combine_ground_poses(const Isometry3& T_ground_lidar, const Isometry3& T_ground_camera);

}  // namespace galibr::gpinit
