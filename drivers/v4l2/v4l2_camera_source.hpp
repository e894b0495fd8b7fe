#pragma once
// CameraSource over V4l2Camera: fills the daemon's preallocated frame slot in place.
#include "drivers/v4l2/v4l2_camera.hpp"
#include "firmware_host/sources.hpp"

namespace galibr::drivers::v4l2 {

class V4l2CameraSource final : public galibr::firmware::CameraSource {
 public:
  V4l2CameraSource(V4l2CameraConfig config, bool gray, V4l2Syscalls& sys = real_v4l2_syscalls());
  std::string describe() const override;
  void open() override { camera_.open(); }
  galibr::firmware::PollResult poll(std::int64_t timeout_ns, galibr::CameraFrame* frame,
                                    std::int64_t* host_arrival_ns) override;
  void close() override { camera_.close(); }
  galibr::firmware::SourceCounters counters() const override;
  const V4l2Camera& camera() const { return camera_; }

 private:
  V4l2CameraConfig config_;
  bool gray_;
  V4l2Camera camera_;
  cv::Mat gray_image_;
};

}  // namespace galibr::drivers::v4l2
