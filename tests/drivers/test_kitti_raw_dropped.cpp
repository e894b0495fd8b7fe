// KITTI raw drives with a missing file (a dropped frame): stamps follow the file numbers, so the frames
// after the gap keep their own instants instead of shifting by a period; the gap is reported.
#include "drivers/dataset.hpp"
#include "drivers/io/text_file.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <string>

namespace galibr::drivers {
namespace {
namespace fs = std::filesystem;

std::string number(int i) {
  char s[16];
  std::snprintf(s, sizeof s, "%010d", i);
  return s;
}

// A drive with `n` scans and images 0..n-1, except the images listed in `skip_images`.
fs::path make_drive(const std::string& name, int n, const std::vector<int>& skip_images) {
  const auto root = test::temp_dir(name);
  const auto drive = root / "2011_01_01_drive_0001_sync";
  fs::create_directories(drive / "velodyne_points" / "data");
  fs::create_directories(drive / "image_02" / "data");
  const float pts[8] = {5, 1, 0, 0, 5, -1, 0, 0};
  for (int i = 0; i < n; ++i) {
    write_file_atomic(drive / "velodyne_points" / "data" / (number(i) + ".bin"),
                      std::string(reinterpret_cast<const char*>(pts), sizeof pts));
    if (std::find(skip_images.begin(), skip_images.end(), i) != skip_images.end()) continue;
    cv::imwrite((drive / "image_02" / "data" / (number(i) + ".png")).string(),
                cv::Mat(10, 20, CV_8UC3, cv::Scalar(i, 2, 3)));
  }
  write_file_atomic(root / "calib_cam_to_cam.txt",
                    "S_rect_02: 20 10\nR_rect_00: 1 0 0 0 1 0 0 0 1\nP_rect_02: 10 0 10 0 0 10 5 0 0 0 1 0\n");
  return drive;
}

std::string stamps_file(int n, int offset_ms) {
  std::string s;
  for (int i = 0; i < n; ++i) {
    char line[64];
    std::snprintf(line, sizeof line, "2011-09-26 13:02:25.%03d000000\n", offset_ms + 100 * i);
    s += line;
  }
  return s;
}

bool any_warning(const SequenceInfo& info, const std::string& needle) {
  for (const auto& w : info.warnings)
    if (w.find(needle) != std::string::npos) return true;
  return false;
}

OpenOptions quiet() {
  OpenOptions o;
  o.quiet = true;
  return o;
}

TEST(KittiRawDropped, NominalStampsFollowFileNumbers) {
  const auto drive = make_drive("raw_dropped_nominal", 6, {2});
  const auto seq = open_sequence(drive, quiet());
  ASSERT_EQ(seq->info().frame_count, 5u);
  ASSERT_EQ(seq->info().lidar_count, 6u);
  // Image 3 (the third file) is scan 3's frame: half a period after scan 3's start, not scan 2's.
  EXPECT_EQ(seq->frame_stamp_ns(2), 350'000'000);
  EXPECT_EQ(seq->frame_stamp_ns(2) - seq->lidar_stamp_ns(3), 50'000'000);
  EXPECT_EQ(seq->frame(2).image.at<cv::Vec3b>(0, 0)[0], 3);  // the file of number 3
  EXPECT_TRUE(any_warning(seq->info(), "image numbers 2 missing")) << seq->info().warnings.front();
}

TEST(KittiRawDropped, TimestampFilesArePairedByNumber) {
  const auto drive = make_drive("raw_dropped_stamps", 6, {1, 4});
  write_file_atomic(drive / "velodyne_points" / "timestamps.txt", stamps_file(6, 0));
  write_file_atomic(drive / "image_02" / "timestamps.txt", stamps_file(6, 50));  // one line per frame number
  const auto seq = open_sequence(drive, quiet());
  ASSERT_EQ(seq->info().frame_count, 4u);
  // Files 0, 2, 3, 5: their own lines of image_02/timestamps.txt.
  const std::int64_t t0 = seq->frame_stamp_ns(0);
  EXPECT_EQ(seq->frame_stamp_ns(1) - t0, 200'000'000);
  EXPECT_EQ(seq->frame_stamp_ns(2) - t0, 300'000'000);
  EXPECT_EQ(seq->frame_stamp_ns(3) - t0, 500'000'000);
  EXPECT_TRUE(any_warning(seq->info(), "image numbers 1, 4 missing"));
}

TEST(KittiRawDropped, BorrowedStampsArePairedByNumber) {
  const auto drive = make_drive("raw_dropped_borrow", 5, {0});
  write_file_atomic(drive / "velodyne_points" / "timestamps.txt", stamps_file(5, 0));
  const auto seq = open_sequence(drive, quiet());
  ASSERT_EQ(seq->info().frame_count, 4u);
  // Image 1 takes the LiDAR's line 1 (the forward instant of scan 1), not line 0.
  EXPECT_EQ(seq->frame_stamp_ns(0) - seq->lidar_stamp_ns(1), 50'000'000);
  EXPECT_TRUE(any_warning(seq->info(), "camera stamps taken from"));
}

TEST(KittiRawDropped, AFileNumberedBeyondTheTimestampsIsAnError) {
  const auto drive = make_drive("raw_dropped_beyond", 4, {});
  write_file_atomic(drive / "image_02" / "timestamps.txt", stamps_file(3, 50));
  write_file_atomic(drive / "velodyne_points" / "timestamps.txt", stamps_file(4, 0));
  try {
    open_sequence(drive, quiet());
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("image_02/timestamps.txt"), std::string::npos) << msg;
    EXPECT_NE(msg.find("image number 3"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace galibr::drivers
