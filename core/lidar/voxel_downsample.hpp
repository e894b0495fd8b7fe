#pragma once
// Voxel-grid downsampling that keeps the first point falling in each voxel (so the kept points are
// real measurements, KISS-ICP style). The hash table is sized once at construction and reused: no
// allocation per call as long as `out` has enough capacity.
// A call probes only an active prefix of the table, sized to twice the voxels seen so far (at least
// kMinActiveSlots), and clears only that prefix: a scan's few thousand voxels then stay in the cache
// instead of being spread over the whole table. When a call fills half of the active prefix, the
// prefix grows 4x and the call restarts; the size is kept for later calls.
// A slot is the voxel's packed key (8 bytes). The eight voxels of an aligned 2x2x2 block hash to one
// 64-byte line, so the consecutive points of a scan, which lie side by side, probe the same lines.
// Voxel coordinates are taken modulo 2^21 per axis: two voxels 2^21 edges apart (e.g. 105 km at
// 5 cm) share a slot, far beyond any sensor's range.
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
  std::size_t memory_bytes() const { return table_.capacity() * sizeof(std::uint64_t); }

 private:
  static constexpr std::size_t kMinActiveSlots = 4096;
  enum class Add { kKept, kDuplicate, kFull, kGrow };
  Add add(const Eigen::Vector3f& p, float inv);
  void begin_pass();
  template <typename IndexAt>
  void run_impl(const Eigen::Vector3f* pts, std::size_t n, IndexAt index_at, double voxel_size,
                std::vector<std::uint32_t>& out);
  std::vector<std::uint64_t> table_;  // packed voxel key | kOccupied, or 0 (free)
  std::uint32_t mask_ = 0;         // active prefix: slots [0, mask_]
  std::uint32_t full_mask_ = 0;    // whole table
  std::size_t max_voxels_ = 0;
  std::size_t used_ = 0;
  std::size_t dropped_ = 0;
  bool have_last_ = false;
  std::int32_t last_[3] = {0, 0, 0};
  float last_lo_[3] = {0, 0, 0};  // last_ as floats (the voxel's lower corner in voxel units)
};

}  // namespace galibr::lidar
