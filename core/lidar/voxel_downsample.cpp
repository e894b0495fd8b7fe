#include "core/lidar/voxel_downsample.hpp"
#include "core/lidar/floor_int.hpp"

#include <algorithm>
#include <cmath>

namespace galibr::lidar {

namespace {
constexpr std::uint64_t kOccupied = 1ull << 63;
constexpr std::uint64_t kAxisMask = (1ull << 21) - 1;
}  // namespace

VoxelDownsampler::VoxelDownsampler(std::size_t max_voxels) : max_voxels_(std::max<std::size_t>(max_voxels, 16)) {
  std::size_t slots = 1;
  while (slots < 2 * max_voxels_) slots <<= 1;
  table_.assign(slots, 0);
  full_mask_ = static_cast<std::uint32_t>(slots - 1);
  mask_ = static_cast<std::uint32_t>(std::min(slots, kMinActiveSlots) - 1);
}

VoxelDownsampler::Add VoxelDownsampler::add(const Eigen::Vector3f& p, float inv) {
  const float fx = p.x() * inv, fy = p.y() * inv, fz = p.z() * inv;
  // Consecutive points of a scan often share a voxel: a repeat of the previous key is a duplicate.
  // floor(f) == k exactly when k <= f < k + 1 (k is an exact float), so the test needs no floor.
  if (have_last_ && fx >= last_lo_[0] && fx < last_lo_[0] + 1.0f && fy >= last_lo_[1] && fy < last_lo_[1] + 1.0f &&
      fz >= last_lo_[2] && fz < last_lo_[2] + 1.0f)
    return Add::kDuplicate;
  const std::int32_t x = floor_to_int(fx);
  const std::int32_t y = floor_to_int(fy);
  const std::int32_t z = floor_to_int(fz);
  if (have_last_ && x == last_[0] && y == last_[1] && z == last_[2]) return Add::kDuplicate;
  have_last_ = true;
  last_lo_[0] = static_cast<float>(x);
  last_lo_[1] = static_cast<float>(y);
  last_lo_[2] = static_cast<float>(z);
  last_[0] = x;
  last_[1] = y;
  last_[2] = z;
  const auto ux = static_cast<std::uint32_t>(x), uy = static_cast<std::uint32_t>(y), uz = static_cast<std::uint32_t>(z);
  const std::uint64_t key = kOccupied | (ux & kAxisMask) | (static_cast<std::uint64_t>(uy & kAxisMask) << 21) |
                            (static_cast<std::uint64_t>(uz & kAxisMask) << 42);
  // Home slot: the 2x2x2 block's hash picks a line of eight slots, the position inside the block the
  // slot in that line.
  std::uint32_t h = (ux >> 1) * 73856093u ^ (uy >> 1) * 19349669u ^ (uz >> 1) * 83492791u;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  std::uint32_t s = ((h << 3) | (ux & 1u) | ((uy & 1u) << 1) | ((uz & 1u) << 2)) & mask_;
  while (true) {
    std::uint64_t& slot = table_[s];
    if (slot == 0) {
      if (used_ >= max_voxels_) {
        ++dropped_;
        return Add::kFull;
      }
      // Keep the active prefix at most half full (short probe chains); grow it while it can.
      if (mask_ < full_mask_ && 2 * (used_ + 1) > static_cast<std::size_t>(mask_) + 1) return Add::kGrow;
      slot = key;
      ++used_;
      return Add::kKept;
    }
    if (slot == key) return Add::kDuplicate;
    s = (s + 1) & mask_;
  }
}

void VoxelDownsampler::begin_pass() {
  std::fill(table_.begin(), table_.begin() + static_cast<std::ptrdiff_t>(mask_) + 1, std::uint64_t{0});
  used_ = 0;
  dropped_ = 0;
  have_last_ = false;
}

template <typename IndexAt>
void VoxelDownsampler::run_impl(const Eigen::Vector3f* pts, std::size_t n, IndexAt index_at, double voxel_size,
                                std::vector<std::uint32_t>& out) {
  const float inv = static_cast<float>(1.0 / voxel_size);
  while (true) {
    out.clear();
    begin_pass();
    bool grow = false;
    for (std::size_t i = 0; i < n && !grow; ++i) {
      const std::uint32_t j = index_at(i);
      switch (add(pts[j], inv)) {
        case Add::kKept: out.push_back(j); break;
        case Add::kGrow: grow = true; break;
        default: break;
      }
    }
    if (!grow) return;
    // Grow the active prefix 4x (at most the whole table) and start this call again (begin_pass
    // clears the new prefix).
    mask_ = std::min(full_mask_, (mask_ << 2) | 3u);
  }
}

void VoxelDownsampler::run(const Eigen::Vector3f* pts, std::size_t n, double voxel_size,
                           std::vector<std::uint32_t>& out) {
  run_impl(pts, n, [](std::size_t i) { return static_cast<std::uint32_t>(i); }, voxel_size, out);
}

void VoxelDownsampler::run(const Eigen::Vector3f* pts, const std::uint32_t* indices, std::size_t n,
                           double voxel_size, std::vector<std::uint32_t>& out) {
  run_impl(pts, n, [indices](std::size_t i) { return indices[i]; }, voxel_size, out);
}

}  // namespace galibr::lidar
