#pragma once
// LiDAR-only odometry: iterated error-state Kalman filter (IESKF) with a constant-velocity model,
// per-point deskew from the motion model, point-to-plane residuals against a fixed-capacity voxel map,
// and degeneracy detection (the weak directions of the update's information are reported per scan;
// optionally the update leaves them to the prediction).
//
// State (world = LiDAR frame of the first scan): R (world<-lidar), p (lidar origin in world),
// v (linear velocity, world), w (angular velocity, lidar frame). Error state [dtheta, dp, dv, dw]
// (12), right perturbation on R. The state refers to the scan's reference time: the middle of the
// sweep (stamp_ns + (min time_s + max time_s) / 2); deskewed points are expressed there.
//
// Per scan: range filter -> voxel downsample (source) -> CV propagation -> iterated update
// (deskew source points with the current twist, nearest 5 map points, PCA plane, robust
// point-to-plane residuals, Gauss-Newton steps on the MAP cost with the points held; after a
// converged step re-deskew and re-associate, re-searching only the points that moved)
// -> degeneracy analysis of the 6x6 pose information -> deskew the full cloud -> map insertion.
// No allocation per scan after construction (buffers sized by OdometryConfig).
#include "core/lidar/voxel_downsample.hpp"
#include "core/lidar/voxel_map.hpp"
#include "core/types.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace galibr::lidar {

