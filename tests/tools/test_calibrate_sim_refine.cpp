// End to end with refinement on a simulated run that once ended wrong and converged: `galibr sim` ->
// `galibr calibrate` (GP-init + edge refinement, no initial guess) -> the result against the truth.
// rover_yard seed 7 (its default 120 scans): both keyframe halves and the full refinement agreed within
// 1.6 cm on a camera 5.8 cm below the true one (sigma 0.2 cm), while GP-init had the height within
// 1 cm; it was reported converged. The product's promise checked here: a converged answer is right.
#include "core/geometry/se3.hpp"
#include "drivers/io/result_file.hpp"
#include "drivers/truth.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

using namespace galibr;

TEST(CalibrateSimRefine, RoverYardSeed7IsNotAWrongConvergedAnswer) {
  const auto dir = test::temp_dir("calib_sim_refine");
  const std::string galibr = test::binary("galibr").string();
  const std::string sim = galibr + " sim --preset rover_yard --seed 7 --no-recording --out " + (dir / "seq").string() +
                          " > " + (dir / "sim.log").string() + " 2>&1";
  ASSERT_EQ(std::system(sim.c_str()), 0) << sim;
  const auto out = dir / "result.yaml";
  const std::string cal = galibr + " calibrate " + (dir / "seq" / "kitti").string() + " -o " + out.string() +
                          " --progress-every 0 2> " + (dir / "calibrate.log").string();
  ASSERT_EQ(std::system(cal.c_str()), 0) << cal;
  const CalibrationResult r = drivers::read_result_file(out);
  const drivers::Truth truth = drivers::load_truth(dir / "seq" / "truth.yaml");
  ASSERT_TRUE(r.has_init) << r.reason;
  const auto e = geometry::extrinsic_error(r.T_camera_lidar, truth.T_camera_lidar);
  std::printf("[ figure ] sim rover_yard seed 7 end to end: %s, t = %.2f %.2f %.2f cm, rpy = %.2f %.2f %.2f deg (%s)\n",
              to_string(r.status), 100 * e.translation.x(), 100 * e.translation.y(), 100 * e.translation.z(),
              geometry::rad2deg(e.rpy.x()), geometry::rad2deg(e.rpy.y()), geometry::rad2deg(e.rpy.z()),
              r.reason.c_str());
  if (r.status == CalibrationStatus::kConverged) {
    EXPECT_LT(100 * e.translation.cwiseAbs().maxCoeff(), 5.0) << "a wrong answer reported converged";
    EXPECT_LT(geometry::rad2deg(e.rpy.cwiseAbs().maxCoeff()), 1.0) << "a wrong answer reported converged";
  }
  std::filesystem::remove_all(dir);
}
