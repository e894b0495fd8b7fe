#pragma once
// Above-ground object clustering: connected components of occupied voxels (26-neighbourhood) over the
// non-ground points, with union-find; clusters within [min_points, max_points] are kept with their
// point indices and axis-aligned bounding box (LiDAR frame). Sensor-agnostic (no ring/column needed),
// allocation-free after construction. Used by refinement (F) to pick object (occlusion) edges.
#include "core/lidar/travel_ground.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace galibr::lidar {

struct ClusterConfig {
  double voxel_size = 0.3;        // m, connectivity voxel (points in touching voxels join)
  double max_range = 40.0;        // m, farther non-ground points are not clustered
  int min_points = 10;
  int max_points = 30000;
  std::size_t max_voxels = 65536;   // occupied voxels per scan (extra points are skipped)
  std::size_t max_clusters = 1024;  // kept clusters (largest first beyond)
  std::size_t max_input_points = 262144;
};

struct ObjectCluster {
  std::uint32_t first = 0;  // into ObjectClusterer::cluster_points()
  std::uint32_t count = 0;
  Eigen::Vector3f min = Eigen::Vector3f::Zero(), max = Eigen::Vector3f::Zero();
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
};

class ObjectClusterer {
 public:
  explicit ObjectClusterer(const ClusterConfig& config = {});

  // Clusters the points labelled kNonGround among pts[0..n).
  void run(const Eigen::Vector3f* pts, const PointLabel* labels, std::size_t n);

  const std::vector<ObjectCluster>& clusters() const { return clusters_; }
  // Point indices (into pts) grouped by cluster: clusters()[k] covers [first, first + count).
  const std::vector<std::uint32_t>& cluster_points() const { return cluster_points_; }
  // Per input point: cluster index or -1.
  const std::vector<std::int32_t>& point_cluster() const { return point_cluster_; }
  std::size_t memory_bytes() const;

 private:
  struct Slot {
    std::int32_t x, y, z;
    std::uint32_t gen;
    std::uint32_t voxel;
  };
  std::uint32_t hash(std::int32_t x, std::int32_t y, std::int32_t z) const;
  std::uint32_t find_root(std::uint32_t v);
  void join(std::uint32_t a, std::uint32_t b);
  void union_neighbours();

  ClusterConfig config_;
  std::vector<Slot> table_;
  // The hash probes an active prefix of table_ sized to twice the voxels seen so far (at least 4096
  // slots), so that one scan's voxels stay in the cache; it grows 4x (and the pass restarts) when half
  // full, up to the whole table.
  std::uint32_t mask_ = 0, full_mask_ = 0, gen_ = 0;
  bool occupy(const Eigen::Vector3f* pts, const PointLabel* labels, std::size_t n);
  std::vector<Eigen::Vector3i> voxel_key_;
  // (packed key, voxel) sorted by key, for the neighbour sweep.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted_;
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> voxel_count_;   // points per root
  std::vector<std::int32_t> root_cluster_;  // root -> cluster or -1
  std::vector<std::int32_t> point_voxel_;
  std::vector<std::int32_t> point_cluster_;
  std::vector<std::uint32_t> cluster_points_;
  std::vector<std::uint32_t> order_;
  std::vector<ObjectCluster> clusters_;
};

}  // namespace galibr::lidar