struct OdometryConfig {
  // Geometry scale. voxel_size is the map voxel edge; 0 = automatic from the first scan:
  // clamp(median range / 10, auto_voxel_min, auto_voxel_max) (about 1 m for a car LiDAR on a road,
  // 0.3-0.5 m for a legged robot close to the ground).
  double voxel_size = 0.0;
  double auto_voxel_min = 0.25;  // m
  double auto_voxel_max = 1.0;   // m
  double source_voxel_factor = 1.5;  // registered points: one per (factor * voxel_size) voxel
  double map_voxel_factor = 0.5;     // points inserted in the map: one per (factor * voxel_size)
  double min_range = 1.0;            // m, drops the robot body / blind zone
  double max_range = 120.0;          // m
  // Memory bounds (all preallocated at construction).
  std::size_t max_scan_points = 262144;  // points per scan kept (extra points are ignored)
  std::size_t max_source_points = 8000;  // registered points per scan (uniform stride beyond)
  int max_points_per_voxel = 10;         // map voxel cap
  std::size_t map_capacity = 100000;     // map voxels (LRU eviction beyond)
  // Association and residuals.
  // k nearest map points for a plane, every one within the plane error gate of it. With 5 and 0.1 m, a
  // support on rough ground (sim quadruped_rough: the terrain is 6-7 cm RMS off its best plane within
  // 2 m) spans ~0.3 m and passes with a bump in it; its plane is the bump's tangent, which moves with
  // the sensor. The per-scan pose then oscillates at the gait period with a growing amplitude (step
  // error RMS 8-17 cm and 1.5-2.4 deg on 6-7 cm steps, with or without deskew). 8 neighbours within
  // 0.05 m remove it there (voxel 0.28 m). A fixed 0.05 m is too tight for the larger supports of a
  // car-scale map (voxel 0.5-0.7 m, supports ~1-1.5 m): car_rural scans lose supports until they are
  // flagged degenerate, and on KITTI the fewer, more one-sided residuals let the within-scan
  // deskew-twist feedback grow into a period-2 oscillation while the car stands (y +-7 cm). So the
  // gate scales with the support size: plane_max_error_per_voxel x voxel (a flatness ratio; 0.18 x
  // 0.28 m = 0.05 m on quadruped_rough). README "LiDAR GP-init", sessions 8-9.
  int plane_neighbours = 8;
  double plane_max_error_per_voxel = 0.18;  // x voxel_size; 0 = the absolute plane_max_error
  double plane_max_error = 0.1;             // m, used when plane_max_error_per_voxel is 0
  // A plane's neighbours must span at least this fraction of the sensor's scan-line spacing in
  // elevation (seen from the sensor). Points of one scan line lie in its cone: on a crease (wall
  // corner, wall base) or a curved surface (trunk, rock, rough ground at grazing incidence) their PCA
  // plane is the cone's tangent plane, not the surface, and it moves with the sensor: a bias, which
  // made low-mounted wide-FoV sensors drift in pitch (README "LiDAR GP-init"). 0 = off. On by
  // default since the degeneracy test judges rotation by its standard deviation: before, dropping
  // the far single-line ground made the relative test flag roll/pitch on car scenes.
  double plane_min_line_span = 0.5;
  // Scan-line spacing in elevation (deg); 0 = measured on the first scan (median gap > 0.05 deg
  // between the sorted elevations of its points beyond 5 m; no test when fewer than 3 lines).
  double line_spacing_deg = 0.0;
  double neighbour_max_dist = 0.0;   // m, gate on the k-th neighbour; 0 = 2 * voxel_size
  double robust_scale = 0.1;         // m, Cauchy kernel scale on point-to-plane residuals (its floor)
  // Scale estimated with the pose (M-estimation with a concurrent scale): at each association the
  // kernel scale becomes max(robust_scale, 2.385 x 1.4826 x median |r|) (Cauchy's 95 %-efficiency
  // constant times the MAD estimate of sigma). With a fixed scale, a prediction off by a gait's
  // sweep-to-sweep change (2-5 cm, 1-2 deg) puts most inlier residuals in the kernel's tail: each
  // Gauss-Newton step then moves only 10-30 % of the way and max_iterations ran out on almost every
  // quadruped scan (README "LiDAR GP-init"). false: the fixed robust_scale.
  bool adaptive_robust_scale = true;
  // A re-association (after a converged step) searches the neighbours of a point again only when it
  // moved more than this fraction of voxel_size since its last search; otherwise its plane is kept.
  double reassociate_shift = 0.05;
  // Filter.
  double measurement_sigma = 0.05;   // m, point-to-plane residual noise
  double accel_psd = 4.0;            // (m/s^2)^2/Hz, white linear acceleration
  double angular_accel_psd = 4.0;    // (rad/s^2)^2/Hz, white angular acceleration
  double init_velocity_sigma = 3.0;  // m/s, first scan (motion unknown)
  double init_rate_sigma = 1.0;      // rad/s
  double nominal_scan_period = 0.1;  // s, used when stamps do not advance
  // Deskew the sweep with the filter's twist (constant velocity over the sweep). false: points are
  // taken as measured at the reference time (the sweep middle).
  bool deskew = true;
  // Within-sweep motion. The constant twist bends a sweep whose motion changes within it (a trotting
  // robot: the gait's roll/pitch rate changes by 20-30 deg/s between sweeps, and the filter's rate,
  // fixed by the attitudes of the scans before, lags the sweep's own); the bent cloud tilts that scan's
  // pose (sim quadrupeds: a gait-phase attitude error of 0.05-0.37 deg RMS). true: each scan also
  // estimates, with its pose, corrections of its own deskew: the velocity dv (LiDAR frame) and rate dw,
  // and a constant angular acceleration a over the sweep (deskew Exp((w + dw) tau + a tau^2 / 2) p +
  // (v + dv) tau). They have zero-mean priors with the sigmas below (physical scales: a gait's
  // angular acceleration is 4-8 rad/s^2 RMS), are observed by the scan's own bending against the
  // map, and are not carried to the next scan (the gait phase moves on; the filter's v and w are
  // left to the motion model as before). README "LiDAR GP-init".
  bool deskew_within_sweep = false;
  double deskew_velocity_sigma = 0.1;  // m/s
  double deskew_rate_sigma = 0.2;      // rad/s
  double deskew_accel_sigma = 10.0;    // rad/s^2
  // Gauss-Newton steps per scan over all associations (4x on the first three updates). 10 ran out
  // on 56-58 of 60 quadruped scans (the iterate then stopped 2-7 deg off; README "LiDAR GP-init");
  // with the adaptive robust scale a quadruped_forest scan takes 14 on average; 20 still left some
  // quadruped_rough scans and 18 of 49 synthetic gait updates unconverged, 30 none.
  int max_iterations = 30;
  int max_associations = 4;
  double converge_rotation = 1e-4;   // rad, step norm
  double converge_translation = 1e-3;  // m
  // Degeneracy, judged per block of the pose information (each block with the other marginalised,
  // i.e. its Schur complement), in the LiDAR frame:
  // - translation (point equivalents, i.e. per unit-weight point): a direction is weak below
  //   degeneracy_min_info, or below degeneracy_min_ratio x the mean of the three translation
  //   eigenvalues (scale-free: imperfect map normals give an unobservable direction some information
  //   that grows with the point count; measured: a featureless corridor's axis 0.06-0.07, the
  //   synthetic yards >= 0.15, sim car_urban >= 0.3);
  // - rotation, by its standard deviation (measurement_sigma per point): weak above
  //   degeneracy_max_rotation_std_deg, or below degeneracy_min_rotation_ratio x the mean rotation
  //   eigenvalue (yaw over a single plane). Rotation is not judged against translation or by a ratio
  //   near 0.1: near ground holds roll/pitch with less information than far walls hold yaw (sim
  //   car_urban 0.08-0.2 of the mean rotation eigenvalue once single-line supports are dropped, yet
  //   a roll/pitch std of 0.03 deg).
  double degeneracy_min_info = 10.0;
  double degeneracy_min_ratio = 0.1;
  double degeneracy_max_rotation_std_deg = 0.2;
  double degeneracy_min_rotation_ratio = 0.01;
  // Drop the measured information along degenerate directions (solution remapping: those directions
  // follow the constant-velocity prediction). Off by default: the filter's prior already weighs them.
  bool remap_degenerate = false;
  int min_matches = 30;  // fewer matched points: no update at all (prediction only, degenerate)
};

