// V4L2 capture through the fake driver: negotiation, frames, timestamps and every error path.
#include "drivers/io/input_error.hpp"
#include "drivers/v4l2/v4l2_camera.hpp"
#include "tests/drivers/test_v4l2_fake_device.hpp"

#include <gtest/gtest.h>
#include <linux/videodev2.h>
#include <opencv2/imgcodecs.hpp>

namespace v4 = galibr::drivers::v4l2;
using galibr::drivers::InputError;
using galibr::test::FakeV4l2Device;
using Step = FakeV4l2Device::Step;

namespace {

v4::V4l2CameraConfig config_for(const FakeV4l2Device& dev) {
  v4::V4l2CameraConfig c;
  c.device = dev.path;
  c.width = dev.width;
  c.height = dev.height;
  return c;
}

struct Grabbed {
  v4::GrabStatus status;
  cv::Mat gray;
  std::int64_t stamp = 0;
  std::uint32_t seq = 0;
};

Grabbed grab(v4::V4l2Camera& cam) {
  Grabbed g;
  g.status = cam.grab(g.gray, g.stamp, g.seq);
  return g;
}

bool matches_pattern(const cv::Mat& gray, std::uint32_t seq) {
  for (int r = 0; r < gray.rows; r += 37)
    for (int c = 0; c < gray.cols; c += 13)
      if (gray.at<std::uint8_t>(r, c) != FakeV4l2Device::pattern(seq, r, c)) return false;
  return true;
}

}  // namespace

TEST(V4l2Camera, NegotiatesYuyvMapsBuffersAndDeliversGrayFramesWithMonotonicStamps) {
  FakeV4l2Device dev;
  dev.row_padding = 64;  // bytesperline > 2*width must be honoured
  v4::V4l2Camera cam(config_for(dev), dev);
  cam.open();
  EXPECT_EQ(dev.opens, 1);
  EXPECT_EQ(dev.maps, 4);
  EXPECT_EQ(dev.streamons, 1);
  EXPECT_EQ(cam.bytes_per_line(), 2 * 640 + 64);
  EXPECT_EQ(dev.queued_count(), 4u);
  for (std::uint32_t i = 0; i < 10; ++i) {
    Grabbed g = grab(cam);
    ASSERT_EQ(g.status, v4::GrabStatus::Frame) << i;
    EXPECT_EQ(g.seq, i);
    EXPECT_EQ(g.gray.type(), CV_8UC1);
    EXPECT_EQ(g.gray.cols, 640);
    EXPECT_EQ(g.gray.rows, 480);
    EXPECT_TRUE(matches_pattern(g.gray, i));
    EXPECT_EQ(g.stamp, dev.last_stamp_ns);  // timeval (µs) -> ns, exact for µs-aligned stamps
    EXPECT_EQ(dev.queued_count(), 4u) << "every buffer is given back";
  }
  EXPECT_EQ(cam.stats().frames, 10u);
  EXPECT_EQ(cam.stats().dropped_by_driver, 0u);
  cam.close();
  EXPECT_EQ(dev.unmaps, 4);
  EXPECT_EQ(dev.closes, 1);
}

TEST(V4l2Camera, RejectsANodeThatIsNotAStreamingCaptureDevice) {
  FakeV4l2Device dev;
  dev.device_caps = 0x00800000u;  // V4L2_CAP_META_CAPTURE only (the D4XX metadata node)
  v4::V4l2Camera cam(config_for(dev), dev);
  try {
    cam.open();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a video capture node"), std::string::npos) << e.what();
    EXPECT_EQ(e.where(), dev.path);
  }
  EXPECT_EQ(dev.closes, 1) << "the fd is closed on failure";
}

TEST(V4l2Camera, ReportsARefusedPixelFormatAndAMissingDevice) {
  FakeV4l2Device dev;
  dev.formats = {V4L2_PIX_FMT_MJPEG};
  v4::V4l2Camera cam(config_for(dev), dev);
  try {
    cam.open();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not offer YUYV"), std::string::npos) << e.what();
  }
  auto cfg = config_for(dev);
  cfg.device = "/dev/video99";
  v4::V4l2Camera missing(cfg, dev);
  EXPECT_THROW(missing.open(), InputError);
}

TEST(V4l2Camera, RejectsAModeTheDriverAdjusted) {
  FakeV4l2Device dev;
  dev.width = 424;
  dev.height = 240;
  auto cfg = config_for(dev);
  cfg.width = 640;
  cfg.height = 480;
  v4::V4l2Camera cam(cfg, dev);
  EXPECT_THROW(cam.open(), InputError);
}

TEST(V4l2Camera, CountsSequenceGapsAsDriverDrops) {
  FakeV4l2Device dev;
  dev.skip_by = 3;
  dev.script = {Step::Frame, Step::SkipSequence, Step::Frame};
  v4::V4l2Camera cam(config_for(dev), dev);
  EXPECT_EQ(grab(cam).seq, 0u);
  EXPECT_EQ(grab(cam).seq, 4u);
  EXPECT_EQ(grab(cam).seq, 5u);
  EXPECT_EQ(cam.stats().dropped_by_driver, 3u);
  EXPECT_EQ(cam.stats().frames, 3u);
}

TEST(V4l2Camera, RetriesOnEagainAndTimeout) {
  FakeV4l2Device dev;
  dev.script = {Step::Again, Step::Timeout, Step::Frame};
  v4::V4l2Camera cam(config_for(dev), dev);
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Again);
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Timeout);
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Frame);
  EXPECT_EQ(cam.stats().eagain, 1u);
  EXPECT_EQ(cam.stats().timeouts, 1u);
}

