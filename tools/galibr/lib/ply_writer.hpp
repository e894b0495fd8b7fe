#pragma once
// PLY export of a labelled point cloud (x y z, int label, uchar red green blue), ascii or binary
// little-endian, readable by any point-cloud viewer (CloudCompare, MeshLab, Open3D, ...).
// Label convention used by `galibr ground`: 0 unlabelled (outside the field / outlier), 1 ground,
// 2 non-ground without a cluster, 3 + k object cluster k.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace galibr::tools {

struct PlyPoint {
  float x = 0, y = 0, z = 0;
  std::int32_t label = 0;
  std::uint8_t r = 0, g = 0, b = 0;
};

// Throws std::runtime_error naming the file on failure.
void write_ply(const std::filesystem::path& path, const std::vector<PlyPoint>& points, bool binary);

// Reads back files written by write_ply (for tests and tools). Throws on a malformed file.
std::vector<PlyPoint> read_ply(const std::filesystem::path& path);

// A distinct, stable colour per label (ground grey-green, non-ground red, clusters hashed).
void label_colour(std::int32_t label, std::uint8_t* r, std::uint8_t* g, std::uint8_t* b);

}  // namespace galibr::tools
