#include "tools/galibr/lib/single_frame.hpp"

#include "core/gpinit/lidar_frontend.hpp"
#include "core/pipeline/calibrator.hpp"
#include "core/pipeline/calibrator_config.hpp"

#include <algorithm>
#include <random>

namespace galibr::tools {

namespace {

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 v;
  do v = Vec3(n(rng), n(rng), n(rng));
  while (v.norm() < 1e-6);
  return v.normalized();
}

LidarScan to_scan(const drivers::PcdCloud& c) {
  LidarScan s;
  s.points.resize(c.points.size());
  int max_ring = -1;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    LidarPoint& p = s.points[i];
    p.x = c.points[i].x();
    p.y = c.points[i].y();
    p.z = c.points[i].z();
    if (!c.intensity.empty()) p.intensity = c.intensity[i];
    if (!c.ring.empty()) {
      p.ring = static_cast<std::uint16_t>(std::clamp(c.ring[i], 0, 65535));
      max_ring = std::max(max_ring, c.ring[i]);
    }
    p.time_s = 0;  // one frame, motion unknown: no deskew
  }
  s.rings = max_ring + 1;
  return s;
}

}  // namespace

SingleFrameReport refine_single_frame(const drivers::OpenCalibFrame& frame, const SingleFrameOptions& options) {
  SingleFrameReport rep;
  rep.scan = to_scan(frame.cloud);
  rep.rings = rep.scan.rings;

  CalibratorConfig cfg;
  // Every non-ground point of the one scan (the calibrator accumulates ± 0.3 s of scans instead).
  cfg.pipeline.refine_points_per_scan = static_cast<int>(rep.scan.points.size());
  gpinit::LidarFrontend front;
  const gpinit::LidarFrameResult& r = front.process(rep.scan);
  LidarGroundSample sample;
  fill_lidar_sample(front, r, cfg.pipeline, &sample);
  rep.line_spacing_rad = sample.line_spacing_rad;
  rep.ground_plane_found = r.plane.valid;
  rep.ground_height_m = r.height;
  rep.non_ground_points = sample.non_ground.size();
  rep.ground_points = sample.ground.size();
  rep.clusters = r.clusters;

  std::vector<refine::RefineKeyframe> kfs(1);
  kfs[0].image = frame.image;
  kfs[0].points = std::move(sample.non_ground);
  kfs[0].ground = std::move(sample.ground);
  refine::RefineConfig rc = cfg.refine;
  if (!(rc.occlusion.ring_step_rad > 0)) rc.occlusion.ring_step_rad = rep.line_spacing_rad;
  rc.min_keyframes = 1;      // one keyframe ...
  rc.check_subsets = false;  // ... cannot be split into the two halves the subset gate compares

  std::mt19937 rng(options.seed);
  const Isometry3& T_ref = frame.T_camera_lidar_reference;
  for (int i = 0; i < options.starts; ++i) {
    Isometry3 D = Isometry3::Identity();
    D.linear() = Eigen::AngleAxisd(geometry::deg2rad(options.perturb_deg), random_unit(rng)).toRotationMatrix();
    D.translation() = options.perturb_m * random_unit(rng);
    SingleFrameStart s;
    s.T_start = D * T_ref;
    s.result = refine::refine_extrinsic(rc, frame.intrinsics, kfs, s.T_start);
    s.start_error = geometry::extrinsic_error(s.T_start, T_ref);
    s.refined_error = geometry::extrinsic_error(s.result.T_camera_lidar, T_ref);
    // The levels run in sequence from the start, so the first k levels alone end where level k did.
    for (std::size_t k = 1; options.levels && k <= rc.search_radii_px.size(); ++k) {
      refine::RefineConfig rk = rc;
      rk.search_radii_px.resize(k);
      const refine::RefineResult rr = k == rc.search_radii_px.size() ? s.result
                                                                      : refine::refine_extrinsic(rk, frame.intrinsics, kfs, s.T_start);
      s.level_errors.push_back(geometry::extrinsic_error(rr.T_camera_lidar, T_ref));
    }
    rep.starts.push_back(std::move(s));
  }
  return rep;
}

}  // namespace galibr::tools
