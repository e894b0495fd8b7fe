#pragma once
// The LiDAR part of an onboard recording: lidar.pcap (Ouster UDP lidar packets) + lidar.json (the
// sensor's metadata). Scans are assembled by the Ouster driver (drivers/ouster, drivers/io/pcap_*).
// Indexing pass at open (stamps, packet counts), then scans decoded on demand.
#include "core/types.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace galibr::drivers {

struct RecordingLidarInfo {
  std::string model;     // prod_line, e.g. "OS-0-128"
  std::string profile;   // UDP lidar profile
  std::string mode;      // e.g. "1024x10"
  double rate_hz = 0;    // frames_per_second of the mode
  std::uint64_t packets = 0;
  std::uint64_t packets_lost = 0;
  std::uint64_t packets_other = 0;  // IMU / foreign packets skipped
};

class RecordingLidar {
 public:
  virtual ~RecordingLidar() = default;
  virtual const RecordingLidarInfo& info() const = 0;
  virtual const std::vector<std::int64_t>& stamps_ns() const = 0;
  virtual LidarScan scan(std::size_t i) = 0;
};

// InputError naming the file for unreadable pcap / metadata.
std::unique_ptr<RecordingLidar> open_recording_lidar(const std::filesystem::path& pcap,
                                                     const std::filesystem::path& metadata_json);

}  // namespace galibr::drivers
