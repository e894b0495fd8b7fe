#pragma once
// CameraSource for hardware-in-the-loop replay: the frames of a recording (frames/%06d.png +
// frames/timestamps.txt on the LiDAR clock, camera.yaml intrinsics) are released when the LiDAR
// clock fed by the live LiDAR source passes each frame's stamp (drivers/recording/frame_release).
// Image files are read from disk as they are released (not an RT path: this source exists for
// replay on a development host).
#include "drivers/recording/frame_log.hpp"
#include "drivers/recording/frame_release.hpp"
#include "firmware_host/sources.hpp"

#include <filesystem>
#include <memory>
#include <optional>

namespace galibr::drivers {

class FramesCameraSource final : public galibr::firmware::CameraSource {
 public:
  FramesCameraSource(std::filesystem::path recording_dir, bool gray, LidarClockFeed& clock = lidar_clock_feed());
  std::string describe() const override;
  void open() override;  // reads frames/timestamps.txt and camera.yaml; InputError when missing
  bool intrinsics(galibr::CameraIntrinsics* out) const override;
  galibr::firmware::PollResult poll(std::int64_t timeout_ns, galibr::CameraFrame* frame,
                                    std::int64_t* host_arrival_ns) override;
  void close() override {}
  galibr::firmware::SourceCounters counters() const override { return counters_; }
  std::size_t frame_count() const { return log_.images.size(); }

 private:
  std::filesystem::path dir_;
  bool gray_;
  LidarClockFeed& clock_;
  FrameLog log_;
  std::optional<FrameRelease> release_;
  std::optional<galibr::CameraIntrinsics> intrinsics_;
  galibr::firmware::SourceCounters counters_;
};

}  // namespace galibr::drivers
