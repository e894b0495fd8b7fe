// What the calibrator keeps of one LiDAR front-end result: pose, plane, window fill, and the
// ground / non-ground points subsampled to the pipeline's caps (every k-th point, k chosen so that
// at most `cap` remain). Used by Calibrator::add_scan() and by the daemon's LiDAR front-end thread.
#include "core/gpinit/lidar_frontend.hpp"
#include "core/geometry/se3.hpp"
#include "core/pipeline/calibrator.hpp"

#include <algorithm>
#include <cmath>

namespace galibr {

namespace {

std::size_t stride_for(std::size_t n, std::size_t cap) {
  if (cap == 0) return 0;
  return std::max<std::size_t>(1, (n + cap - 1) / cap);
}

}  // namespace

void fill_lidar_sample(const gpinit::LidarFrontend& frontend, const gpinit::LidarFrameResult& r,
                       const CalibratorPipelineConfig& config, LidarGroundSample* out) {
  out->stamp_ns = r.odometry.stamp_ns;
  out->T_world_lidar = r.odometry.T_world_lidar;
  out->plane_ok = r.plane.valid;
  out->normal = r.plane.normal;
  out->d = r.plane.d;
  out->window_fill = r.window.valid_samples;
  out->weak_translation_count = 0;
  out->odometry_unconstrained = false;
  out->line_spacing_rad = geometry::deg2rad(r.odometry.line_spacing_deg);
  for (int k = 0; k < r.odometry.weak_count; ++k) {
    const lidar::WeakDirection& w = r.odometry.weak[static_cast<std::size_t>(k)];
    if (!w.rotation.isZero() || w.translation.isZero() || out->weak_translation_count >= 3) continue;
    out->weak_translation[static_cast<std::size_t>(out->weak_translation_count++)] = w.translation.normalized();
  }
  // All three weak (no update at all, too few matches): the translation is the motion model's.
  out->odometry_unconstrained = out->weak_translation_count == 3;
  out->ground.clear();
  out->non_ground.clear();
  const auto& pts = frontend.points();
  const auto& labels = frontend.labels();
  if (labels.size() != pts.size()) return;
  std::size_t n_ground = 0, n_non_ground = 0;
  for (const lidar::PointLabel label : labels) {
    if (label == lidar::PointLabel::kGround) ++n_ground;
    else if (label == lidar::PointLabel::kNonGround) ++n_non_ground;
  }
  const std::size_t ground_stride = stride_for(n_ground, static_cast<std::size_t>(std::max(0, config.lidar_ground_points)));
  const std::size_t non_ground_stride =
      stride_for(n_non_ground, static_cast<std::size_t>(std::max(0, config.refine_points_per_scan)));
  std::size_t i_ground = 0, i_non_ground = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (labels[i] == lidar::PointLabel::kGround) {
      if (ground_stride > 0 && i_ground % ground_stride == 0) out->ground.push_back(pts[i]);
      ++i_ground;
    } else if (labels[i] == lidar::PointLabel::kNonGround) {
      if (non_ground_stride > 0 && i_non_ground % non_ground_stride == 0) out->non_ground.push_back(pts[i]);
      ++i_non_ground;
    }
  }
}

bool degenerate_along(const LidarGroundSample& s, const Vec3& direction_world, double min_cos) {
  if (s.odometry_unconstrained) return true;
  const double len = direction_world.norm();
  if (len <= 0) return s.weak_translation_count > 0;
  const Vec3 d = s.T_world_lidar.linear().transpose() * direction_world / len;  // LiDAR frame
  for (int k = 0; k < s.weak_translation_count; ++k)
    if (std::abs(s.weak_translation[static_cast<std::size_t>(k)].dot(d)) >= min_cos) return true;
  return false;
}

LidarGroundSample make_lidar_sample(const gpinit::LidarFrontend& frontend, const gpinit::LidarFrameResult& r,
                                    const CalibratorPipelineConfig& config) {
  LidarGroundSample s;
  fill_lidar_sample(frontend, r, config, &s);
  return s;
}

}  // namespace galibr
