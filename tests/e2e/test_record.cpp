// `galibr record` end to end, as separate processes on loopback: a simulated recording is replayed
// at 1x (`galibr replay`) into `galibr record --lidar udp:... --camera frames:...`, and the new
// recording must hold the same LiDAR scans (decoded from its pcap) and the same frames with the
// same LiDAR-clock stamps. This is the recorder's real UDP path; the V4L2 camera path is covered
// by the fake-device tests (tests/drivers/test_v4l2_*.cpp).
#include "drivers/ouster/ouster_pcap_source.hpp"
#include "drivers/recording/frame_log.hpp"
#include "tests/test_process.hpp"
#include "tests/test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <thread>

namespace fs = std::filesystem;
using galibr::test::run;
using galibr::test::slurp;
using galibr::test::spawn;

namespace {

std::vector<galibr::drivers::ouster::LidarFrame> frames_of(const fs::path& rec) {
  galibr::drivers::ouster::OusterPcapSource src(rec / "lidar.pcap", rec / "lidar.json");
  std::vector<galibr::drivers::ouster::LidarFrame> out;
  while (auto f = src.next_frame()) out.push_back(std::move(*f));
  return out;
}

}  // namespace

TEST(Record, ReplayedRecordingIsRecordedAgainUnchanged) {
  const fs::path galibr = galibr::test::binary("galibr");
  if (!fs::exists(galibr)) GTEST_SKIP() << "galibr not built";
  const fs::path tmp = galibr::test::temp_dir("record");
  ASSERT_EQ(run({galibr.string(), "sim", "--preset", "quadruped_rough", "--seed", "2", "--frames", "12", "--out",
                 tmp.string(), "--no-kitti"},
                tmp / "sim.txt", std::chrono::seconds(600)),
            0)
      << slurp(tmp / "sim.txt");
  const fs::path original = tmp / "recording", copy = tmp / "recorded";

  const int port = galibr::test::free_udp_port();
  // 12 scans at 10 Hz replay in ~1.2 s; the recorder listens for 6 s and stops by itself.
  const auto recorder = spawn({galibr.string(), "record", "--lidar", "udp:127.0.0.1:" + std::to_string(port),
                               "--metadata", (original / "lidar.json").string(), "--camera",
                               "frames:" + original.string(), "-o", copy.string(), "--seconds", "6"},
                              tmp / "record.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // socket bound
  ASSERT_EQ(run({galibr.string(), "replay", original.string(), "--to", "127.0.0.1:" + std::to_string(port), "--rate",
                 "1", "--quiet"},
                tmp / "replay.txt", std::chrono::seconds(60)),
            0)
      << slurp(tmp / "replay.txt");
  const auto exit = galibr::test::wait_child(recorder, std::chrono::seconds(30));
  const std::string log = slurp(tmp / "record.txt");
  std::printf("%s", log.c_str());
  ASSERT_EQ(exit.code, 0) << log;
  EXPECT_NE(log.find("lost 0"), std::string::npos) << log;

  // Same LiDAR frames, column by column.
  const auto a = frames_of(original), b = frames_of(copy);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    EXPECT_EQ(a[i].frame_id, b[i].frame_id);
    EXPECT_EQ(a[i].timestamp, b[i].timestamp);
    EXPECT_EQ(a[i].range, b[i].range);
  }
  // Same frames, released by the replayed LiDAR clock and written with their LiDAR-clock stamps.
  const auto fa = galibr::drivers::read_frame_log(original / "frames"), fb = galibr::drivers::read_frame_log(copy / "frames");
  ASSERT_GT(fb.stamps_ns.size(), 0u);
  // Frames after the last LiDAR packet cannot be released: at most the final frame period is missing.
  EXPECT_GE(fb.stamps_ns.size() + 2, fa.stamps_ns.size());
  for (std::size_t i = 0; i < fb.stamps_ns.size(); ++i) {
    EXPECT_EQ(fa.stamps_ns[i], fb.stamps_ns[i]);
  }
  const cv::Mat ia = cv::imread(fa.images.front().string()), ib = cv::imread(fb.images.front().string());
  ASSERT_FALSE(ib.empty());
  EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0);
  EXPECT_TRUE(fs::exists(copy / "camera.yaml"));
  fs::remove_all(tmp);
}
