#include "tools/galibr/lib/plane_support_options.hpp"

namespace galibr::tools {

void PlaneSupportOptions::apply(lidar::OdometryConfig& cfg) const {
  cfg.plane_min_line_span = line_span;
  cfg.plane_neighbours = plane_neighbours;
  cfg.plane_max_error = plane_max_error;
  cfg.plane_max_error_per_voxel = plane_max_error_per_voxel;
  cfg.deskew_within_sweep = within_sweep;
}

void add_plane_support_options(CLI::App& app, PlaneSupportOptions& o) {
  app.add_option("--plane-neighbours", o.plane_neighbours,
                 "k nearest map points per plane (diagnostic: OdometryConfig::plane_neighbours)")
      ->check(CLI::Range(3, 8));
  app.add_option("--plane-max-error", o.plane_max_error,
                 "m, every neighbour this close to its plane when --plane-max-error-per-voxel is 0 "
                 "(diagnostic: OdometryConfig::plane_max_error)");
  app.add_option("--plane-max-error-per-voxel", o.plane_max_error_per_voxel,
                 "plane error gate as a fraction of the map voxel (0 = the absolute --plane-max-error; "
                 "OdometryConfig::plane_max_error_per_voxel)");
  app.add_option("--line-span", o.line_span,
                 "plane supports must span this fraction of the scan-line spacing (0 = off; "
                 "OdometryConfig::plane_min_line_span)")
      ->check(CLI::Range(0.0, 4.0));
  app.add_flag("--deskew-within-sweep", o.within_sweep,
               "each scan also estimates its own deskew velocity / rate corrections and angular acceleration "
               "(OdometryConfig::deskew_within_sweep)");
}

}  // namespace galibr::tools
