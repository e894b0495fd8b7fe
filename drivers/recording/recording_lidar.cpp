#include "drivers/recording/recording_lidar.hpp"

#include "drivers/io/input_error.hpp"

namespace galibr::drivers {

// Placeholder until the Ouster pcap source (drivers/io/pcap_*, drivers/ouster) lands.
std::unique_ptr<RecordingLidar> open_recording_lidar(const std::filesystem::path& pcap,
                                                     const std::filesystem::path& metadata_json) {
  if (!std::filesystem::is_regular_file(pcap)) throw InputError(pcap.string(), "LiDAR capture not found");
  if (!std::filesystem::is_regular_file(metadata_json))
    throw InputError(metadata_json.string(), "Ouster metadata not found");
  throw InputError(pcap.string(), "Ouster pcap reading is not available in this build yet");
}

}  // namespace galibr::drivers
