#include "core/lidar/voxel_downsample.hpp"

#include <algorithm>
#include <cmath>

namespace galibr::lidar {

VoxelDownsampler::VoxelDownsampler(std::size_t max_voxels) : max_voxels_(std::max<std::size_t>(max_voxels, 16)) {
  std::size_t slots = 1;
  while (slots < 2 * max_voxels_) slots <<= 1;
  table_.assign(slots, Slot{0, 0, 0, 0});
  mask_ = static_cast<std::uint32_t>(slots - 1);
}

bool VoxelDownsampler::add(const Eigen::Vector3f& p, float inv) {
  const std::int32_t x = static_cast<std::int32_t>(std::floor(p.x() * inv));
  const std::int32_t y = static_cast<std::int32_t>(std::floor(p.y() * inv));
  const std::int32_t z = static_cast<std::int32_t>(std::floor(p.z() * inv));
  // Consecutive points of a scan often share a voxel: a repeat of the previous key is a duplicate.
  if (have_last_ && x == last_[0] && y == last_[1] && z == last_[2]) return false;
  have_last_ = true;
  last_[0] = x;
  last_[1] = y;
  last_[2] = z;
  std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u ^ static_cast<std::uint32_t>(y) * 19349669u ^
                    static_cast<std::uint32_t>(z) * 83492791u;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  std::uint32_t s = h & mask_;
  while (true) {
    Slot& slot = table_[s];
    if (slot.gen != gen_) {
      if (used_ >= max_voxels_) {
        ++dropped_;
        return false;
      }
      slot = Slot{x, y, z, gen_};
      ++used_;
      return true;
    }
    if (slot.x == x && slot.y == y && slot.z == z) return false;
    s = (s + 1) & mask_;
  }
}

void VoxelDownsampler::run(const Eigen::Vector3f* pts, std::size_t n, double voxel_size,
                           std::vector<std::uint32_t>& out) {
  out.clear();
  if (++gen_ == 0) {  // wrapped: reset stamps once every 2^32 calls
    std::fill(table_.begin(), table_.end(), Slot{0, 0, 0, 0});
    gen_ = 1;
  }
  used_ = 0;
  dropped_ = 0;
  have_last_ = false;
  const float inv = static_cast<float>(1.0 / voxel_size);
  for (std::size_t i = 0; i < n; ++i)
    if (add(pts[i], inv)) out.push_back(static_cast<std::uint32_t>(i));
}

void VoxelDownsampler::run(const Eigen::Vector3f* pts, const std::uint32_t* indices, std::size_t n,
                           double voxel_size, std::vector<std::uint32_t>& out) {
  out.clear();
  if (++gen_ == 0) {
    std::fill(table_.begin(), table_.end(), Slot{0, 0, 0, 0});
    gen_ = 1;
  }
  used_ = 0;
  dropped_ = 0;
  have_last_ = false;
  const float inv = static_cast<float>(1.0 / voxel_size);
  for (std::size_t i = 0; i < n; ++i)
    if (add(pts[indices[i]], inv)) out.push_back(indices[i]);
}

}  // namespace galibr::lidar
