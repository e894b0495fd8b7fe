#pragma once
// Incremental monocular SfM over keyframes: KLT tracks, keyframes by parallax, five-point
// initialisation, PnP for later keyframes, multi-view triangulation and a sliding-window
// bundle adjustment. Each run between two tracking failures is a `segment` with its own
// (unknown) scale and world frame; the calibrator scales segments with LiDAR odometry.
// A keyframe is `finalised` when it leaves the BA window: from then on its pose and its
// points no longer change, and it is handed out once with its points in its camera frame.
#include "core/camera/bundle_adjustment.hpp"
#include "core/camera/feature_tracker.hpp"
#include "core/camera/two_view.hpp"
#include "core/types.hpp"

#include <deque>
#include <unordered_map>
#include <vector>

namespace galibr::camera {

struct SfmConfig {
  FeatureTrackerConfig tracker;
  TwoViewConfig two_view;
  BundleAdjustmentConfig ba;       // focal_px is taken from the intrinsics
  double keyframe_parallax = 0.02; // normalised flow since the last keyframe (~rad) ...
  double parallax_quantile = 0.9;  // ... at this quantile of the tracks (forward motion: far points barely move)
  // Parallax is the flow left after removing the rotation since the last keyframe (fitted to the
  // bearings, refitted on the half that moves least: far points). Rotation alone gives no baseline;
  // a legged robot's gait rotates the camera by degrees per frame.
  bool parallax_without_rotation = true;
  int min_tracks = 30;             // fewer shared tracks with the last keyframe = tracking lost
  int window = 8;                  // keyframes in the bundle-adjustment window
  double min_triangulation_deg = 1.0;
  double max_reprojection_px = 2.0;
  int min_pnp_inliers = 20;
};

struct SfmKeyframe {
  int id = 0;  // sequential over the whole run
  int segment = 0;
  std::int64_t stamp_ns = 0;
  std::uint32_t frame_index = 0;
  Isometry3 T_world_camera = Isometry3::Identity();  // segment world frame, segment scale
  std::vector<std::int64_t> track_ids;
  std::vector<Eigen::Vector2d> xy;   // normalised coordinates
  std::vector<cv::Point2f> px;       // pixels
  std::unordered_map<std::int64_t, int> index;  // track id -> observation index
};

struct FinalKeyframe {
  int id = 0;
  int segment = 0;
  std::int64_t stamp_ns = 0;
  std::uint32_t frame_index = 0;
  Isometry3 T_world_camera = Isometry3::Identity();
  std::vector<Vec3> points_camera;   // triangulated points seen by this keyframe, camera frame
  std::vector<cv::Point2f> points_px;
};

class MonocularSfm {
 public:
  MonocularSfm(const SfmConfig& config, const CameraIntrinsics& intrinsics);
  // Processes one frame (8-bit gray). Returns true when it became a keyframe.
  bool process(std::int64_t stamp_ns, std::uint32_t frame_index, const cv::Mat& gray);
  // Keyframes finalised since the last call, oldest first.
  std::vector<FinalKeyframe> take_finalized();
  // Finalises every keyframe still in the window (end of data).
  void flush();
  // Ends the current segment (e.g. after the caller detected a scale collapse).
  void restart();
  int segment() const { return segment_; }
  int keyframes() const { return next_kf_id_; }
  bool initialized() const { return initialized_; }
  const FeatureTracker& tracker() const { return tracker_; }
  double last_ba_rms_px() const { return last_ba_rms_px_; }

 private:
  struct MapPoint {
    Vec3 X = Vec3::Zero();
    bool valid = false;
  };
  void start_segment(std::int64_t stamp_ns, std::uint32_t frame_index);
  SfmKeyframe make_keyframe(std::int64_t stamp_ns, std::uint32_t frame_index, const Isometry3& T_w_c);
  int triangulate_new(double min_angle_rad);
  void run_window_ba();
  void finalize_front();
  void prune_points();
  Eigen::Vector2d normalise(const cv::Point2f& px) const;

  SfmConfig config_;
  CameraIntrinsics intrinsics_;
  double focal_ = 1;
  FeatureTracker tracker_;
  std::vector<Eigen::Vector2d> current_xy_;
  // Per-frame scratch, reserved for the feature budget (no allocation on non-keyframe frames).
  std::vector<double> flow_;
  std::vector<Vec3> bearing_last_, bearing_cur_;  // tracks shared with the last keyframe
  std::vector<double> rotation_residual_;
  std::vector<cv::Point2f> distorted_px_, undistorted_px_;
  cv::Mat K_, distortion_;
  std::deque<SfmKeyframe> window_;
  std::vector<FinalKeyframe> finalized_;
  std::unordered_map<std::int64_t, MapPoint> points_;
  bool initialized_ = false;
  int segment_ = -1;
  int next_kf_id_ = 0;
  double last_ba_rms_px_ = -1;
};

}  // namespace galibr::camera
