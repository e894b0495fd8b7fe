// GP-init's command-line A/B switches (`galibr calibrate` / `gpdiag`): no option leaves the
// config's defaults, and each switch sets exactly its own field.
#include "tools/galibr/lib/gpinit_options.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace galibr::tools {
namespace {

gpinit::InitialExtrinsicConfig parsed(std::vector<std::string> args) {
  CLI::App app;
  GpInitOptions o;
  add_gpinit_options(app, o);
  args.insert(args.begin(), "galibr");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  gpinit::InitialExtrinsicConfig cfg;
  o.apply(cfg);
  return cfg;
}

TEST(GpInitOptions, NoOptionKeepsTheDefaults) {
  const gpinit::InitialExtrinsicConfig d, c = parsed({});
  EXPECT_EQ(c.motion_chord_s, d.motion_chord_s);
  EXPECT_EQ(c.pointwise_ground_rows, d.pointwise_ground_rows);
  EXPECT_EQ(c.joint_ground_rotation, d.joint_ground_rotation);
  EXPECT_EQ(c.rows_correct_scale, d.rows_correct_scale);
  EXPECT_EQ(c.local_matched_weights, d.local_matched_weights);
  EXPECT_EQ(c.sigma_floor_halves, d.sigma_floor_halves);
  EXPECT_EQ(c.accumulated_ground, d.accumulated_ground);
  EXPECT_EQ(c.ground_map_window_s, d.ground_map_window_s);
  EXPECT_EQ(c.ground_rows_follow_rotation, d.ground_rows_follow_rotation);
  EXPECT_EQ(c.sigma_model_height, d.sigma_model_height);
}

TEST(GpInitOptions, EachSwitchSetsItsOwnField) {
  const gpinit::InitialExtrinsicConfig d;
  const auto mw = parsed({"--matched-weights"});
  EXPECT_NE(mw.local_matched_weights, d.local_matched_weights);
  EXPECT_EQ(mw.pointwise_ground_rows, d.pointwise_ground_rows);
  EXPECT_EQ(mw.joint_ground_rotation, d.joint_ground_rotation);
  const auto pw = parsed({"--pointwise-ground"});
  EXPECT_TRUE(pw.pointwise_ground_rows);
  EXPECT_EQ(pw.local_matched_weights, d.local_matched_weights);
  EXPECT_TRUE(parsed({"--joint-ground-rotation"}).joint_ground_rotation);
  EXPECT_FALSE(parsed({"--hold-scale"}).rows_correct_scale);
  EXPECT_DOUBLE_EQ(parsed({"--motion-chord", "0.5"}).motion_chord_s, 0.5);
  const auto sf = parsed({"--sigma-floor-halves"});
  EXPECT_NE(sf.sigma_floor_halves, d.sigma_floor_halves);
  EXPECT_EQ(sf.local_matched_weights, d.local_matched_weights);
  const auto ag = parsed({"--accumulated-ground", "--ground-map-window", "1.5"});
  EXPECT_NE(ag.accumulated_ground, d.accumulated_ground);
  EXPECT_DOUBLE_EQ(ag.ground_map_window_s, 1.5);
  EXPECT_EQ(ag.ground_rows_follow_rotation, d.ground_rows_follow_rotation);
  const auto rf = parsed({"--rows-follow-rotation"});
  EXPECT_NE(rf.ground_rows_follow_rotation, d.ground_rows_follow_rotation);
  EXPECT_EQ(rf.accumulated_ground, d.accumulated_ground);
  const auto sm = parsed({"--no-sigma-model-height"});
  EXPECT_NE(sm.sigma_model_height, d.sigma_model_height);
  EXPECT_EQ(sm.sigma_floor_halves, d.sigma_floor_halves);
}

}  // namespace
}  // namespace galibr::tools
