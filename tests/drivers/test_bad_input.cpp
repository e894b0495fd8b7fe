// Every bad input of the dataset readers raises InputError whose message names the offending file.
#include "drivers/dataset.hpp"
#include "drivers/io/camera_info_yaml.hpp"
#include "drivers/io/text_file.hpp"
#include "drivers/kitti/kitti_velodyne.hpp"
#include "drivers/recording/frame_log.hpp"
#include "drivers/truth.hpp"
#include "tests/drivers/kitti_fixture.hpp"
#include "tests/test_support.hpp"

#include <functional>

namespace galibr::drivers {
namespace {
namespace fs = std::filesystem;

// Runs `f`, expects InputError whose message contains `file` (and `also` when given).
void expect_input_error(const std::function<void()>& f, const std::string& file, const std::string& also = "") {
  try {
    f();
    ADD_FAILURE() << "expected InputError naming " << file;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file), std::string::npos) << msg;
    if (!also.empty()) {
      EXPECT_NE(msg.find(also), std::string::npos) << msg;
    }
  }
}

OpenOptions quiet() {
  OpenOptions o;
  o.quiet = true;
  return o;
}

TEST(BadInput, MissingCalibrationKey) {
  const auto dir = test::temp_dir("bad_calib");
  test::write_kitti_odometry(dir, 2, false);
  write_file_atomic(dir / "calib.txt", "P1: 50 0 32 -20 0 50 24 0 0 0 1 0\n");
  expect_input_error([&] { open_sequence(dir, quiet()); }, "calib.txt", "'P0'");
  write_file_atomic(dir / "calib.txt", "P0: 50 0 32 5 0 50 24 0 0 0 1\n");  // 11 values
  expect_input_error([&] { open_sequence(dir, quiet()); }, "calib.txt", "expected 12");
}

TEST(BadInput, KittiRawMissingRectKey) {
  const auto root = test::temp_dir("bad_raw");
  const auto drive = root / "2011_01_01_drive_0001_sync";
  fs::create_directories(drive / "velodyne_points" / "data");
  fs::create_directories(drive / "image_02" / "data");
  const float pts[4] = {1, 2, 3, 0};
  write_file_atomic(drive / "velodyne_points" / "data" / "0000000000.bin",
                    std::string(reinterpret_cast<const char*>(pts), sizeof pts));
  cv::imwrite((drive / "image_02" / "data" / "0000000000.png").string(), cv::Mat(10, 20, CV_8UC3, cv::Scalar(1, 2, 3)));
  write_file_atomic(root / "calib_cam_to_cam.txt", "S_rect_02: 20 10\nR_rect_00: 1 0 0 0 1 0 0 0 1\n");
  expect_input_error([&] { open_sequence(drive, quiet()); }, "calib_cam_to_cam.txt", "P_rect_02");
  write_file_atomic(root / "calib_velo_to_cam.txt", "R: 1 0 0 0 1 0 0 0 1\n");
  expect_input_error([&] { load_truth(drive); }, "calib_cam_to_cam.txt", "P_rect_02");
  write_file_atomic(root / "calib_cam_to_cam.txt",
                    "S_rect_02: 20 10\nR_rect_00: 1 0 0 0 1 0 0 0 1\nP_rect_02: 10 0 10 0 0 10 5 0 0 0 1 0\n");
  expect_input_error([&] { load_truth(drive); }, "calib_velo_to_cam.txt", "'T'");
  // With a complete calibration the same drive opens (and the timestamps warning is there).
  auto seq = open_sequence(root, quiet());
  EXPECT_EQ(seq->info().kind, DatasetKind::kKittiRaw);
  EXPECT_TRUE(seq->info().nominal_timestamps);
  write_file_atomic(drive / "velodyne_points" / "timestamps.txt", "2011-09-26 13:02:25.9\nnot a time\n");
  expect_input_error([&] { open_sequence(drive, quiet()); }, "timestamps.txt", "line 2");
}

TEST(BadInput, VelodyneSizeNotMultipleOf16) {
  const auto dir = test::temp_dir("bad_bin");
  test::write_kitti_odometry(dir, 2, false);
  write_file_atomic(dir / "velodyne" / "000001.bin", std::string(36, '\0'));
  auto seq = open_sequence(dir, quiet());
  EXPECT_NO_THROW(seq->lidar(0));
  expect_input_error([&] { seq->lidar(1); }, "000001.bin", "multiple of 16");
}

TEST(BadInput, UnreadableImage) {
  const auto dir = test::temp_dir("bad_img");
  test::write_kitti_odometry(dir, 2, false);
  write_file_atomic(dir / "image_0" / "000001.png", "this is not a png");
  auto seq = open_sequence(dir, quiet());
  EXPECT_NO_THROW(seq->frame(0));
  expect_input_error([&] { seq->frame(1); }, "000001.png", "unreadable");
  write_file_atomic(dir / "image_0" / "000001.png", "");
  expect_input_error([&] { seq->frame(1); }, "000001.png", "empty file");
}

