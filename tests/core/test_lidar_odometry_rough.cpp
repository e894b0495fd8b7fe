// LiDAR odometry on the simulator's rough terrain under a trot (sim quadruped_rough): the per-scan
// steps must follow the true motion with the default plane supports (8 points within 0.18 x the map
// voxel, 0.05 m at this preset's 0.28 m voxel). With 5-point supports and a 0.1 m plane gate (the
// defaults before session 9), the supports on this ground (6-7 cm RMS off its best plane within 2 m)
// pass with a bump in them and the pose oscillates at the gait period with a growing amplitude
// (README "LiDAR GP-init", sessions 8-9).
#include "core/geometry/se3.hpp"
#include "core/lidar/ieskf_odometry.hpp"
#include "core/sim/lidar.hpp"
#include "core/sim/presets.hpp"
#include "core/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace galibr {
namespace {

LidarScan to_scan(const sim::Scenario& s, std::size_t k) {
  const sim::SimScan sc = sim::simulate_scan(s.world, s.trajectory, s.rays, s.preset.lidar_noise, s.preset.style,
                                             s.scan_stamps_ns[k], s.t0_ns, s.scan_seed(k));
  LidarScan out;
  out.stamp_ns = sc.stamp_ns;
  out.frame_id = static_cast<std::uint32_t>(k);
  out.rings = sc.rows;
  out.columns = sc.columns;
  for (int m = 0; m < sc.columns; ++m)
    for (int u = 0; u < sc.rows; ++u) {
      const std::uint32_t r = sc.range_mm[s.rays.index(u, m)];
      if (r == 0) continue;
      const Vec3 p = sim::lidar_point(s.rays, u, m, r);
      LidarPoint q;
      q.x = static_cast<float>(p.x());
      q.y = static_cast<float>(p.y());
      q.z = static_cast<float>(p.z());
      q.time_s = static_cast<float>(1e-9 * static_cast<double>(s.rays.column_offset_ns(m)));
      q.ring = static_cast<std::uint16_t>(u);
      q.column = static_cast<std::uint16_t>(m);
      out.points.push_back(q);
    }
  return out;
}

TEST(LidarOdometryRough, StepsFollowTheTruthUnderATrotOnRoughGround) {
  // A seed the session-8 sweep (seeds 1-5) did not use.
  const auto s = sim::make_scenario(sim::make_preset("quadruped_rough"), 7, 40);
  lidar::IeskfOdometry odo;  // the defaults (5 points within 0.1 m oscillate here)
  const std::int64_t half = (s->scan_stamps_ns[1] - s->scan_stamps_ns[0]) / 2;
  std::vector<Isometry3> est, truth;
  for (std::size_t k = 0; k < s->scan_stamps_ns.size(); ++k) {
    const auto& r = odo.process(to_scan(*s, k));
    est.push_back(r.T_world_lidar);
    truth.push_back(s->sim_T_lidar(s->scan_stamps_ns[k] + half));  // poses refer to the sweep middle
  }
  double t2 = 0, r2 = 0, est_path = 0, true_path = 0;
  int n = 0;
  for (std::size_t k = 1; k + 1 < est.size(); ++k) {
    const Isometry3 de = est[k].inverse() * est[k + 1];
    const Isometry3 dt = truth[k].inverse() * truth[k + 1];
    const Isometry3 e = dt.inverse() * de;
    t2 += e.translation().squaredNorm();
    r2 += geometry::so3_log(e.linear()).squaredNorm();
    est_path += de.translation().norm();
    true_path += dt.translation().norm();
    ++n;
  }
  const double step_rms_cm = 100 * std::sqrt(t2 / n);
  const double rot_rms_deg = geometry::rad2deg(std::sqrt(r2 / n));
  // Measured with the defaults (k = 8, 0.18 x voxel): see the printed line; with k = 8 and an absolute
  // 0.05 m: 2.74 cm, 0.29 deg, path ratio 1.15 (the per-step jitter adds length). With k = 5, 0.1 m
  // (the same scans through the KITTI writer): 17.8 cm, 2.69 deg, path ratio 2.78.
  EXPECT_LT(step_rms_cm, 4.0);
  EXPECT_LT(rot_rms_deg, 0.5);
  EXPECT_LT(est_path / true_path, 1.3);
  EXPECT_GT(est_path / true_path, 0.9);
  std::printf("rough seed 7, %d steps: step error RMS %.2f cm, %.3f deg; path est/true %.3f\n", n, step_rms_cm,
              rot_rms_deg, est_path / true_path);
}

}  // namespace
}  // namespace galibr
