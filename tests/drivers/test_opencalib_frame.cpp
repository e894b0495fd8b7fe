// OpenCalib single-frame layouts (json and calib.txt): intrinsics, distortion and the LiDAR->camera
// reference are read as written; malformed folders are refused naming the file and field.
#include "core/geometry/se3.hpp"
#include "drivers/io/input_error.hpp"
#include "drivers/io/png_encoder.hpp"
#include "drivers/io/text_file.hpp"
#include "drivers/opencalib/opencalib_frame.hpp"
#include "tests/test_support.hpp"

namespace galibr::drivers {
namespace {

namespace fs = std::filesystem;

const char* kPcd = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n5 1 0\n6 -1 0.5\n";

std::string intrinsic_json(int w, int h) {
  return R"({"center_camera-intrinsic": {"param": {"img_dist_w": )" + std::to_string(w) + R"(, "img_dist_h": )" +
         std::to_string(h) +
         R"(, "cam_K": {"rows": 3, "cols": 3, "data": [[500, 0, 31.5], [0, 510, 23.5], [0, 0, 1]]},
             "cam_dist": {"rows": 1, "cols": 5, "data": [[-0.1, 0.05, 0.001, -0.002, 0.3]]}}}})";
}

std::string extrinsic_json(const std::string& row0) {
  return R"({"top_center_lidar-to-center_camera-extrinsic": {"param": {"sensor_calib": {"rows": 4, "cols": 4,
      "data": [)" + row0 + R"(, [0, 0, -1, -0.3], [1, 0, 0, -0.5], [0, 0, 0, 1]]}}}})";
}

fs::path json_frame(const std::string& tag, int w, int h, const std::string& row0 = "[0, -1, 0, 0.02]") {
  const fs::path dir = test::temp_dir(tag);
  write_png_file(dir / "0.png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(10, 20, 30)));
  write_file_atomic(dir / "0.pcd", kPcd);
  write_file_atomic(dir / "center_camera-intrinsic.json", intrinsic_json(w, h));
  write_file_atomic(dir / "top_center_lidar-to-center_camera-extrinsic.json", extrinsic_json(row0));
  return dir;
}

TEST(OpenCalibFrame, JsonLayoutIsReadAsWritten) {
  const OpenCalibFrame f = read_opencalib_frame(json_frame("oc_json", 64, 48));
  EXPECT_EQ(f.layout, "json");
  EXPECT_DOUBLE_EQ(f.intrinsics.fx, 500);
  EXPECT_DOUBLE_EQ(f.intrinsics.fy, 510);
  EXPECT_DOUBLE_EQ(f.intrinsics.cy, 23.5);
  ASSERT_EQ(f.intrinsics.distortion.size(), 5u);
  EXPECT_DOUBLE_EQ(f.intrinsics.distortion[4], 0.3);
  EXPECT_EQ(f.cloud.points.size(), 2u);
  // LiDAR x forward maps to camera z; the translation is the file's last column.
  const Vec3 p = f.T_camera_lidar_reference * Vec3(1, 0, 0);
  EXPECT_NEAR(p.z(), 1 - 0.5, 1e-12);
  EXPECT_NEAR(f.T_camera_lidar_reference.translation().x(), 0.02, 1e-12);
}

TEST(OpenCalibFrame, CalibTxtLayoutIsReadAsWritten) {
  const fs::path dir = test::temp_dir("oc_txt");
  write_png_file(dir / "calib.png", cv::Mat(48, 64, CV_8UC1, cv::Scalar(7)));
  write_file_atomic(dir / "calib.pcd", kPcd);
  write_file_atomic(dir / "calib.txt",
                    "K: 400 0 32 0 410 24 0 0 1\nD: -0.1 0.2 0.001 0.002\nT: 0 -1 0 0.1 0 0 -1 0.2 1 0 0 0.3\n");
  const OpenCalibFrame f = read_opencalib_frame(dir);
  EXPECT_EQ(f.layout, "calib.txt");
  EXPECT_EQ(f.intrinsics.width, 64);
  EXPECT_EQ(f.intrinsics.height, 48);
  EXPECT_DOUBLE_EQ(f.intrinsics.fy, 410);
  EXPECT_EQ(f.intrinsics.distortion.size(), 4u);
  EXPECT_NEAR(f.T_camera_lidar_reference.translation().z(), 0.3, 1e-12);
}

void expect_refused(const fs::path& dir, const std::string& file_part, const std::string& needle) {
  try {
    read_opencalib_frame(dir);
    ADD_FAILURE() << "accepted " << dir << ", expected '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file_part), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(OpenCalibFrame, MalformedFoldersAreRefusedNamingTheFile) {
  expect_refused(json_frame("oc_size", 64, 40), "0.png", "image is 64x48 but the intrinsics are for 64x40");
  expect_refused(json_frame("oc_rot", 64, 48, "[0, -2, 0, 0.02]"), "extrinsic.json", "not orthonormal");
  const fs::path empty = test::temp_dir("oc_empty");
  expect_refused(empty, "oc_empty", "no *-intrinsic.json found");
  const fs::path txt = test::temp_dir("oc_badtxt");
  write_file_atomic(txt / "calib.txt", "K: 400 0 32 0 410 24 0 0 1\nT: 1 0 0\n");
  expect_refused(txt, "calib.txt", "extrinsic has 3 values");
}

TEST(OpenCalibFrameShared, SampleFramesReadAndTheManualOnesSizeMismatchIsNamed) {
  GALIBR_REQUIRE_SHARED("single_frames_pjlab");
  const auto root = test::shared_data() / "single_frames_pjlab";
  for (const char* rel : {"auto_calib/data", "auto_calib_v2.0/data/ours/1", "auto_calib_v2.0/data/ours/2"}) {
    const OpenCalibFrame f = read_opencalib_frame(root / rel);
    EXPECT_EQ(f.image.cols, 1920) << rel;
    EXPECT_EQ(f.image.rows, 1200) << rel;
    // The LiDAR's forward axis looks along the camera's optical axis on these rigs (within a few deg).
    const Vec3 fwd = f.T_camera_lidar_reference.linear() * Vec3::UnitX();
    EXPECT_GT(fwd.z(), 0.99) << rel;
  }
  // Its intrinsic file is for 1920x1080 while its image is 1920x1200: refused, not guessed.
  expect_refused(root / "manual_calib/data", "0.png", "but the intrinsics are for 1920x1080");
}

}  // namespace
}  // namespace galibr::drivers