// A direction the scan did not constrain, in the LiDAR frame: a unit rotation axis (translation zero)
// or a unit translation direction (rotation zero). information: translation in point equivalents;
// rotation in point equivalents at the lever scale_m (eigenvalue x scale_m^-2); std: the standard
// deviation along it from the measurement alone (m or rad).
struct WeakDirection {
  Vec3 rotation = Vec3::Zero();
  Vec3 translation = Vec3::Zero();
  double information = 0;
  double std_dev = 0;
};

struct OdometryResult {
  std::uint32_t frame_id = 0;
  std::int64_t stamp_ns = 0;  // reference time of the state (sweep middle)
  Isometry3 T_world_lidar = Isometry3::Identity();
  Vec3 velocity_world = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();  // LiDAR frame
  // The sweep's own deskew corrections (OdometryConfig::deskew_within_sweep; zero when off): the deskew
  // used velocity_world + R deskew_velocity, angular_velocity + deskew_rate and angular_acceleration.
  Vec3 deskew_velocity = Vec3::Zero();      // LiDAR frame
  Vec3 deskew_rate = Vec3::Zero();          // LiDAR frame
  Vec3 angular_acceleration = Vec3::Zero();  // LiDAR frame
  Eigen::Matrix<double, 6, 6> pose_covariance = Eigen::Matrix<double, 6, 6>::Identity();  // [dtheta, dp]
  bool first_scan = false;
  bool converged = false;
  bool degenerate = false;
  int iterations = 0;
  int associations = 0;     // neighbour searches (the first full, later ones re-search moved points)
  int searches = 0;         // k-nearest-neighbour queries in the map over all associations
  int points_in = 0;        // after the range filter
  int source_points = 0;    // registered
  int matched_points = 0;   // with a valid plane at the last association
  double voxel_size = 0;
  double line_spacing_deg = 0;  // elevation step between scan lines used by the plane test (0: off)
  double scale_m = 0;       // RMS range of the matched points (rotation lever)
  // Eigenvalues (ascending) of the rotation block (x scale_m^-2: point equivalents at scale_m) and of
  // the translation block (point equivalents), each with the other marginalised.
  std::array<double, 3> rotation_information{};
  std::array<double, 3> translation_information{};
  std::array<double, 3> rotation_std_deg{};  // per rotation eigen-direction, measurement only
  // Weak directions: translation ones first, then rotation ones; weakest first within each.
  int weak_count = 0;
  std::array<WeakDirection, 6> weak{};
  std::size_t map_voxels = 0;
};

class IeskfOdometry {
 public:
  explicit IeskfOdometry(const OdometryConfig& config = {});

  // Registers one scan (time order). The result stays valid until the next call.
  const OdometryResult& process(const LidarScan& scan);
  void reset();

  const OdometryResult& last() const { return result_; }
  // Every point of the last scan that passed the range filter, deskewed to the reference time, in
  // the LiDAR frame; source_index()[i] is its index in scan.points.
  const std::vector<Eigen::Vector3f>& deskewed() const { return deskewed_; }
  const std::vector<std::uint32_t>& source_index() const { return index_; }
  const VoxelMap& map() const { return map_; }
  const OdometryConfig& config() const { return config_; }
  std::size_t memory_bytes() const;

