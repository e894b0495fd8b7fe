// Overlay rendering (the judging picture): points land where the projection says, coloured by depth.
#include "tests/test_support.hpp"
#include "tools/galibr/lib/overlay_render.hpp"

#include <array>
#include <cstdio>

namespace galibr::tools {
namespace {

CameraIntrinsics small_camera() {
  CameraIntrinsics K;
  K.width = 200;
  K.height = 100;
  K.fx = K.fy = 100;
  K.cx = 100;
  K.cy = 50;
  return K;
}

// LiDAR x forward -> camera z, y left -> -x, z up -> -y.
Isometry3 lidar_to_camera() {
  Isometry3 T = Isometry3::Identity();
  T.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  return T;
}

TEST(Overlay, DrawsProjectedPointsInDepthColours) {
  const cv::Mat gray(100, 200, CV_8UC1, cv::Scalar(100));
  std::vector<LidarPoint> pts(3);
  pts[0].x = 2;     // near, straight ahead -> pixel (100, 50)
  pts[1].x = 30;    // far, left of centre by 0.3 of the depth -> u = 100 - 30 = 70
  pts[1].y = 9;
  pts[2].x = -5;    // behind: dropped
  OverlayOptions o;
  o.point_radius_px = 0;
  OverlayStats stats;
  const cv::Mat out = render_overlay(gray, pts, small_camera(), lidar_to_camera(), o, &stats);
  ASSERT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(out.size(), gray.size());
  EXPECT_EQ(stats.points_in, 3u);
  EXPECT_EQ(stats.points_drawn, 2u);
  const cv::Vec3b near = out.at<cv::Vec3b>(50, 100), far = out.at<cv::Vec3b>(50, 70);
  // Near is the red end (R high, B low), far the blue end.
  EXPECT_GT(near[2], near[0]);
  EXPECT_GT(far[0], far[2]);
  // Background is the darkened photo (0.7 * 100).
  EXPECT_EQ(out.at<cv::Vec3b>(20, 20), cv::Vec3b(70, 70, 70));
}

TEST(Overlay, CommandWritesPngForKittiFrame) {
  GALIBR_REQUIRE_SHARED("kitti_raw_2011_09_26");
  const auto bin = test::binary("galibr");
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << "galibr binary not built: " << bin;
  const auto out = test::temp_dir("overlay_cli") / "o.png";
  const auto data = test::shared_data() / "kitti_raw_2011_09_26";
  const std::string cmd = bin.string() + " overlay " + data.string() + " --frame 0 --truth " + data.string() +
                          " -o " + out.string() + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::array<char, 4096> buf;
  std::string text;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) text.append(buf.data(), n);
  ASSERT_EQ(pclose(p), 0) << text;
  EXPECT_NE(text.find("nominal"), std::string::npos) << "nominal-rate warning expected on stderr: " << text;
  ASSERT_TRUE(std::filesystem::exists(out));
  EXPECT_GT(std::filesystem::file_size(out), 10000u);
}

}  // namespace
}  // namespace galibr::tools
