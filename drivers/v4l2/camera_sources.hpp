#pragma once
// galibrd camera sources (factory hook of firmware_host/sources.hpp):
//   v4l2:/dev/videoN[@mjpeg]  live V4L2 capture (YUYV by default), stamps CLOCK_MONOTONIC
//                             (start of exposure as uvcvideo reports it)
//   frames:RECORDING_DIR      recorded frames released by the LiDAR clock (frame_release.hpp);
//                             stamps are already on the LiDAR clock (frames/timestamps.txt)
#include "firmware_host/sources.hpp"

#include <memory>

namespace galibr::drivers {

// Throws std::runtime_error (InputError) naming the source when it cannot be created.
std::unique_ptr<galibr::firmware::CameraSource> make_camera_source(const galibr::firmware::CameraSourceSpec& spec);

}  // namespace galibr::drivers
