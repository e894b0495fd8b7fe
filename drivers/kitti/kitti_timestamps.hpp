#pragma once
// KITTI time files. Raw drives: timestamps.txt, one "YYYY-MM-DD HH:MM:SS.nnnnnnnnn" a line (UTC,
// nanosecond fraction of 1-9 digits). Odometry: times.txt, one seconds value (float) a line.
// Both return int64 ns; raw stamps are ns since the Unix epoch, odometry ones since the sequence start.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace galibr::drivers {

// Parses one raw-format line; returns false when malformed.
bool parse_kitti_datetime(const std::string& text, std::int64_t* ns);
std::vector<std::int64_t> read_kitti_raw_timestamps(const std::filesystem::path& path);
std::vector<std::int64_t> read_kitti_odometry_times(const std::filesystem::path& path);

}  // namespace galibr::drivers
