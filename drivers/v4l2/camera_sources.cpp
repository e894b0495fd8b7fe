#include "drivers/v4l2/camera_sources.hpp"

#include "drivers/io/input_error.hpp"
#include "drivers/v4l2/frames_camera_source.hpp"
#include "drivers/v4l2/v4l2_camera_source.hpp"

namespace galibr::drivers {

std::unique_ptr<galibr::firmware::CameraSource> make_camera_source(const galibr::firmware::CameraSourceSpec& spec) {
  if (spec.scheme == "frames") {
    if (spec.location.empty()) throw InputError("--camera frames:", "needs a recording directory");
    return std::make_unique<FramesCameraSource>(spec.location, spec.gray);
  }
  if (spec.scheme == "v4l2") {
    v4l2::V4l2CameraConfig c;
    std::string dev = spec.location;
    if (const auto at = dev.rfind('@'); at != std::string::npos) {
      const std::string fmt = dev.substr(at + 1);
      dev = dev.substr(0, at);
      if (fmt == "mjpeg") c.format = v4l2::PixelFormat::Mjpeg;
      else if (fmt != "yuyv") throw InputError("--camera v4l2:" + spec.location, "format must be @yuyv or @mjpeg");
    }
    if (dev.empty()) throw InputError("--camera v4l2:", "needs a device path (/dev/videoN)");
    c.device = dev;
    if (spec.width > 0) c.width = spec.width;
    if (spec.height > 0) c.height = spec.height;
    if (spec.fps > 0) c.fps = static_cast<int>(spec.fps + 0.5);
    return std::make_unique<v4l2::V4l2CameraSource>(c, spec.gray);
  }
  throw InputError("--camera " + spec.scheme + ":" + spec.location, "unknown camera scheme (v4l2 | frames)");
}

}  // namespace galibr::drivers
