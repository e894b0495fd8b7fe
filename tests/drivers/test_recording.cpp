// Recording format pieces: camera.yaml round trip, frame log, nearest-scan lookup.
#include "drivers/io/camera_info_yaml.hpp"
#include "drivers/io/text_file.hpp"
#include "drivers/recording/frame_log.hpp"
#include "tests/test_support.hpp"

#include <opencv2/imgcodecs.hpp>

namespace galibr::drivers {
namespace {

TEST(CameraInfoYaml, RoundTrip) {
  CameraIntrinsics c;
  c.width = 848;
  c.height = 480;
  c.fx = 421.5;
  c.fy = 420.25;
  c.cx = 423.1;
  c.cy = 241.7;
  c.distortion = {-0.05, 0.06, 0.001, -0.0005, -0.02};
  const auto path = test::temp_dir("camyaml") / "camera.yaml";
  write_camera_info_yaml(path, c, "d435i_color");
  const CameraIntrinsics b = read_camera_info_yaml(path);
  EXPECT_EQ(b.width, 848);
  EXPECT_EQ(b.height, 480);
  EXPECT_DOUBLE_EQ(b.fx, c.fx);
  EXPECT_DOUBLE_EQ(b.fy, c.fy);
  EXPECT_DOUBLE_EQ(b.cx, c.cx);
  EXPECT_DOUBLE_EQ(b.cy, c.cy);
  EXPECT_EQ(b.distortion_model, "plumb_bob");
  EXPECT_EQ(b.distortion, c.distortion);
}

TEST(CameraInfoYaml, ReadsRosStyleFile) {
  const std::string text =
      "image_width: 640\n"
      "image_height: 480\n"
      "camera_name: narrow_stereo\n"
      "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [430.2, 0.0, 306.7, 0.0, 430.9, 237.1, 0.0, 0.0, 1.0]\n"
      "distortion_model: plumb_bob\n"
      "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0.0, 0.0, 0.0, 0.0, 0.0]\n"
      "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n";
  const CameraIntrinsics c = parse_camera_info_yaml(text, "mem");
  EXPECT_EQ(c.width, 640);
  EXPECT_DOUBLE_EQ(c.fy, 430.9);
  EXPECT_DOUBLE_EQ(c.cy, 237.1);
  EXPECT_TRUE(c.distortion.empty());  // all-zero coefficients = none
}

TEST(FrameLog, ReadsImagesAndStampsInOrder) {
  const auto dir = test::temp_dir("framelog") / "frames";
  std::filesystem::create_directories(dir);
  std::vector<std::int64_t> stamps = {1'000'000'000'123, 1'000'033'000'000, 1'000'066'000'000};
  for (std::size_t i = 0; i < stamps.size(); ++i)
    cv::imwrite((dir / frame_file_name(i)).string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(static_cast<double>(i))));
  write_file_atomic(dir / "timestamps.txt", format_ns_stamps(stamps));
  const FrameLog log = read_frame_log(dir);
  ASSERT_EQ(log.images.size(), 3u);
  EXPECT_EQ(log.images[1].filename(), "000001.png");
  EXPECT_EQ(log.stamps_ns, stamps);
}

}  // namespace
}  // namespace galibr::drivers
