#include "drivers/v4l2/frames_camera_source.hpp"

#include "drivers/io/camera_info_yaml.hpp"
#include "drivers/io/image_file.hpp"
#include "drivers/io/input_error.hpp"
#include "rt/monotonic_time.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace galibr::drivers {

using galibr::firmware::PollResult;

FramesCameraSource::FramesCameraSource(std::filesystem::path recording_dir, bool gray, LidarClockFeed& clock)
    : dir_(std::move(recording_dir)), gray_(gray), clock_(clock) {
  // The recording's own camera model, known before open(): the daemon sizes its frame slots and
  // builds its calibrator from it before the camera thread opens the source.
  const auto yaml = dir_ / "camera.yaml";
  if (std::filesystem::exists(yaml)) intrinsics_ = read_camera_info_yaml(yaml);
}

std::string FramesCameraSource::describe() const {
  return "frames " + dir_.string() + " (" + std::to_string(log_.images.size()) +
         " frames released by the LiDAR clock; stamps on the LiDAR clock)";
}

void FramesCameraSource::open() {
  if (!std::filesystem::is_directory(dir_)) throw InputError(dir_.string(), "recording directory not found");
  log_ = read_frame_log(dir_ / "frames");
  if (log_.images.empty()) throw InputError((dir_ / "frames").string(), "no frames in the recording");
  release_.emplace(log_.stamps_ns);
}

bool FramesCameraSource::intrinsics(galibr::CameraIntrinsics* out) const {
  if (!intrinsics_) return false;
  if (out) *out = *intrinsics_;
  return true;
}

PollResult FramesCameraSource::poll(std::int64_t timeout_ns, galibr::CameraFrame* frame, std::int64_t* host_arrival_ns) {
  if (!release_) return PollResult::kError;
  const std::int64_t deadline = rt::monotonic_ns() + std::max<std::int64_t>(0, timeout_ns);
  for (;;) {
    if (release_->done()) return PollResult::kEnd;
    const long due = release_->next_due(clock_.now());
    if (due >= 0) {
      const auto i = static_cast<std::size_t>(due);
      ++counters_.packets;
      cv::Mat img;
      try {
        img = read_image_file(log_.images[i]);
      } catch (const InputError&) {
        ++counters_.bad_packets;
        return PollResult::kError;
      }
      if (gray_ && img.channels() == 3) cv::cvtColor(img, frame->image, cv::COLOR_BGR2GRAY);
      else if (!gray_ && img.channels() == 1) cv::cvtColor(img, frame->image, cv::COLOR_GRAY2BGR);
      else img.copyTo(frame->image);
      frame->stamp_ns = log_.stamps_ns[i];
      frame->index = static_cast<std::uint32_t>(i);
      if (host_arrival_ns) *host_arrival_ns = rt::monotonic_ns();
      ++counters_.items;
      return PollResult::kData;
    }
    const std::int64_t now = rt::monotonic_ns();
    if (now >= deadline) return PollResult::kNothing;
    rt::sleep_until_ns(std::min(deadline, now + 1'000'000));  // re-check the LiDAR clock every 1 ms
  }
}

}  // namespace galibr::drivers
