#pragma once
// Test-only cache of the LiDAR front end's per-scan outputs (LidarGroundSample, exactly what
// Calibrator::add_scan() keeps), so that camera/GP-init tests on real data do not re-run the LiDAR
// stage every time. Opt-in: only when GALIBR_LIDAR_CACHE_DIR is set; the file is keyed by a name
// the test chooses and the number of scans. Without the variable the front end simply runs.
// A stale cache (the LiDAR code changed) is the user's to delete; the variable is a developer aid.
#include "core/gpinit/lidar_frontend.hpp"
#include "core/pipeline/calibrator.hpp"

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace galibr::test {

namespace detail {
template <class T>
void put(std::ofstream& o, const T& v) { o.write(reinterpret_cast<const char*>(&v), sizeof v); }
template <class T>
bool get(std::ifstream& i, T& v) { return static_cast<bool>(i.read(reinterpret_cast<char*>(&v), sizeof v)); }

inline void put_points(std::ofstream& o, const std::vector<Eigen::Vector3f>& p) {
  const std::uint64_t n = p.size();
  put(o, n);
  for (const auto& q : p) { put(o, q.x()); put(o, q.y()); put(o, q.z()); }
}
inline bool get_points(std::ifstream& i, std::vector<Eigen::Vector3f>& p) {
  std::uint64_t n = 0;
  if (!get(i, n) || n > 100'000'000) return false;
  p.resize(n);
  for (auto& q : p)
    if (!get(i, q.x()) || !get(i, q.y()) || !get(i, q.z())) return false;
  return true;
}
}  // namespace detail

inline constexpr std::uint32_t kLidarCacheMagic = 0x47414c32;  // "GAL2"

inline bool read_lidar_cache(const std::filesystem::path& file, std::vector<LidarGroundSample>* out) {
  std::ifstream in(file, std::ios::binary);
  std::uint32_t magic = 0;
  std::uint64_t n = 0;
  if (!detail::get(in, magic) || magic != kLidarCacheMagic || !detail::get(in, n)) return false;
  out->assign(n, {});
  for (auto& s : *out) {
    std::uint8_t ok = 0;
    if (!detail::get(in, s.stamp_ns)) return false;
    for (int k = 0; k < 16; ++k)
      if (!detail::get(in, s.T_world_lidar.matrix().data()[k])) return false;
    if (!detail::get(in, ok) || !detail::get(in, s.normal.x()) || !detail::get(in, s.normal.y()) ||
        !detail::get(in, s.normal.z()) || !detail::get(in, s.d))
      return false;
    s.plane_ok = ok != 0;
    std::uint8_t unconstrained = 0;
    if (!detail::get(in, s.weak_translation_count) || s.weak_translation_count < 0 || s.weak_translation_count > 3 ||
        !detail::get(in, unconstrained))
      return false;
    s.odometry_unconstrained = unconstrained != 0;
    for (auto& w : s.weak_translation)
      if (!detail::get(in, w.x()) || !detail::get(in, w.y()) || !detail::get(in, w.z())) return false;
    if (!detail::get_points(in, s.ground) || !detail::get_points(in, s.non_ground)) return false;
  }
  return true;
}

inline void write_lidar_cache(const std::filesystem::path& file, const std::vector<LidarGroundSample>& samples) {
  std::filesystem::create_directories(file.parent_path());
  const auto tmp = file.string() + ".tmp";
  {
    std::ofstream o(tmp, std::ios::binary);
    detail::put(o, kLidarCacheMagic);
    detail::put(o, static_cast<std::uint64_t>(samples.size()));
    for (const auto& s : samples) {
      detail::put(o, s.stamp_ns);
      for (int k = 0; k < 16; ++k) detail::put(o, s.T_world_lidar.matrix().data()[k]);
      detail::put(o, static_cast<std::uint8_t>(s.plane_ok));
      detail::put(o, s.normal.x());
      detail::put(o, s.normal.y());
      detail::put(o, s.normal.z());
      detail::put(o, s.d);
      detail::put(o, s.weak_translation_count);
      detail::put(o, static_cast<std::uint8_t>(s.odometry_unconstrained));
      for (const auto& w : s.weak_translation) { detail::put(o, w.x()); detail::put(o, w.y()); detail::put(o, w.z()); }
      detail::put_points(o, s.ground);
      detail::put_points(o, s.non_ground);
    }
  }
  std::filesystem::rename(tmp, file);
}

// The LiDAR samples of scans 0..count-1 (`scan(i)` loads scan i), from the cache when enabled
// and present, else by running the default LiDAR front end (and writing the cache when enabled).
inline std::vector<LidarGroundSample> lidar_samples(const std::string& name, std::size_t count,
                                                    const std::function<LidarScan(std::size_t)>& scan,
                                                    const CalibratorPipelineConfig& pipeline = {}) {
  std::vector<LidarGroundSample> out;
  const char* dir = std::getenv("GALIBR_LIDAR_CACHE_DIR");
  std::filesystem::path file;
  if (dir && *dir) {
    file = std::filesystem::path(dir) / (name + "_" + std::to_string(count) + ".bin");
    if (read_lidar_cache(file, &out) && out.size() == count) return out;
    out.clear();
  }
  gpinit::LidarFrontend front;
  for (std::size_t i = 0; i < count; ++i) {
    const LidarScan s = scan(i);
    const gpinit::LidarFrameResult& r = front.process(s);
    out.push_back(make_lidar_sample(front, r, pipeline));
  }
  if (!file.empty()) write_lidar_cache(file, out);
  return out;
}

}  // namespace galibr::test
