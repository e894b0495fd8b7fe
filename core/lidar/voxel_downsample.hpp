#pragma once
// Voxel-grid downsampling that keeps the first point falling in each voxel (so the kept points are
// real measurements, KISS-ICP style). The hash table is sized once at construction and reused
// (generation stamps, no clearing): no allocation per call as long as `out` has enough capacity.
// A call probes only an active prefix of the table, sized to twice the voxels seen so far (at least
// kMinActiveSlots): a scan's few thousand voxels then stay in the cache instead of being spread over
// the whole table (4 MB for 131 072 voxels). When a call fills half of the active prefix, the prefix
// grows 4x and the call restarts; the size is kept for later calls.
#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace galibr::lidar {

class VoxelDownsampler {
 public:
  // max_voxels: most voxels one call can produce; further new voxels are ignored (counted).
  explicit VoxelDownsampler(std::size_t max_voxels = 1u << 16);

  // Writes into `out` the indices i (ascending) of the kept points of pts[0..n). out is cleared
  // first; it only allocates if its capacity is below the number of kept voxels.
  void run(const Eigen::Vector3f* pts, std::size_t n, double voxel_size, std::vector<std::uint32_t>& out);

  // Same over a subset given by indices (returns a subset of `indices`).
  void run(const Eigen::Vector3f* pts, const std::uint32_t* indices, std::size_t n, double voxel_size,
           std::vector<std::uint32_t>& out);

  std::size_t max_voxels() const { return max_voxels_; }
  std::size_t dropped_last() const { return dropped_; }
  std::size_t memory_bytes() const { return table_.capacity() * sizeof(Slot); }

 private:
  struct Slot {
    std::int32_t x, y, z;
    std::uint32_t gen;
  };
  static constexpr std::size_t kMinActiveSlots = 4096;
  enum class Add { kKept, kDuplicate, kFull, kGrow };
  Add add(const Eigen::Vector3f& p, float inv);
  void begin_pass();
  template <typename IndexAt>
  void run_impl(const Eigen::Vector3f* pts, std::size_t n, IndexAt index_at, double voxel_size,
                std::vector<std::uint32_t>& out);
  std::vector<Slot> table_;
  std::uint32_t mask_ = 0;         // active prefix: slots [0, mask_]
  std::uint32_t full_mask_ = 0;    // whole table
  std::uint32_t gen_ = 0;
  std::size_t max_voxels_ = 0;
  std::size_t used_ = 0;
  std::size_t dropped_ = 0;
  bool have_last_ = false;
  std::int32_t last_[3] = {0, 0, 0};
};

}  // namespace galibr::lidar
