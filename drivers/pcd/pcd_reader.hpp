#pragma once
// Point Cloud Library PCD files (format v0.7; v0.6 headers without VIEWPOINT are accepted): DATA
// ascii, binary and binary_compressed (LZF, fields stored one after another). Fields x, y, z are
// required; intensity, ring and a per-point time (`timestamp`, `time` or `t`) are read when present,
// every other field is skipped. Any field type PCL writes (F 4/8, I and U 1/2/4/8) is accepted.
// Bad input throws InputError naming the file and the header line / field / point that is wrong.
#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace galibr::drivers {

struct PcdCloud {
  std::vector<std::string> fields;      // as in the header, in order
  std::string data_format;              // ascii / binary / binary_compressed
  std::vector<Eigen::Vector3f> points;  // non-finite points (NaN, organised clouds' holes) dropped
  std::vector<float> intensity;         // empty when the file has none; else one per point
  std::vector<int> ring;                // empty when the file has none
  std::vector<double> time;             // empty when the file has none (units as stored)
  std::size_t dropped_non_finite = 0;
};

PcdCloud read_pcd(const std::filesystem::path& path);
// The same from bytes already in memory; `name` is used in error messages.
PcdCloud parse_pcd(const std::vector<std::uint8_t>& bytes, const std::string& name);

}  // namespace galibr::drivers
