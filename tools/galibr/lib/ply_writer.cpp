#include "tools/galibr/lib/ply_writer.hpp"

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace galibr::tools {

void label_colour(std::int32_t label, std::uint8_t* r, std::uint8_t* g, std::uint8_t* b) {
  if (label == 0) { *r = 90; *g = 90; *b = 90; return; }
  if (label == 1) { *r = 120; *g = 170; *b = 110; return; }
  if (label == 2) { *r = 220; *g = 60; *b = 50; return; }
  std::uint32_t h = static_cast<std::uint32_t>(label) * 2654435761u;
  h ^= h >> 13;
  *r = static_cast<std::uint8_t>(64 + (h & 0xbf));
  *g = static_cast<std::uint8_t>(64 + ((h >> 8) & 0xbf));
  *b = static_cast<std::uint8_t>(64 + ((h >> 16) & 0xbf));
}

void write_ply(const std::filesystem::path& path, const std::vector<PlyPoint>& points, bool binary) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out << "ply\nformat " << (binary ? "binary_little_endian" : "ascii") << " 1.0\n"
      << "comment galibr ground segmentation: label 0 unlabelled, 1 ground, 2 non-ground, 3+k cluster k\n"
      << "element vertex " << points.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\nproperty int label\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  if (binary) {
    static_assert(sizeof(float) == 4 && sizeof(std::int32_t) == 4);
    char rec[19];
    for (const auto& p : points) {
      // Little-endian host assumed (x86-64 / aarch64 Linux).
      std::memcpy(rec + 0, &p.x, 4);
      std::memcpy(rec + 4, &p.y, 4);
      std::memcpy(rec + 8, &p.z, 4);
      std::memcpy(rec + 12, &p.label, 4);
      rec[16] = static_cast<char>(p.r);
      rec[17] = static_cast<char>(p.g);
      rec[18] = static_cast<char>(p.b);
      out.write(rec, sizeof rec);
    }
  } else {
    for (const auto& p : points)
      out << p.x << ' ' << p.y << ' ' << p.z << ' ' << p.label << ' ' << int(p.r) << ' ' << int(p.g) << ' '
          << int(p.b) << '\n';
  }
  if (!out) throw std::runtime_error("write failed: " + path.string());
}

std::vector<PlyPoint> read_ply(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::string line;
  bool binary = false;
  std::size_t count = 0;
  if (!std::getline(in, line) || line != "ply") throw std::runtime_error(path.string() + ": not a PLY file");
  while (std::getline(in, line)) {
    if (line.rfind("format ", 0) == 0) binary = line.find("binary_little_endian") != std::string::npos;
    if (line.rfind("element vertex ", 0) == 0) count = std::stoul(line.substr(15));
    if (line == "end_header") break;
  }
  std::vector<PlyPoint> pts(count);
  for (auto& p : pts) {
    if (binary) {
      char rec[19];
      if (!in.read(rec, sizeof rec)) throw std::runtime_error(path.string() + ": truncated");
      std::memcpy(&p.x, rec, 4);
      std::memcpy(&p.y, rec + 4, 4);
      std::memcpy(&p.z, rec + 8, 4);
      std::memcpy(&p.label, rec + 12, 4);
      p.r = static_cast<std::uint8_t>(rec[16]);
      p.g = static_cast<std::uint8_t>(rec[17]);
      p.b = static_cast<std::uint8_t>(rec[18]);
    } else {
      int r, g, b;
      if (!(in >> p.x >> p.y >> p.z >> p.label >> r >> g >> b)) throw std::runtime_error(path.string() + ": truncated");
      p.r = static_cast<std::uint8_t>(r);
      p.g = static_cast<std::uint8_t>(g);
      p.b = static_cast<std::uint8_t>(b);
    }
  }
  return pts;
}

}  // namespace galibr::tools
