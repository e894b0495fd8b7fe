#pragma once
// GP-init's command-line switches, shared by `galibr calibrate` and `galibr gpdiag`
// (defaults: gpinit::InitialExtrinsicConfig's).
#include "core/gpinit/initial_extrinsic.hpp"

#include <CLI/CLI.hpp>

namespace galibr::tools {

struct GpInitOptions {
  double motion_chord = -1;  // < 0: the config's default
  bool pointwise_ground = false;
  bool rows_follow_rotation = false;
  bool no_sigma_model_height = false;
  bool no_sigma_model_rotation = false;
  void apply(gpinit::InitialExtrinsicConfig& cfg) const;
};

// --motion-chord, --pointwise-ground, --rows-follow-rotation, --no-sigma-model-height.
void add_gpinit_options(CLI::App& app, GpInitOptions& o);

}  // namespace galibr::tools
