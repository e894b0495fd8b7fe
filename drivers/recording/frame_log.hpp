#pragma once
// The camera part of an onboard recording: frames/%06d.png (or .jpg), one image per frame, and
// frames/timestamps.txt with one int64 nanosecond stamp per line on the LiDAR clock, in image order.
// The number of stamps must equal the number of images; stamps must strictly increase.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace galibr::drivers {

struct FrameLog {
  std::vector<std::filesystem::path> images;  // sorted by name
  std::vector<std::int64_t> stamps_ns;
};

FrameLog read_frame_log(const std::filesystem::path& frames_dir);
std::vector<std::int64_t> read_ns_stamps(const std::filesystem::path& path);
// Writer used by `galibr sim` / `galibr record`: "%06d.<ext>" names and timestamps.txt.
std::string frame_file_name(std::size_t index, const std::string& ext = "png");
std::string format_ns_stamps(const std::vector<std::int64_t>& stamps_ns);

}  // namespace galibr::drivers
