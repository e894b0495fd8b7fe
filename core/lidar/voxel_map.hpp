#pragma once
// Fixed-capacity voxel map for scan-to-map registration (iVox-like, real-time safe).
//
// World points are bucketed into cubic voxels of edge `voxel_size`. Each voxel keeps at most
// `max_points_per_voxel` points, at least `voxel_size / sqrt(max_points_per_voxel)` apart. Voxels live
// in a pool of `capacity` records allocated once at construction; the hash is open addressing
// (power-of-two slots >= 2 x capacity, linear probing, backward-shift deletion; the eight voxels of
// an aligned 2x2x2 block hash to neighbouring slots). A doubly-linked
// LRU list orders voxels by their last insertion; when the pool is full the least recently updated
// voxel is evicted. No operation allocates after construction.
//
// Memory (bytes) ~= capacity * (12 * max_points_per_voxel + 29) + 16 * 2..4 * capacity (hash slots)
// (see memory_bytes()).
#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace galibr::lidar {

struct VoxelMapConfig {
  double voxel_size = 1.0;        // m, edge of one voxel (the odometry may set it per sensor)
  int max_points_per_voxel = 10;  // cap per voxel (1..64)
  std::size_t capacity = 100000;  // voxels held at most; LRU eviction beyond
};

class VoxelMap {
 public:
  using Point = Eigen::Vector3f;

  explicit VoxelMap(const VoxelMapConfig& config = {});

  // Drops every voxel; optionally changes the voxel edge (keeps the preallocated storage).
  void clear();
  void clear(double voxel_size);

  // Adds one world point (respecting the per-voxel cap and spacing) and marks its voxel as most
  // recently used. Returns true when the point was stored.
  bool insert(const Point& p);

  // Up to k (<= 8) nearest stored points to q with squared distance < max_dist2, searched in the 2x2x2
  // block of voxels nearest to q (all points closer than voxel_size/2 are guaranteed to be seen).
  // Writes them sorted by distance; returns how many were found.
  int nearest(const Point& q, int k, float max_dist2, Point* out, float* out_dist2) const;

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  std::size_t point_count() const;
  double voxel_size() const { return voxel_size_; }
  std::size_t evictions() const { return evictions_; }
  std::size_t memory_bytes() const;

  // LRU order inspection for tests: voxel key of the least / most recently used voxel.
  bool oldest_key(int* x, int* y, int* z) const;
  bool contains_voxel(int x, int y, int z) const;

 private:
  struct Key {
    std::int32_t x = 0, y = 0, z = 0;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  static constexpr std::uint32_t kNone = 0xffffffffu;

  Key key_of(const Point& p) const;
  std::uint32_t hash(const Key& k) const;
  std::uint32_t find(const Key& k) const;  // voxel index or kNone
  std::uint32_t find_from(const Key& k, std::uint32_t slot) const;  // the same, probing from hash slot `slot`
  void erase_slot(std::uint32_t slot);
  void unlink(std::uint32_t v);
  void push_front(std::uint32_t v);
  std::uint32_t allocate(const Key& k);

  double voxel_size_ = 1.0;
  float inv_voxel_ = 1.0f;
  float min_spacing2_ = 0.0f;
  int max_points_ = 10;
  std::size_t capacity_ = 0;
  std::size_t size_ = 0;
  std::size_t evictions_ = 0;

  std::vector<Key> keys_;
  std::vector<std::uint8_t> counts_;
  std::vector<Point> points_;  // capacity * max_points
  std::vector<std::uint32_t> prev_, next_;
  // A hash slot holds the voxel's key next to its index, so a probe touches one cache line.
  struct Slot {
    Key key;
    std::uint32_t voxel = kNone;
  };
  std::vector<std::uint32_t> slot_of_;  // voxel -> hash slot
  std::vector<Slot> slots_;             // hash slot -> voxel (kNone: empty)
  std::uint32_t mask_ = 0;
  std::uint32_t head_ = kNone, tail_ = kNone;  // head = most recent
  std::uint32_t free_head_ = kNone;            // free list threaded through next_
};

}  // namespace galibr::lidar
