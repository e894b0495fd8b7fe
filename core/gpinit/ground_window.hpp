#pragma once
// The incremental ground window of GP-init (paper SIII-A/B: sum over the window of v.n <= epsilon),
// sensor-agnostic: the LiDAR side feeds odometry poses + TRAVEL/RANSAC planes, the camera side feeds
// SfM poses + its ground plane (in its own, possibly unscaled, units).
//
// Each sample carries the sensor pose in its odometry frame and the ground plane n.x + d = 0 in the
// sensor frame (n unit, towards the sensor, d = height). The window derives the motion direction
// v = R^T (p_k - p_j) / |...| in the sensor frame, with j the previous sample or, with
// motion_span_s > 0, the newest sample at least motion_span_s older (a chord over a gait cycle: a
// legged robot's bob and sway tilt its per-scan step by up to ~25 deg off the ground, but cancel over
// a cycle), and keeps the last N samples in a preallocated ring with running sums, so every update is
// O(1) (sums are rebuilt from the ring once per N updates against round-off, amortised O(1); the
// chord's start is searched in a fixed-size history). It HOLDS when all N samples are valid, |sum v.n| <= epsilon and
// the spreads over the window (height, normal, heading) are within their gates — a bumped or changed
// mount widens the spread and re-opens the window instead of being averaged in. When holding it gives
// T_sensor_ground (ground frame: z = mean normal, x = mean motion direction projected on the plane,
// origin on the plane below the sensor), height, roll, pitch and their standard deviations.
// When open it says why (WindowReason).
#include "core/types.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace galibr::gpinit {

enum class WindowReason : std::uint8_t {
  kNone = 0,            // holding
  kFilling,             // fewer than N samples since start / reset
  kStandingStill,       // |delta p| below min_step
  kNoGround,            // no valid ground plane in the sample
  kPlaneTooSteep,       // plane normal too far from the sensor's up axis
  kMotionNotParallel,   // motion not parallel to the ground (per sample or summed over the window)
  kOdometryDegenerate,  // the motion estimate has unconstrained directions
  kSpreadTooLarge,      // samples disagree (mount moved, terrain changed): not averaged
};
const char* to_string(WindowReason reason);

struct GroundWindowConfig {
  int size = 10;                      // N samples (10 Hz LiDAR: 1 s)
  double min_step = 0.02;             // sensor units per sample (m for LiDAR); below = standing still
  Vec3 up_axis = Vec3::UnitZ();       // sensor's nominal up (LiDAR +z, optical camera -y)
  double max_tilt_deg = 30.0;         // plane normal vs up_axis
  double max_sample_angle_deg = 20.0;  // per-sample |angle between v and the plane| (gross outliers)
  double epsilon = 0.35;              // |sum over the window of v.n| (paper's epsilon; 10 x sin 2 deg)
  double max_height_std = 0.02;       // sensor units (m for LiDAR)
  double max_normal_std_deg = 0.5;    // per tangent axis (roll / pitch), sensor frame
  double max_heading_std_deg = 10.0;  // motion direction in the plane
  // Motion direction per sample: 0 = the step since the previous sample; > 0 = the chord from the
  // newest earlier sample at least this old (s). Standing still is judged on the step either way.
  double motion_span_s = 0.0;
  int motion_history = 64;  // samples kept for the chord (memory bound; beyond, the oldest kept is used)
  // Plane consistency: spread of the normals brought into the odometry's world frame (R n), per
  // tangent axis. Unlike the sensor-frame spread above it does not include the sensor's own attitude
  // changes (a gait's roll/pitch), only disagreement between the planes and the odometry (uneven or
  // changing ground, a bad plane). 0 = off. Without world_frame_planes it is an extra gate (AND).
  double max_plane_std_deg = 0.0;
  // World-frame window (a legged robot's body swings 1-3 deg with its gait; what matters is whether
  // the GROUND is one plane and the motion parallel to it). The samples agree when EITHER their
  // sensor-frame attitudes agree (max_normal_std_deg: a rigid mount on a ground it follows, e.g. a
  // car on a rolling road, where the world-frame normal turns) OR the ground is one plane in the world
  // frame (plane_std <= max_plane_std_deg) and the sensor's mean attitude is stationary: the mean
  // sensor-frame normals of the window's older and newer halves differ by <= max_mean_shift_deg (the
  // gait averages out within each half; a mount that moves shifts the mean: the odometry follows the
  // sensor, so the world-frame planes alone would not see it). The height spread, |sum v.n| and the
  // heading spread gate both branches. The answer is the window's mean sensor-to-ground attitude and
  // height; the std fields give their spread over the window (the gait's swing included).
  bool world_frame_planes = false;
  double max_mean_shift_deg = 1.0;
};