TEST(BadInput, TimesCountMismatch) {
  const auto dir = test::temp_dir("bad_times");
  test::write_kitti_odometry(dir, 3, false);
  write_file_atomic(dir / "times.txt", "0.0\n0.1\n");
  expect_input_error([&] { open_sequence(dir, quiet()); }, "times.txt", "2 lines");
}

TEST(BadInput, FrameTimestampsCountMismatch) {
  const auto dir = test::temp_dir("bad_frames");
  fs::create_directories(dir / "frames");
  for (int i = 0; i < 3; ++i)
    cv::imwrite((dir / "frames" / frame_file_name(static_cast<std::size_t>(i))).string(), cv::Mat(4, 4, CV_8UC1, cv::Scalar(0)));
  write_file_atomic(dir / "frames" / "timestamps.txt", "100\n200\n");
  expect_input_error([&] { read_frame_log(dir / "frames"); }, "timestamps.txt", "3 images");
  write_file_atomic(dir / "frames" / "timestamps.txt", "100\n200\n150\n");
  expect_input_error([&] { read_frame_log(dir / "frames"); }, "timestamps.txt", "increasing");
  write_file_atomic(dir / "frames" / "timestamps.txt", "100\n2e5\n300\n");
  expect_input_error([&] { read_frame_log(dir / "frames"); }, "timestamps.txt", "line 2");
  write_file_atomic(dir / "frames" / "timestamps.txt", "100\n200\n300\n");
  EXPECT_EQ(read_frame_log(dir / "frames").stamps_ns.size(), 3u);
}

TEST(BadInput, MalformedCameraYaml) {
  const auto dir = test::temp_dir("bad_yaml");
  const auto p = dir / "camera.yaml";
  write_file_atomic(p, "image_width: 640\nimage_height: [480\n");
  expect_input_error([&] { read_camera_info_yaml(p); }, "camera.yaml", "malformed YAML");
  write_file_atomic(p, "image_width: 640\nimage_height: 480\n");
  expect_input_error([&] { read_camera_info_yaml(p); }, "camera.yaml", "camera_matrix");
  write_file_atomic(p, "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: [1, 0, 2, 0, 1]}\n");
  expect_input_error([&] { read_camera_info_yaml(p); }, "camera.yaml", "expected 9");
  write_file_atomic(p, "image_width: abc\nimage_height: 480\n");
  expect_input_error([&] { read_camera_info_yaml(p); }, "camera.yaml", "image_width");
  write_file_atomic(p,
                    "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: [500, 0, 320, 0, 500, 240, 0, 0, 1]}\n"
                    "distortion_model: fisheye9\n");
  expect_input_error([&] { read_camera_info_yaml(p); }, "camera.yaml", "fisheye9");
}

TEST(BadInput, RecordingWithMalformedCameraYamlNamesIt) {
  const auto dir = test::temp_dir("bad_rec");
  write_file_atomic(dir / "camera.yaml", "image_width: 640\n");
  write_file_atomic(dir / "lidar.pcap", "x");
  write_file_atomic(dir / "lidar.json", "{}");
  expect_input_error([&] { open_sequence(dir, quiet()); }, "camera.yaml");
}

TEST(BadInput, UnrecognisedLayout) {
  const auto dir = test::temp_dir("bad_layout");
  expect_input_error([&] { open_sequence(dir, quiet()); }, dir.string(), "unrecognised layout");
  expect_input_error([&] { open_sequence(dir / "missing", quiet()); }, "missing", "not found");
}

TEST(BadInput, TruthFilesMalformed) {
  const auto dir = test::temp_dir("bad_truth");
  write_file_atomic(dir / "truth.yaml", "T_camera_lidar: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]\n");
  expect_input_error([&] { load_truth(dir / "truth.yaml"); }, "truth.yaml", "4 rows");
  write_file_atomic(dir / "truth.yaml",
                    "T_camera_lidar: [[1, 0, 0, 0], [0, 2, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n");
  expect_input_error([&] { load_truth(dir / "truth.yaml"); }, "truth.yaml", "rotation");
  write_file_atomic(dir / "truth.yaml",
                    "T_camera_lidar: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\nlidar_poses: poses.txt\n");
  expect_input_error([&] { load_truth(dir / "truth.yaml"); }, "truth.yaml", "poses.txt");
  write_file_atomic(dir / "poses.txt", "1 0 0 0 0 1 0 0 0 0 1\n");
  write_file_atomic(dir / "truth.yaml",
                    "T_camera_lidar: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\nlidar_poses: poses.txt\n");
  expect_input_error([&] { load_truth(dir / "truth.yaml"); }, "poses.txt", "12 numbers");
}

}  // namespace
}  // namespace galibr::drivers
