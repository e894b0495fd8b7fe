#include "tools/galibr/lib/gpinit_options.hpp"

namespace galibr::tools {

void GpInitOptions::apply(gpinit::InitialExtrinsicConfig& cfg) const {
  if (motion_chord >= 0) cfg.motion_chord_s = motion_chord;
  if (pointwise_ground) cfg.pointwise_ground_rows = true;
  if (rows_follow_rotation) cfg.ground_rows_follow_rotation = true;
  if (no_sigma_model_height) cfg.sigma_model_height = false;
  if (no_sigma_model_rotation) cfg.sigma_model_rotation = false;
}

void add_gpinit_options(CLI::App& app, GpInitOptions& o) {
  app.add_option("--motion-chord", o.motion_chord,
                 "GP-init: motion rows over keyframe chords of at least this duration (s) "
                 "(initial_extrinsic.motion_chord_s; < 0 = default, 0 = consecutive keyframes)");
  app.add_flag("--pointwise-ground", o.pointwise_ground,
               "A/B: GP-init ground rows per camera point against the LiDAR plane at that point");
  app.add_flag("--rows-follow-rotation", o.rows_follow_rotation,
               "A/B: GP-init's joint solve relinearises its ground rows at its own rotation (rows do not drive it)");
  app.add_flag("--no-sigma-model-height", o.no_sigma_model_height,
               "GP-init's height sigma without the other ground models' height differences (formal only)");
  app.add_flag("--no-sigma-model-rotation", o.no_sigma_model_rotation,
               "GP-init's rotation sigma without the joint-vs-alternation rotation difference (formal only)");
}

}  // namespace galibr::tools
