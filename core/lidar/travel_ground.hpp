#pragma once
// Traversable-ground segmentation after TRAVEL (Oh et al., RA-L 2022), re-implemented from the
// algorithm description (reference/travel.md), allocation-free after construction.
//
//  1. Tri-grid field: the xy square [-max_range, max_range]^2 (in a "levelled" frame whose z is the
//     expected ground normal; identity = the LiDAR's z) cut into cells of `resolution`, each split by
//     its diagonals into 4 triangles (nodes). Points are bucketed by node with a counting sort.
//  2. Node terrain model: lowest-point representative (mean z of the num_lpr lowest points), seeds
//     within th_seeds above it, then num_iter PCA plane fits re-selecting the points within th_dist of
//     the plane; a node is GROUND when its normal's z >= th_normal.
//  3. Traversable graph search: BFS from the heaviest planar node near the sensor over triangles
//     sharing an edge or a vertex, accepting a neighbour when the local convexity/concavity test holds
//     (normals agree to 1 - sin(D th_lcc_normal), each centroid within D sin(th_lcc_planar) of the other
//     plane, D = centroid distance); a rejected node may be re-tested from up to check_life parents.
//     Planar nodes never tested are accepted as further components only when their centroid lies
//     within reseed_max_height of the seed plane (rejects roofs, tables).
//  4. Point labels: in an accepted node, -th_outlier <= height < th_dist is ground, below is an outlier
//     (unlabelled), above is non-ground; every other point in the field is non-ground; points outside the
//     field (radius) are unlabelled.
#include "core/types.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace galibr::lidar {

enum class PointLabel : std::uint8_t { kUnlabelled = 0, kGround = 1, kNonGround = 2 };

struct TravelConfig {
  double min_range = 0.5;     // m, xy radius below which points are ignored
  double max_range = 30.0;    // m, xy radius of the field
  double resolution = 2.0;    // m, cell edge
  int num_iter = 3;           // plane fits per node
  int num_lpr = 5;            // lowest points averaged for the LPR
  int num_min_pts = 10;       // fewer points: node unknown (its points are non-ground)
  double th_seeds = 0.5;      // m above the LPR for initial seeds
  double th_dist = 0.125;     // m, ground band above a node plane
  double th_outlier = 0.3;    // m below a node plane: outlier (multipath / noise)
  double th_normal = 0.94;    // min normal z (cosine) of a ground node (~20 deg)
  double th_lcc_normal = 0.03;  // rad per metre of centroid distance (inside a sine)
  double th_lcc_planar = 0.1;   // rad
  double seed_radius = 8.0;     // m, seed node searched within this xy radius of the sensor
  double reseed_max_height = 0.3;  // m, unreached planar nodes kept when this close to the seed plane
  int check_life = 3;              // times a node may be re-tested from other accepted neighbours
  std::size_t max_points = 262144;
};

struct TravelStats {
  int nodes_with_data = 0;
  int planar_nodes = 0;
  int ground_nodes = 0;
  int ground_points = 0;
  int nonground_points = 0;
  bool has_seed = false;
  Vec3 seed_normal = Vec3::UnitZ();  // levelled frame
};

class TravelGroundSegmenter {
 public:
  explicit TravelGroundSegmenter(const TravelConfig& config = {});

  // Labels pts[0..n) (LiDAR frame). R_level_lidar rotates them into the levelled frame (identity when
  // unknown). labels() has n entries afterwards (valid until the next call).
  const TravelStats& segment(const Eigen::Vector3f* pts, std::size_t n, const Mat3& R_level_lidar = Mat3::Identity());

  const std::vector<PointLabel>& labels() const { return labels_; }
  const TravelStats& stats() const { return stats_; }
  const TravelConfig& config() const { return config_; }
  std::size_t memory_bytes() const;

 private:
  enum NodeType : std::uint8_t { kUnknown = 1, kNonGroundNode = 2, kGroundNode = 3 };
  struct Node {
    std::uint32_t begin = 0, count = 0;
    NodeType type = kUnknown;
    bool visited = false;
    bool accepted = false;
    std::int16_t check_life = 3;
    Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    float d = 0;
    float weight = 0;
  };
  struct Offset {
    int dr, dc, tri;
  };

  void fit_node(Node& node);
  bool lcc(const Node& s, const Node& t) const;
  int node_index(int r, int c, int tri) const { return (r * cols_ + c) * 4 + tri; }

  TravelConfig config_;
  int rows_ = 0, cols_ = 0;
  std::vector<Node> nodes_;
  std::vector<Eigen::Vector3f> level_;    // levelled points
  std::vector<std::int32_t> node_of_;     // per point, -1 outside
  std::vector<std::uint32_t> bucket_;     // point indices sorted by node
  std::vector<std::uint32_t> fill_;       // counting-sort cursor per node
  std::vector<std::uint32_t> scratch_;    // per-node working set
  std::vector<std::int32_t> queue_;       // BFS ring
  std::vector<PointLabel> labels_;
  std::vector<Offset> neighbours_[4];     // geometric neighbour offsets per triangle type
  TravelStats stats_;
};

}  // namespace galibr::lidar
