#pragma once
// The LiDAR odometry's plane-support settings as command-line diagnostics, shared by `galibr
// odometry` and `galibr ground` (defaults: lidar::OdometryConfig's).
#include "core/lidar/ieskf_odometry.hpp"

#include <CLI/CLI.hpp>

namespace galibr::tools {

struct PlaneSupportOptions {
  double line_span = lidar::OdometryConfig{}.plane_min_line_span;
  int plane_neighbours = lidar::OdometryConfig{}.plane_neighbours;
  double plane_max_error = lidar::OdometryConfig{}.plane_max_error;
  double plane_max_error_per_voxel = lidar::OdometryConfig{}.plane_max_error_per_voxel;
  bool within_sweep = lidar::OdometryConfig{}.deskew_within_sweep;
  void apply(lidar::OdometryConfig& cfg) const;
};

// --plane-neighbours, --plane-max-error, --plane-max-error-per-voxel, --line-span, --deskew-within-sweep.
void add_plane_support_options(CLI::App& app, PlaneSupportOptions& o);

}  // namespace galibr::tools
