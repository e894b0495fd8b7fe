#include "core/lidar/voxel_map.hpp"
#include "core/lidar/floor_int.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace galibr::lidar {

VoxelMap::VoxelMap(const VoxelMapConfig& config) {
  if (config.capacity == 0 || config.capacity > (1u << 30))
    throw std::invalid_argument("VoxelMap: capacity must be in 1..2^30");
  if (config.max_points_per_voxel < 1 || config.max_points_per_voxel > 64)
    throw std::invalid_argument("VoxelMap: max_points_per_voxel must be in 1..64");
  if (!(config.voxel_size > 0)) throw std::invalid_argument("VoxelMap: voxel_size must be > 0");
  capacity_ = config.capacity;
  max_points_ = config.max_points_per_voxel;
  std::size_t slots = 1;
  while (slots < 2 * capacity_) slots <<= 1;
  mask_ = static_cast<std::uint32_t>(slots - 1);
  keys_.resize(capacity_);
  counts_.resize(capacity_);
  points_.resize(capacity_ * static_cast<std::size_t>(max_points_));
  prev_.resize(capacity_);
  next_.resize(capacity_);
  slot_of_.resize(capacity_);
  slots_.resize(slots);
  clear(config.voxel_size);
}

void VoxelMap::clear() { clear(voxel_size_); }

void VoxelMap::clear(double voxel_size) {
  if (!(voxel_size > 0)) throw std::invalid_argument("VoxelMap: voxel_size must be > 0");
  voxel_size_ = voxel_size;
  inv_voxel_ = static_cast<float>(1.0 / voxel_size);
  const double spacing = voxel_size / std::sqrt(static_cast<double>(max_points_));
  min_spacing2_ = static_cast<float>(spacing * spacing);
  std::fill(slots_.begin(), slots_.end(), Slot{});
  std::fill(counts_.begin(), counts_.end(), 0);
  size_ = 0;
  evictions_ = 0;
  head_ = tail_ = kNone;
  // Free list 0 -> 1 -> ... -> capacity-1.
  for (std::size_t i = 0; i < capacity_; ++i)
    next_[i] = (i + 1 < capacity_) ? static_cast<std::uint32_t>(i + 1) : kNone;
  free_head_ = 0;
}

VoxelMap::Key VoxelMap::key_of(const Point& p) const {
  return {floor_to_int(p.x() * inv_voxel_),
          floor_to_int(p.y() * inv_voxel_),
          floor_to_int(p.z() * inv_voxel_)};
}

std::uint32_t VoxelMap::hash(const Key& k) const {
  // The eight voxels of an aligned 2x2x2 block share a hash and take consecutive slots (two cache
  // lines): nearest() probes a query's 2x2x2 neighbourhood, and the next query is close by.
  const auto ux = static_cast<std::uint32_t>(k.x), uy = static_cast<std::uint32_t>(k.y),
             uz = static_cast<std::uint32_t>(k.z);
  std::uint32_t x = (ux >> 1) * 73856093u ^ (uy >> 1) * 19349669u ^ (uz >> 1) * 83492791u;
  // Final avalanche so that the low bits used by the mask are well mixed.
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  return ((x << 3) | (ux & 1u) | ((uy & 1u) << 1) | ((uz & 1u) << 2)) & mask_;
}

std::uint32_t VoxelMap::find(const Key& k) const { return find_from(k, hash(k)); }

std::uint32_t VoxelMap::find_from(const Key& k, std::uint32_t s) const {
  while (true) {
    const Slot& slot = slots_[s];
    if (slot.voxel == kNone) return kNone;
    if (slot.key == k) return slot.voxel;
    s = (s + 1) & mask_;
  }
}

void VoxelMap::erase_slot(std::uint32_t slot) {
  // Backward-shift deletion keeps probe chains intact without tombstones.
  std::uint32_t hole = slot;
  std::uint32_t s = (slot + 1) & mask_;
  slots_[hole] = Slot{};
  while (slots_[s].voxel != kNone) {
    const std::uint32_t v = slots_[s].voxel;
    const std::uint32_t home = hash(slots_[s].key);
    // Move v into the hole if its home position is not cyclically in (hole, s].
    const bool in_range = (hole <= s) ? (home > hole && home <= s) : (home > hole || home <= s);
    if (!in_range) {
      slots_[hole] = slots_[s];
      slot_of_[v] = hole;
      slots_[s] = Slot{};
      hole = s;
    }
    s = (s + 1) & mask_;
  }
}

void VoxelMap::unlink(std::uint32_t v) {
  const std::uint32_t p = prev_[v], n = next_[v];
  if (p != kNone) next_[p] = n; else head_ = n;
  if (n != kNone) prev_[n] = p; else tail_ = p;
}

void VoxelMap::push_front(std::uint32_t v) {
  prev_[v] = kNone;
  next_[v] = head_;
  if (head_ != kNone) prev_[head_] = v;
  head_ = v;
  if (tail_ == kNone) tail_ = v;
}

