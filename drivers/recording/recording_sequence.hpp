#pragma once
// The onboard recording format (written by `galibr record` on the robot and by `galibr sim`):
//   DIR/lidar.pcap             Ouster UDP lidar packets (libpcap file; IMU packets are skipped)
//   DIR/lidar.json             the sensor's metadata JSON (any firmware layout drivers/ouster reads)
//   DIR/camera.yaml            ROS camera_info YAML (drivers/io/camera_info_yaml.hpp)
//   DIR/frames/000000.png ...  camera frames, %06d.png or %06d.jpg, 8-bit gray or colour
//   DIR/frames/timestamps.txt  one int64 nanosecond stamp per frame (LiDAR clock), same count
// LiDAR stamps come from the packets (first column's timestamp) and are on the same clock.
#include "drivers/dataset.hpp"

#include <filesystem>
#include <memory>

namespace galibr::drivers {

bool looks_like_recording(const std::filesystem::path& dir);
std::unique_ptr<Sequence> open_recording(const std::filesystem::path& dir, const OpenOptions& options);

}  // namespace galibr::drivers
