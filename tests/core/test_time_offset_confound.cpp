// The time-offset confound: the translation bound is the time-sync sigma times the RMS speed per
// camera axis, so it is large only along the direction of travel and grows with speed.
#include "core/refine/time_offset_confound.hpp"

#include <gtest/gtest.h>

namespace galibr::refine {
namespace {

TEST(TimeOffsetConfound, BoundsTheTranslationAlongTheDirectionOfTravel) {
  // A car at 7.5 m/s straight ahead (camera z), time known to 5 ms: 3.75 cm forward, nothing sideways.
  const auto car = time_offset_translation_sigma({Vec3(0, 0, 7.5), Vec3(0, 0, 7.5)}, 0.005);
  EXPECT_NEAR(car[2], 0.0375, 1e-12);
  EXPECT_EQ(car[0], 0.0);
  EXPECT_EQ(car[1], 0.0);
  // A quadruped at 1 m/s with a gait bobbing 0.2 m/s up and down: 5 mm forward, 1 mm vertical (RMS).
  const auto walk = time_offset_translation_sigma({Vec3(0, 0.2, 1.0), Vec3(0, -0.2, 1.0)}, 0.005);
  EXPECT_NEAR(walk[2], 0.005, 1e-12);
  EXPECT_NEAR(walk[1], 0.001, 1e-12);
  // RMS, not mean: turning left then right does not cancel.
  const auto turns = time_offset_translation_sigma({Vec3(2, 0, 0), Vec3(-2, 0, 0)}, 0.01);
  EXPECT_NEAR(turns[0], 0.02, 1e-12);
  const auto none = time_offset_translation_sigma({}, 0.005);
  EXPECT_EQ(none[0] + none[1] + none[2], 0.0);
}

}  // namespace
}  // namespace galibr::refine