 private:
  using Mat12 = Eigen::Matrix<double, 12, 12>;
  using Vec12 = Eigen::Matrix<double, 12, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Vec9 = Eigen::Matrix<double, 9, 1>;
  using Mat15 = Eigen::Matrix<double, 15, 15>;
  using Vec15 = Eigen::Matrix<double, 15, 1>;
  using Mat21 = Eigen::Matrix<double, 21, 21>;
  using Vec21 = Eigen::Matrix<double, 21, 1>;

  void load_points(const LidarScan& scan);
  void choose_voxel_size();
  void choose_line_spacing();
  void propagate(double dt);
  int associate(const Mat3& R, const Vec3& p, const Eigen::Vector3f& v_body, const Eigen::Vector3f& w,
                const Eigen::Vector3f& a, bool full);
  template <bool kAccel>
  int associate_points(const Mat3& R, const Vec3& p, const Eigen::Vector3f& v_body, const Eigen::Vector3f& w,
                       const Eigen::Vector3f& a, bool full);
  // Both use the points as deskewed by the latest associate() (Match::body, Match::rotated).
  void accumulate(const Mat3& R, const Vec3& p, Mat6& A, Vec6& b, double& rms_range2) const;
  // With the sweep's deskew corrections n (deskew_within_sweep): rows [dtheta, dp, n]; dn_held = n - the
  // n of the latest association (the held points move by its first-order effect).
  void accumulate_sweep(const Mat3& R, const Vec3& p, const Vec9& dn_held, Mat15& A, Vec15& b, double& rms_range2) const;
  double residual_scale(const Mat3& R, const Vec3& p);
  // One Gauss-Newton step with the sweep's deskew corrections (deskew_within_sweep).
  Vec12 sweep_step(const Mat12& P0inv, const Vec12& dx, double inv_s2);
  void update();
  int analyse_degeneracy(const Mat6& A, double L);  // fills result_'s degeneracy fields; weak count
  void insert_map();

  OdometryConfig config_;
  VoxelMap map_;
  VoxelDownsampler downsampler_;
  OdometryResult result_;
  bool initialised_ = false;
  bool seeded_ = false;
  int updates_ = 0;  // map rebuilt from the second (deskewed) scan
  std::int64_t last_stamp_ns_ = 0;
  double voxel_ = 0;
  double line_spacing_ = 0;  // rad

  // State.
  Mat3 R_ = Mat3::Identity();
  Vec3 p_ = Vec3::Zero(), v_ = Vec3::Zero(), w_ = Vec3::Zero();
  // This sweep's deskew corrections (deskew_within_sweep), not propagated.
  Vec3 dv_ = Vec3::Zero(), dw_ = Vec3::Zero(), a_ = Vec3::Zero();
  Vec9 n_assoc_ = Vec9::Zero();  // the corrections the held points were deskewed with
  Mat15 A15_ = Mat15::Zero();    // the scan's information on [pose, corrections]
  Vec15 b15_ = Vec15::Zero();
  Mat21 S21_ = Mat21::Zero();    // the step's information matrix (for the covariance)
  bool sweep_solved_ = false;
  Mat12 P_ = Mat12::Identity();

  // Per-scan buffers (preallocated).
  std::vector<Eigen::Vector3f> raw_;       // range-filtered raw points
  std::vector<float> tau_;                 // time relative to the reference time
  std::vector<std::uint32_t> index_;       // index in scan.points
  std::vector<Eigen::Vector3f> deskewed_;  // deskewed raw_
  std::vector<std::uint32_t> source_;      // indices into raw_
  std::vector<std::uint32_t> insert_;      // indices into deskewed_
  std::vector<float> range_scratch_;
  std::vector<float> residual_scratch_;  // |r| of the matched source points (robust scale)
  double robust_c_ = 0.1;                // current Cauchy scale (m)
  std::vector<Eigen::Vector3f> first_raw_, first_deskewed_;  // the first scan, re-deskewed at the second
  std::vector<float> first_tau_;
  struct Match {
    Eigen::Vector3f normal;  // world
    Eigen::Vector3f query;   // world position of the point when its neighbours were searched
    // The point deskewed with the twist of the latest association (LiDAR frame at the reference
    // time) and its rotated part Exp(w tau) p: the twist is held through the Gauss-Newton steps, so
    // they reuse these instead of deskewing again at every step.
    Eigen::Vector3f body;
    Eigen::Vector3f rotated;
    float d = 0;             // n.x + d = 0
    bool valid = false;
  };
  std::vector<Match> matches_;
};

}  // namespace galibr::lidar
