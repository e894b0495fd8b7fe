// Result file: write -> read round trip, KITTI calib_velo_to_cam form, rejected malformed files.
#include "core/geometry/se3.hpp"
#include "drivers/io/result_file.hpp"
#include "drivers/io/text_file.hpp"
#include "tests/test_support.hpp"

#include <sstream>

namespace galibr::drivers {
namespace {

CalibrationResult sample_result() {
  CalibrationResult r;
  r.status = CalibrationStatus::kConverged;
  r.reason_code = ReasonCode::kNone;
  r.reason = "all checks passed: residual 0.8 px, \"quoted\" and: colon";
  geometry::Vec6 xi;
  xi << 0.05, -0.2, 0.3, 0.1, -1.2, 2.0;
  r.T_camera_lidar = geometry::se3_exp(xi);
  xi << 0.04, -0.25, 0.31, 0.11, -1.21, 2.02;
  r.T_camera_lidar_init = geometry::se3_exp(xi);
  r.has_init = true;
  r.sigma = {0.01, 0.02, 0.03, 0.001, 0.002, 0.003};
  r.translation_source = {"ground", "hand-eye", "edges"};
  r.stage = "refine";
  r.timings_s = {{"lidar", 3.5}, {"gp_init", 0.25}};
  r.lidar_frames_used = 77;
  r.camera_frames_used = 70;
  r.quality = {{"inlier_ratio", 0.83}, {"residual_px", 0.8}};
  return r;
}

TEST(ResultFile, RoundTripKeepsEveryField) {
  const auto path = test::temp_dir("result") / "result.yaml";
  const CalibrationResult r = sample_result();
  write_result_file(path, r);
  const CalibrationResult b = read_result_file(path);
  EXPECT_EQ(b.status, r.status);
  EXPECT_EQ(b.reason_code, r.reason_code);
  EXPECT_EQ(b.reason, r.reason);
  EXPECT_LT((b.T_camera_lidar.matrix() - r.T_camera_lidar.matrix()).cwiseAbs().maxCoeff(), 1e-14);
  ASSERT_TRUE(b.has_init);
  EXPECT_LT((b.T_camera_lidar_init.matrix() - r.T_camera_lidar_init.matrix()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_EQ(b.sigma, r.sigma);
  EXPECT_EQ(b.translation_source, r.translation_source);
  EXPECT_EQ(b.stage, r.stage);
  EXPECT_EQ(b.timings_s, r.timings_s);
  EXPECT_EQ(b.quality, r.quality);
  EXPECT_EQ(b.lidar_frames_used, 77);
  EXPECT_EQ(b.camera_frames_used, 70);
}

TEST(ResultFile, NotConvergedWithoutInitRoundTrips) {
  CalibrationResult r;
  r.status = CalibrationStatus::kNotConverged;
  r.reason_code = ReasonCode::kNoMotion;
  r.reason = "vehicle did not move";
  const CalibrationResult b = parse_result_yaml(format_result_yaml(r), "mem");
  EXPECT_EQ(b.status, CalibrationStatus::kNotConverged);
  EXPECT_EQ(b.reason_code, ReasonCode::kNoMotion);
  EXPECT_FALSE(b.has_init);
  EXPECT_EQ(b.sigma[0], -1);
  EXPECT_NE(format_result_yaml(r).find("reason_name: no_motion"), std::string::npos);
}

TEST(ResultFile, KittiCalibForm) {
  CalibrationResult r = sample_result();
  const std::string text = to_kitti_calib_velo_to_cam(r, "15-Mar-2012 11:37:16");
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "calib_time: 15-Mar-2012 11:37:16");
  std::getline(in, line);
  ASSERT_EQ(line.rfind("R: ", 0), 0u);
  std::istringstream rv(line.substr(3));
  double v, sum_sq = 0;
  int n = 0;
  while (rv >> v) {
    EXPECT_NEAR(v, r.T_camera_lidar.linear()(n / 3, n % 3), 1e-6);
    sum_sq += v * v;
    ++n;
  }
  EXPECT_EQ(n, 9);
  EXPECT_NEAR(sum_sq, 3.0, 1e-5);
  std::getline(in, line);
  ASSERT_EQ(line.rfind("T: ", 0), 0u);
  std::istringstream tv(line.substr(3));
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(tv >> v);
    EXPECT_NEAR(v, r.T_camera_lidar.translation()(i), 1e-6);
  }
  std::getline(in, line);
  EXPECT_EQ(line, "delta_f: 0.000000e+00 0.000000e+00");
}

TEST(ResultFile, MalformedFilesRaiseInputErrorNamingTheFile) {
  const auto dir = test::temp_dir("result_bad");
  const std::string good = format_result_yaml(sample_result());
  const auto replace = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {replace("status: converged", "status: maybe"), "status"},
      {replace("status: converged\n", ""), "status"},
      {replace("reason_code: 0", "reason_code: 99"), "reason_code"},
      {replace("T_camera_lidar:\n", "T_camera_lidar_x:\n"), "T_camera_lidar"},
      {replace("stage: \"refine\"", "stage: \"polish\""), "stage"},
      {replace("  x_m:", "  xx_m:"), "sigma.x_m"},
      {"status: [unclosed\n", "malformed YAML"},
      {"just text\n", "expected"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto path = dir / ("r" + std::to_string(i) + ".yaml");
    write_file_atomic(path, cases[i].first);
    try {
      read_result_file(path);
      ADD_FAILURE() << "case " << i << " accepted";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
      EXPECT_NE(msg.find(cases[i].second), std::string::npos) << msg;
    }
  }
  EXPECT_THROW(read_result_file(dir / "absent.yaml"), InputError);
}

}  // namespace
}  // namespace galibr::drivers
