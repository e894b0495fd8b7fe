// End to end on a short simulated sequence: `galibr sim` into a temp dir, `galibr calibrate
// --stage gp-init`, the result file judged against the simulator's truth.
#include "core/geometry/se3.hpp"
#include "drivers/io/result_file.hpp"
#include "drivers/truth.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

using namespace galibr;

TEST(CalibrateSim, GpInitOnShortCarSequence) {
  const auto dir = test::temp_dir("calib_sim");
  const std::string galibr = test::binary("galibr").string();
  const std::string sim = galibr + " sim --preset car_rural --seed 3 --frames 80 --out " + (dir / "seq").string() +
                          " > " + (dir / "sim.log").string() + " 2>&1";
  ASSERT_EQ(std::system(sim.c_str()), 0) << sim;
  const auto out = dir / "result.yaml";
  const std::string cal = galibr + " calibrate " + (dir / "seq" / "kitti").string() + " --stage gp-init -o " +
                          out.string() + " --progress-every 0 2> " + (dir / "calibrate.log").string();
  ASSERT_EQ(std::system(cal.c_str()), 0) << cal;
  const CalibrationResult r = drivers::read_result_file(out);
  const drivers::Truth truth = drivers::load_truth(dir / "seq" / "truth.yaml");
  ASSERT_TRUE(r.has_init) << r.reason;
  EXPECT_EQ(r.stage, "gp-init");
  const auto e = geometry::extrinsic_error(r.T_camera_lidar_init, truth.T_camera_lidar);
  std::printf("sim car_rural seed 3: t = %.2f %.2f %.2f cm, rpy = %.2f %.2f %.2f deg (%s)\n",
              100 * e.translation.x(), 100 * e.translation.y(), 100 * e.translation.z(),
              geometry::rad2deg(e.rpy.x()), geometry::rad2deg(e.rpy.y()), geometry::rad2deg(e.rpy.z()),
              r.reason.c_str());
  EXPECT_LT(geometry::rad2deg(e.rpy.cwiseAbs().maxCoeff()), 1.5);
  // Whatever the status, a converged GP-init must really be accurate on every axis.
  if (r.status == CalibrationStatus::kConverged) {
    EXPECT_LT(e.translation.norm(), 0.05);
  }
  std::filesystem::remove_all(dir);
}
