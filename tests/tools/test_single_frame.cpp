// `galibr frame` on the OpenCalib sample frames of another rig (64-ring LiDAR, 1920x1200 camera,
// never used in development): whatever the refinement makes of one frame from displaced starts, it
// must never report an extrinsic 5 cm / 1 deg off the authors' reference as converged, and a result
// that is not converged must say why.
#include "tests/test_support.hpp"
#include "tools/galibr/lib/single_frame.hpp"

namespace galibr::tools {
namespace {

TEST(SingleFrameShared, NoWrongAnswerIsReportedConvergedOnAnotherRig) {
  GALIBR_REQUIRE_SHARED("single_frames_pjlab");
  const auto root = test::shared_data() / "single_frames_pjlab";
  SingleFrameOptions o;
  o.starts = 4;
  o.perturb_m = 0.05;
  o.perturb_deg = 1.0;
  for (const char* rel : {"auto_calib/data", "auto_calib_v2.0/data/ours/1", "auto_calib_v2.0/data/ours/2"}) {
    const auto frame = drivers::read_opencalib_frame(root / rel);
    const SingleFrameReport rep = refine_single_frame(frame, o);
    EXPECT_TRUE(rep.ground_plane_found) << rel;
    EXPECT_GT(rep.non_ground_points, 1000u) << rel;
    ASSERT_EQ(rep.starts.size(), 4u);
    for (const auto& s : rep.starts) {
      const double t = s.refined_error.translation.cwiseAbs().maxCoeff();
      const double r = s.refined_error.rpy.cwiseAbs().maxCoeff();
      if (s.result.status == CalibrationStatus::kConverged) {
        EXPECT_LE(t, 0.05) << rel << ": converged " << 100 * t << " cm off the reference";
        EXPECT_LE(r, geometry::deg2rad(1.0)) << rel << ": converged " << geometry::rad2deg(r) << " deg off";
      } else {
        EXPECT_FALSE(s.result.reason.empty()) << rel;
      }
    }
  }
}

// --levels: one error per level run. The first level (30 px) is rotation-only, a left perturbation
// exp(w) * T: the error E = T * T_ref^-1 is rotated, so its translation keeps its length.
TEST(SingleFrameShared, LevelErrorsFollowTheLevels) {
  GALIBR_REQUIRE_SHARED("single_frames_pjlab");
  SingleFrameOptions o;
  o.starts = 1;
  o.perturb_m = 0.05;
  o.perturb_deg = 1.0;
  o.levels = true;
  const auto frame = drivers::read_opencalib_frame(test::shared_data() / "single_frames_pjlab" / "auto_calib/data");
  const SingleFrameStart s = refine_single_frame(frame, o).starts.at(0);
  ASSERT_EQ(s.level_errors.size(), s.result.level_stats.size());
  ASSERT_GE(s.level_errors.size(), 2u);
  EXPECT_NEAR(s.level_errors[0].translation.norm(), s.start_error.translation.norm(), 1e-9);
  EXPECT_GT(s.level_errors[0].rpy.norm(), 0);
  EXPECT_LT((s.level_errors.back().translation - s.refined_error.translation).norm(), 1e-12);
}

}  // namespace
}  // namespace galibr::tools
