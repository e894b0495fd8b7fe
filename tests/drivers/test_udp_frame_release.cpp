// Hardware-in-the-loop frame release: frames follow the LiDAR clock, not the wall clock; the
// in-place scan conversion of the UDP source equals to_lidar_scan.
#include "drivers/io/camera_info_yaml.hpp"
#include "drivers/ouster/scan_assembler.hpp"
#include "drivers/ouster/scan_conversion.hpp"
#include "drivers/ouster/udp_lidar_source.hpp"
#include "drivers/recording/frame_log.hpp"
#include "drivers/recording/frame_release.hpp"
#include "drivers/v4l2/frames_camera_source.hpp"
#include "tests/drivers/test_udp_support.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <fstream>

namespace dr = galibr::drivers;
using galibr::firmware::PollResult;

TEST(FrameRelease, ReleasesEachFrameOnceTheLidarClockPassesItsStamp) {
  dr::FrameRelease r({100, 200, 300});
  EXPECT_EQ(r.next_due(dr::LidarClockFeed::kNotStarted), -1);
  EXPECT_EQ(r.next_due(99), -1);
  EXPECT_EQ(r.next_due(100), 0);
  EXPECT_EQ(r.next_due(150), -1);
  EXPECT_EQ(r.next_due(1000), 1);  // a jump releases the due frames one by one, in order
  EXPECT_EQ(r.next_due(1000), 2);
  EXPECT_TRUE(r.done());
  EXPECT_EQ(r.next_due(5000), -1);
}

TEST(FrameRelease, TheClockFeedNeverGoesBackwards) {
  dr::LidarClockFeed feed;
  EXPECT_FALSE(feed.started());
  feed.advance(500);
  feed.advance(400);  // a reordered packet
  EXPECT_EQ(feed.now(), 500);
  feed.advance(600);
  EXPECT_EQ(feed.now(), 600);
}

TEST(FramesCameraSource, FramesWaitForTheLidarClockAndCarryTheirRecordedStamps) {
  const auto dir = galibr::test::temp_dir("frames_source");
  std::filesystem::create_directories(dir / "frames");
  std::vector<std::int64_t> stamps = {1'000'000'000, 1'100'000'000, 1'200'000'000};
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    cv::Mat img(48, 64, CV_8UC3, cv::Scalar(10.0 * i, 20, 30));
    cv::imwrite((dir / "frames" / dr::frame_file_name(i)).string(), img);
  }
  std::ofstream(dir / "frames" / "timestamps.txt") << dr::format_ns_stamps(stamps);
  galibr::CameraIntrinsics k;
  k.width = 64;
  k.height = 48;
  k.fx = k.fy = 50;
  k.cx = 32;
  k.cy = 24;
  dr::write_camera_info_yaml(dir / "camera.yaml", k);

  dr::LidarClockFeed feed;
  dr::FramesCameraSource src(dir, /*gray=*/true, feed);
  // The recording's camera model is known before open(): galibrd builds its calibrator and sizes its
  // frame slots before the camera thread opens the source (it once used the rig config's model).
  galibr::CameraIntrinsics got;
  ASSERT_TRUE(src.intrinsics(&got));
  EXPECT_DOUBLE_EQ(got.fx, 50);
  EXPECT_EQ(got.width, 64);
  src.open();
  galibr::CameraFrame frame;
  frame.image.create(48, 64, CV_8UC1);
  std::int64_t arrival = 0;
  EXPECT_EQ(src.poll(0, &frame, &arrival), PollResult::kNothing) << "no LiDAR packet yet";
  feed.advance(999'999'999);
  EXPECT_EQ(src.poll(0, &frame, &arrival), PollResult::kNothing);
  feed.advance(1'150'000'000);
  ASSERT_EQ(src.poll(0, &frame, &arrival), PollResult::kData);
  EXPECT_EQ(frame.stamp_ns, stamps[0]);
  EXPECT_EQ(frame.image.type(), CV_8UC1);
  ASSERT_EQ(src.poll(0, &frame, &arrival), PollResult::kData);
  EXPECT_EQ(frame.stamp_ns, stamps[1]);
  EXPECT_EQ(frame.index, 1u);
  EXPECT_EQ(src.poll(0, &frame, &arrival), PollResult::kNothing);
  feed.advance(2'000'000'000);
  ASSERT_EQ(src.poll(0, &frame, &arrival), PollResult::kData);
  EXPECT_EQ(src.poll(0, &frame, &arrival), PollResult::kEnd);
  EXPECT_EQ(src.counters().items, 3u);
  std::filesystem::remove_all(dir);
}

TEST(UdpLidarSource, InPlaceConversionEqualsToLidarScanAndDoesNotReallocate) {
  const auto info = galibr::test::udp_test_info(32, 512);
  const auto packets = galibr::test::udp_test_packets(info, 2);
  dr::ouster::ScanAssembler as(info);
  for (const auto& p : packets) as.add_packet(p);
  auto frame = as.take_frame();
  ASSERT_TRUE(frame.has_value());
  const dr::ouster::XyzLut lut(info);
  const galibr::LidarScan ref = dr::ouster::to_lidar_scan(*frame, info, lut);
  galibr::LidarScan slot;
  slot.points.reserve(32 * 512);
  const auto* storage = slot.points.data();
  EXPECT_EQ(dr::ouster::fill_lidar_scan(*frame, info, lut, slot), 0u);
  EXPECT_EQ(slot.points.data(), storage);
  ASSERT_EQ(slot.points.size(), ref.points.size());
  ASSERT_GT(ref.points.size(), 0u);
  EXPECT_EQ(slot.stamp_ns, ref.stamp_ns);
  EXPECT_EQ(slot.frame_id, ref.frame_id);
  for (std::size_t i = 0; i < ref.points.size(); i += 17) {
    EXPECT_EQ(slot.points[i].x, ref.points[i].x);
    EXPECT_EQ(slot.points[i].column, ref.points[i].column);
    EXPECT_EQ(slot.points[i].time_s, ref.points[i].time_s);
  }
  galibr::LidarScan small;
  small.points.reserve(10);
  EXPECT_EQ(dr::ouster::fill_lidar_scan(*frame, info, lut, small), ref.points.size() - small.points.capacity());
}
