#include "firmware_host/source_factory.hpp"

#include <stdexcept>

#if !defined(GALIBR_NO_LIVE_SOURCES) && __has_include("drivers/ouster/udp_lidar_source.hpp")
#include "drivers/ouster/udp_lidar_source.hpp"
#define GALIBR_HAVE_UDP_LIDAR 1
#endif
#if !defined(GALIBR_NO_LIVE_SOURCES) && __has_include("drivers/v4l2/camera_sources.hpp")
#include "drivers/v4l2/camera_sources.hpp"
#define GALIBR_HAVE_CAMERA_SOURCES 1
#endif

namespace galibr::firmware {

LidarSourceSpec parse_lidar_spec(const std::string& spec, const std::string& metadata, std::size_t max_points) {
  const std::string usage = "--lidar: expected udp:HOST:PORT, got '" + spec + "'";
  LidarSourceSpec out;
  if (spec.rfind("udp:", 0) != 0) throw std::invalid_argument(usage);
  const std::string rest = spec.substr(4);
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == rest.size()) throw std::invalid_argument(usage);
  out.scheme = "udp";
  out.host = rest.substr(0, colon);
  try {
    std::size_t used = 0;
    out.port = std::stoi(rest.substr(colon + 1), &used);
    if (used != rest.size() - colon - 1 || out.port <= 0 || out.port > 65535) throw std::invalid_argument(usage);
  } catch (const std::logic_error&) {
    throw std::invalid_argument(usage);
  }
  out.metadata_path = metadata;
  out.max_points = max_points;
  return out;
}

CameraSourceSpec parse_camera_spec(const std::string& spec, int width, int height, double fps, bool gray) {
  CameraSourceSpec out;
  const std::size_t colon = spec.find(':');
  if (colon == std::string::npos || colon + 1 == spec.size())
    throw std::invalid_argument("--camera: expected v4l2:/dev/videoN or frames:DIR, got '" + spec + "'");
  out.scheme = spec.substr(0, colon);
  out.location = spec.substr(colon + 1);
  if (out.scheme != "v4l2" && out.scheme != "frames")
    throw std::invalid_argument("--camera: unknown source '" + out.scheme + "' (expected v4l2 or frames)");
  out.width = width;
  out.height = height;
  out.fps = fps;
  out.gray = gray;
  return out;
}

std::unique_ptr<LidarSource> make_lidar_source(const LidarSourceSpec& spec) {
#ifdef GALIBR_HAVE_UDP_LIDAR
  if (spec.scheme == "udp") return drivers::make_udp_lidar_source(spec);
#endif
  throw std::runtime_error("--lidar " + spec.scheme + ": no such LiDAR source in this build");
}

std::unique_ptr<CameraSource> make_camera_source(const CameraSourceSpec& spec) {
#ifdef GALIBR_HAVE_CAMERA_SOURCES
  return drivers::make_camera_source(spec);
#else
  throw std::runtime_error("--camera " + spec.scheme + ": no such camera source in this build");
#endif
}

}  // namespace galibr::firmware
