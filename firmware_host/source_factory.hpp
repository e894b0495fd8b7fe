#pragma once
// --lidar / --camera specs -> source objects (implementations by G2 in drivers/, picked up
// through the headers named in sources.hpp when they exist in this build).
#include "firmware_host/sources.hpp"

#include <memory>
#include <string>

namespace galibr::firmware {

// "udp:HOST:PORT". Throws std::invalid_argument on bad syntax.
LidarSourceSpec parse_lidar_spec(const std::string& spec, const std::string& metadata, std::size_t max_points);
// "v4l2:/dev/videoN" | "frames:DIR". Throws std::invalid_argument on bad syntax.
CameraSourceSpec parse_camera_spec(const std::string& spec, int width, int height, double fps, bool gray);

// Throw std::runtime_error when this build has no implementation of the scheme.
std::unique_ptr<LidarSource> make_lidar_source(const LidarSourceSpec& spec);
std::unique_ptr<CameraSource> make_camera_source(const CameraSourceSpec& spec);

}  // namespace galibr::firmware
