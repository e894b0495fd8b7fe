#pragma once
// GP-init's A/B switches as command-line options, shared by `galibr calibrate` and `galibr gpdiag`
// (defaults: gpinit::InitialExtrinsicConfig's).
#include "core/gpinit/initial_extrinsic.hpp"

#include <CLI/CLI.hpp>

namespace galibr::tools {

struct GpInitOptions {
  double motion_chord = -1;  // < 0: the config's default
  bool pointwise_ground = false;
  bool joint_ground_rotation = false;
  bool hold_scale = false;
  bool matched_weights = false;
  bool sigma_floor_halves = false;
  bool accumulated_ground = false;
  bool rows_follow_rotation = false;
  bool no_sigma_model_height = false;
  double ground_map_window = -1;  // < 0: the config's default
  void apply(gpinit::InitialExtrinsicConfig& cfg) const;
};

// --motion-chord, --pointwise-ground, --joint-ground-rotation, --hold-scale, --matched-weights,
// --sigma-floor-halves, --accumulated-ground, --ground-map-window,
// --rows-follow-rotation, --no-sigma-model-height.
void add_gpinit_options(CLI::App& app, GpInitOptions& o);

}  // namespace galibr::tools
