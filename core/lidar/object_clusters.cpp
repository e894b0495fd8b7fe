#include "core/lidar/object_clusters.hpp"
#include "core/lidar/floor_int.hpp"

#include <algorithm>
#include <cmath>

namespace galibr::lidar {

ObjectClusterer::ObjectClusterer(const ClusterConfig& config) : config_(config) {
  std::size_t slots = 1;
  while (slots < 2 * config_.max_voxels) slots <<= 1;
  table_.assign(slots, Slot{0, 0, 0, 0, 0});
  full_mask_ = static_cast<std::uint32_t>(slots - 1);
  mask_ = static_cast<std::uint32_t>(std::min<std::size_t>(slots, 4096) - 1);
  voxel_key_.reserve(config_.max_voxels);
  sorted_.reserve(config_.max_voxels);
  parent_.reserve(config_.max_voxels);
  voxel_count_.reserve(config_.max_voxels);
  root_cluster_.reserve(config_.max_voxels);
  order_.reserve(config_.max_voxels);
  point_voxel_.reserve(config_.max_input_points);
  point_cluster_.reserve(config_.max_input_points);
  cluster_points_.reserve(config_.max_input_points);
  clusters_.reserve(config_.max_clusters);
}

std::size_t ObjectClusterer::memory_bytes() const {
  return table_.capacity() * sizeof(Slot) + voxel_key_.capacity() * sizeof(Eigen::Vector3i) +
         sorted_.capacity() * sizeof(sorted_[0]) +
         (parent_.capacity() + voxel_count_.capacity() + order_.capacity()) * sizeof(std::uint32_t) +
         root_cluster_.capacity() * sizeof(std::int32_t) +
         (point_voxel_.capacity() + point_cluster_.capacity()) * sizeof(std::int32_t) +
         cluster_points_.capacity() * sizeof(std::uint32_t) + clusters_.capacity() * sizeof(ObjectCluster);
}

std::uint32_t ObjectClusterer::hash(std::int32_t x, std::int32_t y, std::int32_t z) const {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u ^ static_cast<std::uint32_t>(y) * 19349669u ^
                    static_cast<std::uint32_t>(z) * 83492791u;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  return h & mask_;
}

std::uint32_t ObjectClusterer::find_root(std::uint32_t v) {
  while (parent_[v] != v) {
    parent_[v] = parent_[parent_[v]];
    v = parent_[v];
  }
  return v;
}

void ObjectClusterer::join(std::uint32_t a, std::uint32_t b) {
  a = find_root(a);
  b = find_root(b);
  if (a != b) parent_[std::max(a, b)] = std::min(a, b);  // a component's root is its smallest voxel
}

// Joins every pair of occupied voxels that touch (26-neighbourhood). Voxels are sorted by a key
// packed so that key(x + dx, y + dy, z + dz) = key(x, y, z) + a constant per offset; walking the
// voxels in key order, the "forward" neighbours (13 of 26; the rest are the same pairs seen from the
// other side) of each row (x + dx, y + dy) then lie at keys that only grow, and one cursor per row
// finds them by a linear sweep: five cursors over the sorted list instead of 13 hash probes per voxel.
void ObjectClusterer::union_neighbours() {
  constexpr int kBits = 21;
  constexpr std::int64_t kBias = std::int64_t{1} << (kBits - 1);
  const auto pack = [&](const Eigen::Vector3i& k) {
    return (static_cast<std::uint64_t>(k.x() + kBias) << (2 * kBits)) |
           (static_cast<std::uint64_t>(k.y() + kBias) << kBits) | static_cast<std::uint64_t>(k.z() + kBias);
  };
  const std::size_t nv = voxel_key_.size();
  sorted_.clear();
  for (std::size_t v = 0; v < nv; ++v) sorted_.emplace_back(pack(voxel_key_[v]), static_cast<std::uint32_t>(v));
  std::sort(sorted_.begin(), sorted_.end());
  // Rows ahead of (x, y): (x+1, y-1), (x+1, y), (x+1, y+1), (x, y+1), each with dz = -1..1; and the
  // same row, dz = +1 (the next voxel in key order, when it is the next z).
  const auto delta = [&](std::int64_t dx, std::int64_t dy, std::int64_t dz) {
    return static_cast<std::uint64_t>((dx << (2 * kBits)) + (dy << kBits) + dz);
  };
  const std::uint64_t rows[4] = {delta(1, -1, -1), delta(1, 0, -1), delta(1, 1, -1), delta(0, 1, -1)};
  std::size_t cursor[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < nv; ++i) {
    const std::uint64_t k = sorted_[i].first;
    const std::uint32_t v = sorted_[i].second;
    if (i + 1 < nv && sorted_[i + 1].first == k + 1) join(v, sorted_[i + 1].second);
    for (int r = 0; r < 4; ++r) {
      const std::uint64_t lo = k + rows[r], hi = lo + 2;
      std::size_t& c = cursor[r];
      while (c < nv && sorted_[c].first < lo) ++c;
      for (std::size_t j = c; j < nv && sorted_[j].first <= hi; ++j) join(v, sorted_[j].second);
    }
  }
}

bool ObjectClusterer::occupy(const Eigen::Vector3f* pts, const PointLabel* labels, std::size_t n) {
  // 1. Occupied voxels. Returns false when the active hash prefix must grow (the pass is then redone).
  if (++gen_ == 0) {
    std::fill(table_.begin(), table_.end(), Slot{0, 0, 0, 0, 0});
    gen_ = 1;
  }
  voxel_key_.clear();
  parent_.clear();
  point_voxel_.assign(n, -1);
  const float inv = static_cast<float>(1.0 / config_.voxel_size);
  const float rmax2 = static_cast<float>(config_.max_range * config_.max_range);
  std::int32_t lx = 0, ly = 0, lz = 0, lv = -1;  // previous point's voxel (consecutive points share one)
  for (std::size_t i = 0; i < n; ++i) {
    if (labels[i] != PointLabel::kNonGround) continue;
    const Eigen::Vector3f& p = pts[i];
    if (p.squaredNorm() > rmax2) continue;
    const std::int32_t x = floor_to_int(p.x() * inv);
    const std::int32_t y = floor_to_int(p.y() * inv);
    const std::int32_t z = floor_to_int(p.z() * inv);
    if (lv >= 0 && x == lx && y == ly && z == lz) {
      point_voxel_[i] = lv;
      continue;
    }
    std::uint32_t s = hash(x, y, z);
    std::int32_t v = -1;
    while (table_[s].gen == gen_) {
      if (table_[s].x == x && table_[s].y == y && table_[s].z == z) {
        v = static_cast<std::int32_t>(table_[s].voxel);
        break;
      }
      s = (s + 1) & mask_;
    }
    if (v < 0) {
      if (voxel_key_.size() >= config_.max_voxels) continue;
      if (mask_ < full_mask_ && 2 * (voxel_key_.size() + 1) > static_cast<std::size_t>(mask_) + 1) {
        mask_ = std::min(full_mask_, (mask_ << 2) | 3u);
        return false;
      }
      v = static_cast<std::int32_t>(voxel_key_.size());
      table_[s] = Slot{x, y, z, gen_, static_cast<std::uint32_t>(v)};
      voxel_key_.emplace_back(x, y, z);
      parent_.push_back(static_cast<std::uint32_t>(v));
    }
    point_voxel_[i] = v;
    lx = x;
    ly = y;
    lz = z;
    lv = v;
  }
  return true;
}

void ObjectClusterer::run(const Eigen::Vector3f* pts, const PointLabel* labels, std::size_t n) {
  n = std::min(n, config_.max_input_points);
  while (!occupy(pts, labels, n)) {
  }
  point_cluster_.assign(n, -1);
  cluster_points_.clear();
  clusters_.clear();
  // 2. Touching voxels join.
  const std::size_t nv = voxel_key_.size();
  union_neighbours();
  // 3. Component sizes, kept components (largest first when over max_clusters).
  voxel_count_.assign(nv, 0u);
  for (std::size_t i = 0; i < n; ++i)
    if (point_voxel_[i] >= 0) ++voxel_count_[find_root(static_cast<std::uint32_t>(point_voxel_[i]))];
  order_.clear();
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint32_t c = voxel_count_[v];
    if (parent_[v] == v && c >= static_cast<std::uint32_t>(config_.min_points) &&
        c <= static_cast<std::uint32_t>(config_.max_points))
      order_.push_back(static_cast<std::uint32_t>(v));
  }
  if (order_.size() > config_.max_clusters) {
    std::nth_element(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(config_.max_clusters), order_.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return voxel_count_[a] > voxel_count_[b]; });
    order_.resize(config_.max_clusters);
  }
  root_cluster_.assign(nv, -1);
  std::uint32_t offset = 0;
  for (std::size_t c = 0; c < order_.size(); ++c) {
    root_cluster_[order_[c]] = static_cast<std::int32_t>(c);
    ObjectCluster cl;
    cl.first = offset;
    cl.count = 0;
    cl.min = Eigen::Vector3f::Constant(1e30f);
    cl.max = Eigen::Vector3f::Constant(-1e30f);
    offset += voxel_count_[order_[c]];
    clusters_.push_back(cl);
  }
  cluster_points_.resize(offset);
  for (std::size_t i = 0; i < n; ++i) {
    if (point_voxel_[i] < 0) continue;
    const std::int32_t c = root_cluster_[find_root(static_cast<std::uint32_t>(point_voxel_[i]))];
    if (c < 0) continue;
    ObjectCluster& cl = clusters_[static_cast<std::size_t>(c)];
    cluster_points_[cl.first + cl.count++] = static_cast<std::uint32_t>(i);
    cl.min = cl.min.cwiseMin(pts[i]);
    cl.max = cl.max.cwiseMax(pts[i]);
    cl.centroid += pts[i];
    point_cluster_[i] = c;
  }
  for (auto& cl : clusters_)
    if (cl.count) cl.centroid /= static_cast<float>(cl.count);
}

}  // namespace galibr::lidar