std::uint32_t VoxelMap::allocate(const Key& k) {
  if (free_head_ == kNone) {
    // Evict the least recently used voxel.
    const std::uint32_t victim = tail_;
    unlink(victim);
    erase_slot(slot_of_[victim]);
    counts_[victim] = 0;
    --size_;
    ++evictions_;
    next_[victim] = free_head_;
    free_head_ = victim;
  }
  const std::uint32_t v = free_head_;
  free_head_ = next_[v];
  keys_[v] = k;
  counts_[v] = 0;
  std::uint32_t s = hash(k);
  while (slots_[s].voxel != kNone) s = (s + 1) & mask_;
  slots_[s] = Slot{k, v};
  slot_of_[v] = s;
  push_front(v);
  ++size_;
  return v;
}

bool VoxelMap::insert(const Point& p) {
  if (!p.allFinite()) return false;
  const Key k = key_of(p);
  std::uint32_t v = find(k);
  if (v == kNone) {
    v = allocate(k);
  } else if (head_ != v) {
    unlink(v);
    push_front(v);
  }
  const int n = counts_[v];
  if (n >= max_points_) return false;
  Point* pts = &points_[static_cast<std::size_t>(v) * static_cast<std::size_t>(max_points_)];
  for (int i = 0; i < n; ++i)
    if ((pts[i] - p).squaredNorm() < min_spacing2_) return false;
  pts[n] = p;
  counts_[v] = static_cast<std::uint8_t>(n + 1);
  return true;
}

int VoxelMap::nearest(const Point& q, int k, float max_dist2, Point* out, float* out_dist2) const {
  k = std::clamp(k, 1, 8);
  int found = 0;
  const float fx = q.x() * inv_voxel_, fy = q.y() * inv_voxel_, fz = q.z() * inv_voxel_;
  const std::int32_t kx = floor_to_int(fx);
  const std::int32_t ky = floor_to_int(fy);
  const std::int32_t kz = floor_to_int(fz);
  const std::int32_t dx = (fx - static_cast<float>(kx)) < 0.5f ? -1 : 1;
  const std::int32_t dy = (fy - static_cast<float>(ky)) < 0.5f ? -1 : 1;
  const std::int32_t dz = (fz - static_cast<float>(kz)) < 0.5f ? -1 : 1;
  // The 2x2x2 voxels nearest the query. The table and the point pool are far larger than the cache,
  // so each probe and each voxel's points is a memory access of its own: issue all eight hash slots'
  // loads first, then all found voxels' points, and only then walk them (same order, same result).
  Key keys[8];
  std::uint32_t slot[8], voxel[8];
  for (int i = 0; i < 8; ++i) {
    keys[i] = Key{kx + ((i & 1) ? dx : 0), ky + ((i & 2) ? dy : 0), kz + ((i & 4) ? dz : 0)};
    slot[i] = hash(keys[i]);
    __builtin_prefetch(&slots_[slot[i]]);
  }
  const std::size_t stride = static_cast<std::size_t>(max_points_);
  for (int i = 0; i < 8; ++i) {
    voxel[i] = find_from(keys[i], slot[i]);
    if (voxel[i] != kNone) __builtin_prefetch(&points_[static_cast<std::size_t>(voxel[i]) * stride]);
  }
  // Squared distances of every candidate first (a tight loop over each voxel's contiguous points),
  // then the k smallest by insertion over (distance, candidate) pairs in candidate order: the same
  // result, ties included, as inserting the points themselves, without moving them.
  float cd2[8 * 64];
  const Point* cp[8 * 64];
  int n = 0;
  for (int i = 0; i < 8; ++i) {
    const std::uint32_t v = voxel[i];
    if (v == kNone) continue;
    const Point* pts = &points_[static_cast<std::size_t>(v) * stride];
    const int c = counts_[v];
    for (int j = 0; j < c; ++j) {
      cd2[n + j] = (pts[j] - q).squaredNorm();
      cp[n + j] = pts + j;
    }
    n += c;
  }
  int best[8];
  for (int c = 0; c < n; ++c) {
    const float d2 = cd2[c];
    if (d2 >= max_dist2) continue;
    if (found == k && d2 >= out_dist2[k - 1]) continue;
    int pos = (found < k) ? found++ : k - 1;
    while (pos > 0 && out_dist2[pos - 1] > d2) {
      out_dist2[pos] = out_dist2[pos - 1];
      best[pos] = best[pos - 1];
      --pos;
    }
    out_dist2[pos] = d2;
    best[pos] = c;
  }
  for (int j = 0; j < found; ++j) out[j] = *cp[best[j]];
  return found;
}

std::size_t VoxelMap::point_count() const {
  std::size_t n = 0;
  for (std::uint32_t v = head_; v != kNone; v = next_[v]) n += counts_[v];
  return n;
}

std::size_t VoxelMap::memory_bytes() const {
  return keys_.capacity() * sizeof(Key) + counts_.capacity() + points_.capacity() * sizeof(Point) +
         (prev_.capacity() + next_.capacity() + slot_of_.capacity()) * sizeof(std::uint32_t) +
         slots_.capacity() * sizeof(Slot);
}

bool VoxelMap::oldest_key(int* x, int* y, int* z) const {
  if (tail_ == kNone) return false;
  *x = keys_[tail_].x;
  *y = keys_[tail_].y;
  *z = keys_[tail_].z;
  return true;
}

bool VoxelMap::contains_voxel(int x, int y, int z) const { return find(Key{x, y, z}) != kNone; }

}  // namespace galibr::lidar
