#pragma once
// Camera ground plane of one keyframe from its triangulated points (metric, camera frame).
// Candidates are chosen by geometry - in front of the camera, below it, within range - and the
// plane is then verified, not assumed: RANSAC with a depth-dependent inlier band (triangulation
// error grows with depth), a normal roughly against the camera's y axis (cameras on ground robots
// are mounted upright to within tens of degrees), and the paper's motion check: the camera must
// move parallel to the plane (|v·n| small). The final plane is a weighted least-squares refit.
#include "core/types.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace galibr::gpinit {

struct CameraGroundConfig {
  double min_depth_m = 1.0;        // candidate z range in the camera frame
  double max_depth_m = 30.0;
  double min_below_m = 0.1;        // candidates lie at least this far below the optical centre (+y)
  double inlier_base_m = 0.03;     // inlier band = base + per_m * depth
  double inlier_per_m = 0.004;
  int iterations = 300;
  int min_inliers = 15;
  double min_inlier_fraction = 0.15;  // of the candidates (cars, trucks, walls below the camera are candidates too)
  double below_band_factor = 3.0;     // a candidate this many bands below a plane contradicts it ...
  double below_penalty = 1.0;         // ... and costs this much score (the ground is the lowest surface)
  double max_tilt_deg = 45;           // normal vs camera -y
  double max_motion_angle_deg = 8;    // |90° - angle(motion, normal)|
  std::uint32_t seed = 1;
};

struct CameraGroundPlane {
  bool valid = false;
  std::string why;                 // reason when not valid
  Vec3 normal = -Vec3::UnitY();    // unit, pointing up (towards the camera side): n·x + d = 0
  double d = 0;                    // camera height above the plane (m)
  int candidates = 0;
  int inliers = 0;
  double rms_m = 0;
  std::vector<Vec3> inlier_points;  // camera frame
};

// `motion_dir_cam`: unit camera motion direction in this camera frame (zero when unknown: the
// motion check is then skipped and the caller must check later).
CameraGroundPlane fit_camera_ground(const std::vector<Vec3>& points_camera, const Vec3& motion_dir_cam,
                                    const CameraGroundConfig& config = {});

}  // namespace galibr::gpinit
