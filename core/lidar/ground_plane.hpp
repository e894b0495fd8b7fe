#pragma once
// The ground plane of one scan: RANSAC over the ground-labelled points near the sensor (the paper's
// RANSAC), then a least-squares (PCA) refit on the inliers. Deterministic (fixed-seed xorshift), no
// allocation after construction. The plane is n.x + d = 0 with n the unit normal pointing to the
// sensor's side, so d > 0 is the sensor's height above the plane.
#include "core/lidar/travel_ground.hpp"
#include "core/types.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace galibr::lidar {

struct GroundPlaneConfig {
  double min_radius = 0.0;          // m, horizontal distance from the sensor (LiDAR xy)
  double max_radius = 12.0;         // m, only ground close to the sensor (terrain curvature)
  int iterations = 100;             // RANSAC hypotheses
  double inlier_threshold = 0.05;   // m
  int min_inliers = 50;
  double min_inlier_ratio = 0.5;    // of the candidate points, else the plane is rejected
  std::size_t max_candidates = 20000;  // uniform stride beyond (bounded cost)
  // RANSAC hypotheses are scored on a uniform subset of this many candidates (the score only ranks
  // hypotheses; the least-squares refit uses every candidate): 100 x 20 000 point tests cost ~2 ms.
  std::size_t score_candidates = 2500;
  std::uint32_t seed = 0x9e3779b9u;
};

struct GroundPlane {
  bool valid = false;
  Vec3 normal = Vec3::UnitZ();  // unit, towards the sensor
  double d = 0;                 // n.x + d = 0; sensor height above the plane
  int candidates = 0;
  int inliers = 0;
  double rms = 0;               // m, inlier residual RMS after the refit
  Eigen::Vector4d abcd() const { return {normal.x(), normal.y(), normal.z(), d}; }
};

// Roll and pitch of the sensor relative to a plane with normal n (sensor frame), with
// R_ground_sensor = Rz(yaw) Ry(pitch) Rx(roll): n = (-sin p, cos p sin r, cos p cos r).
inline double plane_roll(const Vec3& n) { return std::atan2(n.y(), n.z()); }
inline double plane_pitch(const Vec3& n) { return std::atan2(-n.x(), std::hypot(n.y(), n.z())); }

// The points a plane is fitted to: TRAVEL ground within [min_radius, max_radius] of the sensor
// (horizontal distance), every stride-th so that at most `max_count` remain. Calls take(i) for each
// selected index i, in order.
template <typename Take>
void for_each_plane_candidate(const GroundPlaneConfig& config, const Eigen::Vector3f* pts, const PointLabel* labels,
                              std::size_t n, std::size_t max_count, Take take) {
  const float rmin2 = static_cast<float>(config.min_radius * config.min_radius);
  const float rmax2 = static_cast<float>(config.max_radius * config.max_radius);
  const auto selectable = [&](std::size_t i) {
    if (labels[i] != PointLabel::kGround) return false;
    const float r2 = pts[i].head<2>().squaredNorm();
    return r2 >= rmin2 && r2 <= rmax2;
  };
  std::size_t total = 0;
  for (std::size_t i = 0; i < n; ++i) total += selectable(i) ? 1 : 0;
  if (max_count == 0) return;
  const std::size_t stride = std::max<std::size_t>(1, (total + max_count - 1) / max_count);
  std::size_t seen = 0, taken = 0;
  for (std::size_t i = 0; i < n && taken < max_count; ++i) {
    if (!selectable(i) || seen++ % stride != 0) continue;
    take(i);
    ++taken;
  }
}

class GroundPlaneEstimator {
 public:
  explicit GroundPlaneEstimator(const GroundPlaneConfig& config = {});
  // pts/labels: the scan (LiDAR frame) and its TRAVEL labels.
  const GroundPlane& fit(const Eigen::Vector3f* pts, const PointLabel* labels, std::size_t n);
  const GroundPlane& last() const { return plane_; }
  std::size_t memory_bytes() const { return cand_.capacity() * sizeof(Eigen::Vector3f); }

 private:
  std::uint32_t next();
  GroundPlaneConfig config_;
  std::vector<Eigen::Vector3f> cand_;
  GroundPlane plane_;
  std::uint32_t state_ = 1;
};

}  // namespace galibr::lidar
