#include "tools/galibr/lib/gpinit_options.hpp"

namespace galibr::tools {

void GpInitOptions::apply(gpinit::InitialExtrinsicConfig& cfg) const {
  if (motion_chord >= 0) cfg.motion_chord_s = motion_chord;
  if (pointwise_ground) cfg.pointwise_ground_rows = true;
  if (joint_ground_rotation) cfg.joint_ground_rotation = true;
  if (hold_scale) cfg.rows_correct_scale = false;
  if (matched_weights) cfg.local_matched_weights = true;
  if (sigma_floor_halves) cfg.sigma_floor_halves = true;
  if (accumulated_ground) cfg.accumulated_ground = true;
  if (rows_follow_rotation) cfg.ground_rows_follow_rotation = true;
  if (no_sigma_model_height) cfg.sigma_model_height = false;
  if (ground_map_window >= 0) cfg.ground_map_window_s = ground_map_window;
}

void add_gpinit_options(CLI::App& app, GpInitOptions& o) {
  app.add_option("--motion-chord", o.motion_chord,
                 "GP-init: motion rows over keyframe chords of at least this duration (s) "
                 "(initial_extrinsic.motion_chord_s; < 0 = default, 0 = consecutive keyframes)");
  app.add_flag("--pointwise-ground", o.pointwise_ground,
               "A/B: GP-init ground rows per camera point against the LiDAR plane at that point");
  app.add_flag("--joint-ground-rotation", o.joint_ground_rotation,
               "A/B: GP-init's joint solve moves its ground rows with its rotation");
  app.add_flag("--hold-scale", o.hold_scale,
               "A/B: GP-init keeps the chord scale (no correction from its step lengths either)");
  app.add_flag("--matched-weights", o.matched_weights,
               "A/B: GP-init's local LiDAR plane weighted so that every camera ground point counts once");
  app.add_flag("--sigma-floor-halves", o.sigma_floor_halves,
               "GP-init: add half the first/second-half difference in quadrature to the height and camera-x rotation sigmas");
  app.add_flag("--rows-follow-rotation", o.rows_follow_rotation,
               "A/B: GP-init's joint solve relinearises its ground rows at its own rotation (rows do not drive it)");
  app.add_option("--ground-map-window", o.ground_map_window,
                 "GP-init --accumulated-ground: keyframes within +- this many seconds contribute (< 0 = default)");
  app.add_flag("--no-sigma-model-height", o.no_sigma_model_height,
               "A/B: GP-init's height sigma without the other ground models' height differences (formal only)");
  app.add_flag("--accumulated-ground", o.accumulated_ground,
               "A/B: GP-init's LiDAR ground = the keyframe window's ground in the odometry world (closest-range point per cell)");
}

}  // namespace galibr::tools
