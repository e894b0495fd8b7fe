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
  EXPECT_EQ(c.ground_rows_follow_rotation, d.ground_rows_follow_rotation);
  EXPECT_EQ(c.sigma_model_height, d.sigma_model_height);
  EXPECT_EQ(c.sigma_model_rotation, d.sigma_model_rotation);
}

TEST(GpInitOptions, EachSwitchSetsItsOwnField) {
  const gpinit::InitialExtrinsicConfig d;
  EXPECT_DOUBLE_EQ(parsed({"--motion-chord", "0.5"}).motion_chord_s, 0.5);
  const auto pw = parsed({"--pointwise-ground"});
  EXPECT_NE(pw.pointwise_ground_rows, d.pointwise_ground_rows);
  EXPECT_EQ(pw.ground_rows_follow_rotation, d.ground_rows_follow_rotation);
  EXPECT_EQ(pw.sigma_model_height, d.sigma_model_height);
  const auto rf = parsed({"--rows-follow-rotation"});
  EXPECT_NE(rf.ground_rows_follow_rotation, d.ground_rows_follow_rotation);
  EXPECT_EQ(rf.pointwise_ground_rows, d.pointwise_ground_rows);
  EXPECT_EQ(rf.sigma_model_height, d.sigma_model_height);
  EXPECT_EQ(pw.sigma_model_rotation, d.sigma_model_rotation);
  const auto smr = parsed({"--no-sigma-model-rotation"});
  EXPECT_NE(smr.sigma_model_rotation, d.sigma_model_rotation);
  EXPECT_EQ(smr.sigma_model_height, d.sigma_model_height);
  const auto sm = parsed({"--no-sigma-model-height"});
  EXPECT_NE(sm.sigma_model_height, d.sigma_model_height);
  EXPECT_EQ(sm.pointwise_ground_rows, d.pointwise_ground_rows);
  EXPECT_EQ(sm.ground_rows_follow_rotation, d.ground_rows_follow_rotation);
}

}  // namespace
}  // namespace galibr::tools
