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

}  // namespace
}  // namespace galibr::tools
