// `galibr eval`: a known perturbation (1 deg, 5 cm) of the truth gives exactly those errors, in the
// table, the JSON line, and through the command line binary.
#include "core/geometry/se3.hpp"
#include "drivers/io/result_file.hpp"
#include "drivers/io/text_file.hpp"
#include "drivers/truth.hpp"
#include "tests/test_support.hpp"
#include "tools/galibr/lib/eval_report.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <memory>

namespace galibr::tools {
namespace {

Isometry3 truth_transform() {
  geometry::Vec6 xi;
  xi << 0.06, -0.08, -0.27, 1.2, -1.2, 1.2;  // a camera-looking-forward like rotation
  return geometry::se3_exp(xi);
}

// E = T_est * T_gt^-1 = translation (dx, dy, dz) with rotation rpy.
Isometry3 perturbed(const Isometry3& T_gt, const Vec3& t_m, const Vec3& rpy_rad) {
  Isometry3 E = Isometry3::Identity();
  E.linear() = geometry::rpy_to_rotation(rpy_rad);
  E.translation() = t_m;
  return E * T_gt;
}

TEST(Eval, KnownPerturbationGivesItsErrors) {
  const Isometry3 gt = truth_transform();
  CalibrationResult r;
  r.status = CalibrationStatus::kConverged;
  r.T_camera_lidar = perturbed(gt, Vec3(0.05, 0, 0), Vec3(geometry::deg2rad(1.0), 0, 0));
  r.T_camera_lidar_init = perturbed(gt, Vec3(0, -0.05, 0.02), Vec3(0, 0, geometry::deg2rad(-1.0)));
  r.has_init = true;
  const EvalReport rep = evaluate(r, gt);
  EXPECT_NEAR(rep.final_errors.translation_cm.x(), 5.0, 1e-9);
  EXPECT_NEAR(rep.final_errors.translation_cm.y(), 0.0, 1e-9);
  EXPECT_NEAR(rep.final_errors.rotation_deg.x(), 1.0, 1e-9);
  EXPECT_NEAR(rep.final_errors.rotation_deg.z(), 0.0, 1e-9);
  EXPECT_NEAR(rep.final_errors.rotation_angle_deg, 1.0, 1e-9);
  ASSERT_TRUE(rep.init_errors.has_value());
  EXPECT_NEAR(rep.init_errors->translation_cm.y(), -5.0, 1e-9);
  EXPECT_NEAR(rep.init_errors->translation_cm.z(), 2.0, 1e-9);
  EXPECT_NEAR(rep.init_errors->rotation_deg.z(), -1.0, 1e-9);

  const auto j = nlohmann::json::parse(format_json(rep));
  EXPECT_EQ(j["status"], "converged");
  EXPECT_NEAR(j["translation_cm"][0].get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(j["rotation_deg"][0].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j["init"]["translation_cm"][1].get<double>(), 5.0, 1e-9);  // absolute values
  EXPECT_NEAR(j["init"]["rotation_deg"][2].get<double>(), 1.0, 1e-9);
  const std::string table = format_table(rep);
  EXPECT_NE(table.find("gp-init"), std::string::npos);
  EXPECT_NE(table.find("   5.00"), std::string::npos) << table;
  EXPECT_NE(table.find("  1.000"), std::string::npos) << table;
}

// A KITTI-like mount (camera x right, y down, z forward; LiDAR x forward, y left, z up). Raising the
// camera's estimate of the LiDAR by 3 cm and tilting it 0.5 deg about the LiDAR's forward axis must
// show as z = 3 cm and roll = 0.5 deg in LiDAR axes, and as y and pitch-about-camera-z in camera axes.
TEST(Eval, LidarAxesShowHeightAsZAndTiltAsRoll) {
  Isometry3 gt = Isometry3::Identity();
  gt.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;  // rows: camera x = -lidar y, y = -lidar z, z = lidar x
  gt.translation() = Vec3(0.0, -0.08, -0.27);
  Isometry3 E_lidar = Isometry3::Identity();  // error in LiDAR axes: T_est = T_gt * E_lidar
  E_lidar.linear() = geometry::rpy_to_rotation(Vec3(geometry::deg2rad(0.5), 0, 0));
  E_lidar.translation() = Vec3(0, 0, 0.03);
  CalibrationResult r;
  r.T_camera_lidar = gt * E_lidar;
  const EvalReport rep = evaluate(r, gt);
  EXPECT_NEAR(rep.final_errors.lidar_translation_cm.z(), 3.0, 1e-9);
  EXPECT_NEAR(rep.final_errors.lidar_translation_cm.x(), 0.0, 1e-9);
  EXPECT_NEAR(rep.final_errors.lidar_rotation_deg.x(), 0.5, 1e-9);
  EXPECT_NEAR(rep.final_errors.lidar_rotation_deg.y(), 0.0, 1e-9);
  // Camera axes: the rotation is about camera z (LiDAR x); the same angle overall.
  EXPECT_NEAR(std::abs(rep.final_errors.rotation_deg.z()), 0.5, 1e-9);
  EXPECT_NEAR(rep.final_errors.rotation_angle_deg, 0.5, 1e-9);
  const auto j = nlohmann::json::parse(format_json(rep));
  EXPECT_NEAR(j["lidar_axes"]["translation_cm"][2].get<double>(), 3.0, 1e-9);
  EXPECT_NEAR(j["lidar_axes"]["rotation_deg"][0].get<double>(), 0.5, 1e-9);
  EXPECT_NE(format_table(rep).find("lidar axes"), std::string::npos);
}

TEST(Eval, IdenticalIsZero) {
  CalibrationResult r;
  r.T_camera_lidar = truth_transform();
  const EvalReport rep = evaluate(r, truth_transform());
  EXPECT_LT(rep.final_errors.translation_norm_cm, 1e-9);
  EXPECT_LT(rep.final_errors.rotation_angle_deg, 1e-6);
  EXPECT_FALSE(rep.init_errors.has_value());
}

std::string run(const std::string& cmd, int* status) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return out;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  *status = pclose(p);
  return out;
}

TEST(Eval, CommandLineJsonAgainstTruthYaml) {
  const auto bin = test::binary("galibr");
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << "galibr binary not built: " << bin;
  const auto dir = test::temp_dir("eval_cli");
  drivers::Truth truth;
  truth.T_camera_lidar = truth_transform();
  truth.preset = "unit";
  truth.seed = 3;
  drivers::save_truth(dir / "truth.yaml", truth);
  CalibrationResult r;
  r.status = CalibrationStatus::kConverged;
  r.reason_code = ReasonCode::kNone;
  r.T_camera_lidar = perturbed(truth.T_camera_lidar, Vec3(0, 0, -0.05), Vec3(0, geometry::deg2rad(1.0), 0));
  drivers::write_result_file(dir / "result.yaml", r);
  int status = -1;
  const std::string out = run(bin.string() + " eval --truth " + (dir / "truth.yaml").string() + " " +
                                  (dir / "result.yaml").string() + " --json",
                              &status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_NEAR(j["translation_cm"][2].get<double>(), 5.0, 1e-6);
  EXPECT_NEAR(j["rotation_deg"][1].get<double>(), 1.0, 1e-6);
  EXPECT_TRUE(j["init"].is_null());
  const std::string kitti = run(bin.string() + " eval --kitti " + (dir / "result.yaml").string(), &status);
  EXPECT_EQ(status, 0);
  EXPECT_NE(kitti.find("\nR: "), std::string::npos) << kitti;
  drivers::write_file_atomic(dir / "broken.yaml", "status: converged\n");
  const std::string bad = run(bin.string() + " eval --truth " + (dir / "truth.yaml").string() + " " +
                                  (dir / "broken.yaml").string(),
                              &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(bad.find("broken.yaml"), std::string::npos) << bad;
}

}  // namespace
}  // namespace galibr::tools
