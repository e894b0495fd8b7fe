#include "drivers/v4l2/v4l2_camera_source.hpp"

#include "rt/monotonic_time.hpp"

#include <opencv2/imgproc.hpp>

namespace galibr::drivers::v4l2 {

using galibr::firmware::PollResult;

V4l2CameraSource::V4l2CameraSource(V4l2CameraConfig config, bool gray, V4l2Syscalls& sys)
    : config_(config), gray_(gray), camera_(std::move(config), sys) {}

std::string V4l2CameraSource::describe() const {
  return "v4l2 " + config_.device + " " + (config_.format == PixelFormat::Yuyv ? "YUYV " : "MJPEG ") +
         std::to_string(config_.width) + "x" + std::to_string(config_.height) + "@" + std::to_string(config_.fps) +
         " (stamps CLOCK_MONOTONIC)";
}

PollResult V4l2CameraSource::poll(std::int64_t timeout_ns, galibr::CameraFrame* frame, std::int64_t* host_arrival_ns) {
  const int timeout_ms = timeout_ns <= 0 ? 0 : static_cast<int>((timeout_ns + 999'999) / 1'000'000);
  std::int64_t stamp = 0;
  std::uint32_t sequence = 0;
  cv::Mat& target = gray_ ? frame->image : gray_image_;
  switch (camera_.grab(target, stamp, sequence, timeout_ms)) {
    case GrabStatus::Frame: break;
    case GrabStatus::Timeout:
    case GrabStatus::Again: return PollResult::kNothing;
    case GrabStatus::Dropped:
    case GrabStatus::Disconnected: return PollResult::kError;
  }
  if (!gray_) cv::cvtColor(gray_image_, frame->image, cv::COLOR_GRAY2BGR);  // no-op realloc at same size
  frame->stamp_ns = stamp;
  frame->index = sequence;
  if (host_arrival_ns) *host_arrival_ns = rt::monotonic_ns();
  return PollResult::kData;
}

galibr::firmware::SourceCounters V4l2CameraSource::counters() const {
  const V4l2Stats s = camera_.stats();
  galibr::firmware::SourceCounters c;
  c.packets = s.frames + s.error_flag + s.short_frames + s.decode_errors + s.eio;
  c.packets_dropped = s.dropped_by_driver;
  c.bad_packets = s.error_flag + s.short_frames + s.decode_errors + s.eio;
  c.items = s.frames;
  return c;
}

}  // namespace galibr::drivers::v4l2
