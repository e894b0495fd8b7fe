#pragma once
// The LiDAR side of GP-init, per scan: deskew + IESKF odometry -> TRAVEL ground segmentation ->
// above-ground object clusters -> RANSAC ground plane -> pose to ground -> ground window.
// One object, fed scans in time order; no I/O, no threads, no allocation per scan after warm-up.
//
//   gpinit::LidarFrontend front(config);
//   const gpinit::LidarFrameResult& r = front.process(scan);
//   r.odometry.T_world_lidar; r.plane; r.T_lidar_ground; r.window.holding / r.window.reason
//   front.points()   // deskewed cloud (LiDAR frame at r.odometry.stamp_ns)
//   front.labels()   // per point of points(): ground / non-ground / unlabelled
//   front.clusters(), front.cluster_points(), front.point_cluster()  // objects for refinement
//   front.source_index()  // points()[i] came from scan.points[source_index()[i]]
#include "core/gpinit/ground_window.hpp"
#include "core/lidar/ground_plane.hpp"
#include "core/lidar/ieskf_odometry.hpp"
#include "core/lidar/object_clusters.hpp"
#include "core/lidar/travel_ground.hpp"

#include <cstddef>
#include <vector>

namespace galibr::gpinit {

// The LiDAR window's settings: GroundWindowConfig's defaults, with the motion direction over
// >= 0.5 s (a gait cycle at >= 2 Hz; a legged robot's per-scan step is tilted up to ~25 deg off the
// ground by its bob and pitch: 0.40 = sin 24 deg on sim quadruped_forest 1's true poses, 0.016 over a
// 5-scan chord) and the world-frame window (world_frame_planes): the samples agree when their
// sensor-frame attitudes agree (0.5 deg, a rigid mount: cars, wheeled robots; on rolling roads the
// normal turns in the world frame while the car follows it, so a world-frame gate alone would refuse
// them) or when the ground is one plane in the world frame (0.5 deg) and the mean sensor attitude is
// stationary (halves within 1 deg): a trotting robot's body swings 1-3 deg (sim quadruped_forest:
// truth roll / pitch std 1.43 / 1.08 deg over 10 scans) about a fixed mean.
inline GroundWindowConfig lidar_window_config() {
  GroundWindowConfig c;
  c.motion_span_s = 0.5;
  c.world_frame_planes = true;
  c.max_plane_std_deg = 0.5;
  c.max_mean_shift_deg = 1.0;
  return c;
}

struct LidarFrontendConfig {
  lidar::OdometryConfig odometry;
  lidar::TravelConfig travel;
  lidar::ClusterConfig clusters;
  lidar::GroundPlaneConfig plane;
  GroundWindowConfig window = lidar_window_config();
  // Segment in a frame levelled by the last good plane (handles tilted mounts / slopes beyond
  // TRAVEL's th_normal relative to the LiDAR z). The first scan is levelled by a first pass.
  bool level_with_last_plane = true;
  bool clusters_enabled = true;
  // The window's plane one scan late: scan k-1's ground candidates (its TRAVEL ground within the plane's
  // radius, at most plane.max_candidates) are deskewed again with the centred twist of the odometry
  // poses on either side (k-2 and k), then refitted; that plane and pose k-1 go to the window. The
  // filter's constant-velocity twist lags a gait (sim quadruped_forest 1: up to 8 deg/s and 1 m/s off),
  // which tilts the plane with the gait phase (per-scan roll error std 0.59 deg; centred twist 0.31,
  // true twist 0.16). The window then ends one scan before the newest; result.plane stays this scan's.
  bool window_centred_twist = true;
};

struct LidarFrameResult {
  lidar::OdometryResult odometry;
  lidar::TravelStats ground;
  lidar::GroundPlane plane;            // this scan's plane (LiDAR frame)
  lidar::GroundPlane window_plane;     // the plane the window got with this scan (window_centred_twist:
                                       // the previous scan's, refitted; else = plane)
  bool has_ground_pose = false;        // plane valid
  Isometry3 T_lidar_ground = Isometry3::Identity();  // this scan alone: heading from its own motion
  double height = 0, roll = 0, pitch = 0;            // this scan alone (m, rad)
  GroundWindowStatus window;           // the window after this scan
  int clusters = 0;
};

class LidarFrontend {
 public:
  explicit LidarFrontend(const LidarFrontendConfig& config = {});

  const LidarFrameResult& process(const LidarScan& scan);
  void reset();

  const LidarFrameResult& last() const { return result_; }
  const std::vector<Eigen::Vector3f>& points() const { return odometry_.deskewed(); }
  const std::vector<std::uint32_t>& source_index() const { return odometry_.source_index(); }
  const std::vector<lidar::PointLabel>& labels() const { return travel_.labels(); }
  const std::vector<lidar::ObjectCluster>& clusters() const { return clusterer_.clusters(); }
  const std::vector<std::uint32_t>& cluster_points() const { return clusterer_.cluster_points(); }
  const std::vector<std::int32_t>& point_cluster() const { return clusterer_.point_cluster(); }
  const GroundWindow& window() const { return window_; }
  const lidar::IeskfOdometry& odometry() const { return odometry_; }
  const LidarFrontendConfig& config() const { return config_; }
  // Bytes held by every preallocated buffer (the memory bound after construction).
  std::size_t memory_bytes() const;

 private:
  LidarFrontendConfig config_;
  lidar::IeskfOdometry odometry_;
  lidar::TravelGroundSegmenter travel_;
  lidar::ObjectClusterer clusterer_;
  lidar::GroundPlaneEstimator plane_;
  GroundWindow window_;
  LidarFrameResult result_;
  bool have_level_ = false;
  Mat3 R_level_ = Mat3::Identity();
  Isometry3 prev_pose_ = Isometry3::Identity();
  bool have_prev_ = false;
  // window_centred_twist: the previous scan (k-1) waiting for the next pose, and the pose before it.
  void store_late(const LidarScan& scan);
  GroundSample late_sample(const Isometry3& T_next, std::int64_t stamp_next_ns);
  lidar::GroundPlaneEstimator late_plane_;
  std::vector<Eigen::Vector3f> late_raw_, late_pts_;
  std::vector<float> late_tau_;
  std::vector<lidar::PointLabel> late_labels_;
  bool have_late_ = false, have_before_late_ = false;
  Isometry3 late_pose_ = Isometry3::Identity(), before_late_pose_ = Isometry3::Identity();
  std::int64_t late_stamp_ns_ = 0, before_late_stamp_ns_ = 0;
  bool late_degenerate_ = false;
};

}  // namespace galibr::gpinit
