#pragma once
// Triangulation of one point from N calibrated views (linear DLT on normalised coordinates),
// with the checks that decide whether a track is usable: positive depth in every view,
// reprojection error, and the largest triangulation angle.
#include "core/types.hpp"

#include <vector>

namespace galibr::camera {

struct TriangulationResult {
  bool ok = false;
  Vec3 X_world = Vec3::Zero();
  double max_angle_rad = 0;    // largest angle between viewing rays
  double max_error_norm = 0;   // worst reprojection error, normalised units
};

// T_cam_world[i] maps world into view i; xy[i] the normalised observation in view i.
TriangulationResult triangulate(const std::vector<Isometry3>& T_cam_world,
                                const std::vector<Eigen::Vector2d>& xy);

// Normalised reprojection residual of X_world in a view.
Eigen::Vector2d reprojection_residual(const Isometry3& T_cam_world, const Vec3& X_world,
                                      const Eigen::Vector2d& xy);

}  // namespace galibr::camera