TEST(V4l2Camera, RequeuesTheBufferAfterEioAndKeepsStreaming) {
  FakeV4l2Device dev;
  dev.script = {Step::Eio, Step::Eio, Step::Frame};
  v4::V4l2Camera cam(config_for(dev), dev);
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Dropped);
  EXPECT_EQ(dev.queued_count(), 4u) << "the buffer the driver dequeued with EIO went back";
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Dropped);
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Frame);
  EXPECT_EQ(cam.stats().eio, 2u);
  EXPECT_EQ(cam.stats().eio_requeued, 2u);
  EXPECT_EQ(cam.stats().disconnects, 0u);
  // Without the requeue the driver would starve after 4 EIOs; it does not.
  for (int i = 0; i < 6; ++i) dev.script.push_back(Step::Eio);
  dev.script.push_back(Step::Frame);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(grab(cam).status, v4::GrabStatus::Dropped);
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Frame);
}

TEST(V4l2Camera, PersistentEioIsTreatedAsALostDevice) {
  FakeV4l2Device dev;
  auto cfg = config_for(dev);
  cfg.max_consecutive_eio = 3;
  for (int i = 0; i < 4; ++i) dev.script.push_back(Step::Eio);
  v4::V4l2Camera cam(cfg, dev);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(grab(cam).status, v4::GrabStatus::Dropped);
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Disconnected);
  EXPECT_EQ(cam.stats().disconnects, 1u);
  EXPECT_FALSE(cam.streaming());
}

TEST(V4l2Camera, DropsErrorFlaggedAndShortBuffersButRequeuesThem) {
  FakeV4l2Device dev;
  dev.script = {Step::ErrorFlag, Step::Short, Step::Frame};
  v4::V4l2Camera cam(config_for(dev), dev);
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Dropped);
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Dropped);
  Grabbed g = grab(cam);
  EXPECT_EQ(g.status, v4::GrabStatus::Frame);
  EXPECT_TRUE(matches_pattern(g.gray, 2));
  EXPECT_EQ(cam.stats().error_flag, 1u);
  EXPECT_EQ(cam.stats().short_frames, 1u);
  EXPECT_EQ(dev.queued_count(), 4u);
}

TEST(V4l2Camera, StampsAtDequeueWhenTheDriverGivesNoMonotonicTimestamp) {
  FakeV4l2Device dev;
  dev.script = {Step::NoTimestamp};
  v4::V4l2Camera cam(config_for(dev), dev);
  Grabbed g = grab(cam);
  ASSERT_EQ(g.status, v4::GrabStatus::Frame);
  EXPECT_NE(g.stamp, dev.last_stamp_ns);
  EXPECT_GT(g.stamp, 0);
  EXPECT_EQ(cam.stats().host_stamped, 1u);
}

TEST(V4l2Camera, ReopensAfterUnplugWithExponentialBackoff) {
  FakeV4l2Device dev;
  dev.script = {Step::Frame, Step::Nodev};
  dev.failing_reopens = 3;
  auto cfg = config_for(dev);
  cfg.reopen_backoff_ms = 100;
  cfg.reopen_backoff_max_ms = 300;
  v4::V4l2Camera cam(cfg, dev);
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Frame);
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Disconnected);
  EXPECT_EQ(dev.closes, 1) << "everything is released on ENODEV";
  EXPECT_EQ(dev.unmaps, 4);
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Disconnected);  // attempt 1 fails
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Disconnected);  // attempt 2 fails
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Disconnected);  // attempt 3 fails
  Grabbed g = grab(cam);                                       // attempt 4 reopens
  EXPECT_EQ(g.status, v4::GrabStatus::Frame);
  EXPECT_EQ(dev.sleeps, (std::vector<int>{100, 200, 300, 300})) << "doubling, capped";
  EXPECT_EQ(dev.opens, 2);
  EXPECT_EQ(cam.stats().disconnects, 1u);
  EXPECT_EQ(cam.stats().reopen_failures, 3u);
  EXPECT_EQ(cam.stats().reopens, 1u);
  EXPECT_EQ(cam.current_backoff_ms(), 100) << "back-off resets after a successful reopen";
  EXPECT_TRUE(cam.streaming());
}

TEST(V4l2Camera, DecodesMjpegAndCountsUndecodableBuffers) {
  FakeV4l2Device dev;
  dev.formats = {V4L2_PIX_FMT_MJPEG};
  dev.width = 64;
  dev.height = 48;
  cv::Mat src(48, 64, CV_8UC1);
  for (int r = 0; r < 48; ++r)
    for (int c = 0; c < 64; ++c) src.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(r < 24 ? 40 : 200);
  cv::imencode(".jpg", src, dev.mjpeg_payload, {cv::IMWRITE_JPEG_QUALITY, 95});
  auto cfg = config_for(dev);
  cfg.format = v4::PixelFormat::Mjpeg;
  v4::V4l2Camera cam(cfg, dev);
  Grabbed g = grab(cam);
  ASSERT_EQ(g.status, v4::GrabStatus::Frame);
  EXPECT_LT(cv::norm(g.gray, src, cv::NORM_INF), 12.0);
  dev.mjpeg_payload.assign(200, 0x55);  // not a JPEG
  EXPECT_EQ(grab(cam).status, v4::GrabStatus::Dropped);
  EXPECT_EQ(cam.stats().decode_errors, 1u);
}

TEST(V4l2Camera, RejectsTooFewBuffers) {
  FakeV4l2Device dev;
  dev.grant_buffers = 1;
  v4::V4l2Camera cam(config_for(dev), dev);
  EXPECT_THROW(cam.open(), InputError);
}