struct GroundSample {
  std::int64_t stamp_ns = 0;
  Mat3 R_world_sensor = Mat3::Identity();  // odometry pose of the sensor (any fixed world frame)
  Vec3 p_world_sensor = Vec3::Zero();      // (any consistent units)
  bool has_ground = false;
  Vec3 normal = Vec3::UnitZ();  // ground normal in the sensor frame (unit, towards the sensor)
  double offset = 0;            // d of n.x + d = 0: sensor height above the plane
  bool degenerate = false;      // odometry flagged weak directions
};

// Ground frame from one plane and a motion direction (both in the sensor frame). Returns
// T_sensor_ground (maps ground-frame points into the sensor frame). `motion` need not be unit or in
// the plane; if it is (nearly) along the normal the sensor's x axis projected on the plane is used.
Isometry3 sensor_from_ground(const Vec3& normal, double height, const Vec3& motion);

struct GroundWindowStatus {
  bool holding = false;
  WindowReason reason = WindowReason::kFilling;       // why open (kNone when holding)
  WindowReason last_sample = WindowReason::kFilling;  // verdict on the newest sample alone
  int samples = 0;         // samples in the ring
  int valid_samples = 0;   // of which valid
  std::int64_t t_begin_ns = 0, t_end_ns = 0;
  double sum_vn = 0;       // sum of v.n over the valid samples
  double plane_std = 0;    // rad, spread of the world-frame normals (max over the tangent axes)
  double mean_shift = 0;   // rad, angle between the mean sensor-frame normals of the window's two halves
  bool sensor_frame_consistent = false;  // the sensor-frame spread gates passed (rigid-mount branch)
  // Window estimates (meaningful when valid_samples > 0; the answer only when holding).
  Isometry3 T_sensor_ground = Isometry3::Identity();
  double height = 0, roll = 0, pitch = 0, heading = 0;  // rad; roll/pitch/yaw of R_ground_sensor
  double height_std = 0, roll_std = 0, pitch_std = 0, heading_std = 0;
  // Newest sample alone.
  double sample_vn = 0;
};

class GroundWindow {
 public:
  explicit GroundWindow(const GroundWindowConfig& config = {});
  const GroundWindowStatus& add(const GroundSample& sample);
  void reset();
  const GroundWindowStatus& status() const { return status_; }
  const GroundWindowConfig& config() const { return config_; }
  std::size_t memory_bytes() const {
    return ring_.capacity() * sizeof(Entry) + history_.capacity() * sizeof(PastPose);
  }

 private:
  struct Entry {
    bool valid = false;
    WindowReason reason = WindowReason::kFilling;
    std::int64_t stamp_ns = 0;
    Vec3 n = Vec3::Zero();
    Vec3 v = Vec3::Zero();
    Vec3 nw = Vec3::Zero();  // normal in the world frame
    double d = 0;
  };
  struct Sums {
    Vec3 n = Vec3::Zero(), v = Vec3::Zero(), nw = Vec3::Zero();
    Vec3 n_new = Vec3::Zero();  // sensor-frame normals of the newer half of the window (newest size/2)
    int valid_new = 0;
    Mat3 nn = Mat3::Zero(), vv = Mat3::Zero(), nwnw = Mat3::Zero();
    double d = 0, dd = 0, vn = 0;
    int valid = 0;
    void add(const Entry& e, double sign);
  };
  void rebuild();
  void summarise();

  GroundWindowConfig config_;
  std::vector<Entry> ring_;
  int head_ = 0;   // next write position
  int count_ = 0;
  int updates_ = 0;
  std::int64_t total_ = 0;             // samples added since reset
  std::int64_t last_invalid_seq_ = 0;  // sequence number of the newest invalid sample
  WindowReason last_invalid_reason_ = WindowReason::kFilling;
  bool has_invalid_ = false;
  Sums sums_;
  bool has_prev_ = false;
  Vec3 prev_p_ = Vec3::Zero();
  struct PastPose {
    std::int64_t stamp_ns = 0;
    Vec3 p = Vec3::Zero();
  };
  std::vector<PastPose> history_;  // ring of the last motion_history positions
  int hist_head_ = 0, hist_count_ = 0;  // the chord's start is searched back from the newest: at most
                                         // motion_history steps (a bound, independent of the data)
  GroundWindowStatus status_;
};

}  // namespace galibr::gpinit
