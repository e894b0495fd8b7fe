// `galibr gpdiag SIM_DIR/kitti --preset P --seed S --frames N`: splits the GP-init camera height
// error of a simulated sequence into its parts, per keyframe, against the simulator's own world
// (rebuilt from preset + seed; the calibrator never sees it). It runs the calibrator to GP-init,
// then for every keyframe's camera ground inliers (metric, camera frame):
//   - casts the true ray from the true camera pose and reports the true surface (terrain or an
//     object: curb, car, ...), its height above the terrain and its lateral distance to the path;
//   - the depth error of the triangulated, scaled point along the ray (scale + triangulation);
//   - the camera plane's height d_c against the true camera height above the terrain under it,
//     the LiDAR plane's height d_l against the true LiDAR height, and the LiDAR ground points'
//     height above the terrain (placed with the true LiDAR pose).
// One line per keyframe, then the window summary. A diagnostic; no figure here is a calibration.
#include "core/geometry/se3.hpp"
#include "core/gpinit/hand_eye.hpp"
#include "core/gpinit/initial_extrinsic.hpp"
#include "core/gpinit/wahba.hpp"
#include "core/pipeline/calibrator.hpp"
#include "core/sim/presets.hpp"
#include "core/sim/scenario.hpp"
#include "drivers/dataset.hpp"
#include "tools/galibr/command.hpp"
#include "tools/galibr/lib/feed_sequence.hpp"
#include "tools/galibr/lib/gpinit_options.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <Eigen/Eigenvalues>
#include <memory>
#include <string>
#include <vector>

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return NAN;
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}

// Split of each kept keyframe's ground-row residual (the calibrator's height observation: the
// camera's ground points, mean m_c, placed in the LiDAR frame by the solved extrinsic, against the
// local LiDAR plane fitted to the LiDAR ground within 1 m of them; residual = n_l . x + d_l along
// n_l, > 0: the camera points sit above the LiDAR plane). In the true LiDAR frame at the keyframe's
// time, exactly (up to n_l vs the true patch normal):
//   residual = cam + patch + lidar + rot + dt,  in cm, where
//   cam   = the camera points placed with the TRUE extrinsic, mean height above the true terrain
//           under each (depth: triangulation and scale)
//   scale = the part of cam from the scale: (1 - r) n_l . R s m_c, r = true / estimated camera step
//           (median over the scale segment)
//   patch = the true terrain under the camera points above the plane through the true terrain under
//           the LiDAR points (the two sensors' patches differ: curvature, point distribution)
//   lidar = the local LiDAR plane's error against that true plane, at the true-placed m_c
//   rot   = the solved rotation's part: n_l . (R_est^T - R_true^T) s m_c
//   dt    = the solved lever arm's error along n_l (the height error).
// The solve drives the mean residual to ~0, so cam + patch + lidar (the data's bias) ends up in
// dt and rot together.
void patch_split(const galibr::sim::Scenario& sc, const std::vector<galibr::gpinit::GpKeyframe>& kfs,
                 const galibr::gpinit::InitialExtrinsic& gp, const galibr::CalibrationResult& res) {
  using galibr::Vec3;
  using galibr::Isometry3;
  if (!res.has_init) return;
  const auto& world = sc.world;
  const auto& terrain = world.terrain();
  const Isometry3 Te = res.T_camera_lidar_init.inverse(), Tt = sc.T_camera_lidar.inverse();  // T_lidar_camera
  const double s = gp.scale_correction;
  const std::int64_t off = sc.scan_stamps_ns.front();  // the dataset's clock starts at scan 0 (sim_writer_kitti)
  // True scale per segment: median true camera step / metric camera step.
  std::map<int, std::vector<double>> ratio;
  for (std::size_t k = 1; k < kfs.size(); ++k) {
    if (kfs[k].segment != kfs[k - 1].segment) continue;
    const double e = s * (kfs[k].T_world_camera.translation() - kfs[k - 1].T_world_camera.translation()).norm();
    const double t = (sc.sim_T_camera(kfs[k].stamp_ns + off).translation() - sc.sim_T_camera(kfs[k - 1].stamp_ns + off).translation()).norm();
    if (e > 1e-6) ratio[kfs[k].segment].push_back(t / e);
  }
  std::printf("patch split per kept keyframe (cm along the local LiDAR normal; residual = cam + patch + lidar + rot + dt):\n");
  std::printf("%3s %6s %6s %7s %7s %7s %7s %7s %7s %6s\n", "kf", "fwd_m", "resid", "cam", "scale", "lidar", "patch", "rot",
              "dt", "nlid");
  std::vector<double> acc[8], acc_pp[2], acc_leak, acc_nx, acc_ny;
  for (std::size_t k = 0; k < kfs.size(); ++k) {
    const auto& g = kfs[k];
    if (k >= gp.plane_kept.size() || !gp.plane_kept[k] || g.camera_ground.empty()) continue;
    const Isometry3 Tl = sc.sim_T_lidar(g.stamp_ns + off);
    Vec3 mc = Vec3::Zero();
    for (const auto& p : g.camera_ground) mc += p;
    mc /= static_cast<double>(g.camera_ground.size());
    // Local LiDAR ground: within 1 m (horizontal, LiDAR frame) of a camera point placed by the estimate.
    std::vector<Vec3> cam_l;
    for (const auto& p : g.camera_ground) cam_l.push_back(Te * (s * p));
    std::vector<Vec3> loc;
    for (const auto& q : g.lidar_ground)
      for (const auto& c : cam_l)
        if ((q - c).head<2>().squaredNorm() < 1.0) { loc.push_back(q); break; }
    if (loc.size() < 10) continue;
    auto fit = [](const std::vector<Vec3>& pts, Vec3* n, double* d) {
      Vec3 m = Vec3::Zero();
      for (const auto& q : pts) m += q;
      m /= static_cast<double>(pts.size());
      galibr::Mat3 C = galibr::Mat3::Zero();
      for (const auto& q : pts) C += (q - m) * (q - m).transpose();
      Eigen::SelfAdjointEigenSolver<galibr::Mat3> es(C);
      *n = es.eigenvectors().col(0);
      if (n->z() < 0) *n = -*n;
      *d = -n->dot(m);
    };
    Vec3 nl;
    double dl;
    fit(loc, &nl, &dl);
    // The true terrain under the LiDAR points (true LiDAR pose), back in the LiDAR frame.
    std::vector<Vec3> loc_true;
    for (const auto& q : loc) {
      const Vec3 w = Tl * q;
      loc_true.push_back(Tl.inverse() * Vec3(w.x(), w.y(), terrain.height(w.x(), w.y())));
    }
    Vec3 nt;
    double dt_plane;
    fit(loc_true, &nt, &dt_plane);
    // Camera points with the true extrinsic, and the true terrain under each.
    const galibr::Mat3 Tl_inv = Tl.inverse().linear();
    const Vec3 Tl_inv_t = Tl.inverse().translation();
    auto terrain_under = [&](const Vec3& x_l) {
      const Vec3 w = Tl * x_l;
      return Vec3(Tl_inv * Vec3(w.x(), w.y(), terrain.height(w.x(), w.y())) + Tl_inv_t);
    };
    double cam = 0, patch = 0;
    for (const auto& p : g.camera_ground) {
      const Vec3 xp = Tt * (s * p);
      const Vec3 tp = terrain_under(xp);
      cam += nl.dot(xp - tp);
      patch += nt.dot(tp) + dt_plane;
    }
    cam /= static_cast<double>(g.camera_ground.size());
    patch /= static_cast<double>(g.camera_ground.size());
    // Pointwise patch: each camera point against the plane through the true terrain under the LiDAR
    // points within `r` of it alone (what a per-point comparison would leave of the patch term).
    auto pointwise_patch = [&](double r) {
      double sum = 0;
      int used = 0;
      for (const auto& p : g.camera_ground) {
        const Vec3 xp = Tt * (s * p);
        const Vec3 tp = terrain_under(xp);
        std::vector<Vec3> nb;
        for (std::size_t i = 0; i < loc_true.size(); ++i)
          if ((loc_true[i] - xp).head<2>().squaredNorm() < r * r) nb.push_back(loc_true[i]);
        if (nb.size() < 6) continue;
        Vec3 n1;
        double d1;
        fit(nb, &n1, &d1);
        sum += n1.dot(tp) + d1;
        ++used;
      }
      return used ? sum / used : NAN;
    };
    for (int i = 0; i < 2; ++i)
      if (const double v = pointwise_patch(i == 0 ? 1.0 : 0.5); std::isfinite(v)) acc_pp[i].push_back(v);
    const Vec3 x_true_ext = Tt * (s * mc);
    const Vec3 x_est = Te * (s * mc);
    const double resid = nl.dot(x_est) + dl;
    double s_true = NAN;
    if (auto it = ratio.find(g.segment); it != ratio.end() && !it->second.empty()) s_true = median(it->second);
    const double scale = (1.0 - s_true) * nl.dot(Tt.linear() * (s * mc));
    const double lidar = (nl.dot(x_true_ext) + dl) - (nt.dot(x_true_ext) + dt_plane);
    const double rot = nl.dot((Te.linear() - Tt.linear()) * (s * mc));
    const double dtr = nl.dot(Te.translation() - Tt.translation());
    const double v[8] = {x_true_ext.x(), resid, cam, scale, lidar, patch, rot, dtr};
    for (int i = 0; i < 8; ++i) acc[i].push_back(v[i]);
    // The lever arm's horizontal error seen through the local normal's tilt (LiDAR frame).
    const Vec3 dte = Te.translation() - Tt.translation();
    acc_leak.push_back(nl.x() * dte.x() + nl.y() * dte.y());
    acc_nx.push_back(nl.x());
    acc_ny.push_back(nl.y());
    std::printf("%3zu %6.1f %6.2f %7.2f %7.2f %7.2f %7.2f %7.2f %7.2f %6zu\n", k, x_true_ext.x(), 100 * resid, 100 * cam,
                100 * scale, 100 * lidar, 100 * patch, 100 * rot, 100 * dtr, loc.size());
  }
  std::printf("patch split, mean over kept: fwd %.1f m, resid %.2f, cam %.2f (scale %.2f), lidar %.2f, patch %.2f, rot %.2f, "
              "dt %.2f cm\n",
              mean(acc[0]), 100 * mean(acc[1]), 100 * mean(acc[2]), 100 * mean(acc[3]), 100 * mean(acc[4]),
              100 * mean(acc[5]), 100 * mean(acc[6]), 100 * mean(acc[7]));
  std::printf("tilt leak: mean local normal x %.4f y %.4f, n_xy . (t_est - t_true) %.2f cm\n", mean(acc_nx), mean(acc_ny),
              100 * mean(acc_leak));
  std::printf("patch pointwise (each camera point against the true terrain plane of the LiDAR points within r of it): "
              "r 1.0 m %.2f cm, r 0.5 m %.2f cm\n", 100 * mean(acc_pp[0]), 100 * mean(acc_pp[1]));
}

// Motion split: per chord between keyframes of one SfM segment (consecutive keyframes, then chords
// of at least `chord_s` seconds), the LiDAR odometry step and the camera's metric SfM step against
// the simulator's true steps of both sensors over the same instants (the keyframe stamps):
//   lid   = angle of the estimated LiDAR step direction to the true one (LiDAR frame)
//   lint  = the same for the TRUE LiDAR poses at the sweep middles, interpolated at the keyframe
//           stamps as the calibrator does (the interpolation's part of lid)
//   cam   = angle of the camera SfM step direction to the true camera step (camera frame)
//   pair  = the GP-init motion-direction residual of the estimated steps under the TRUE extrinsic
//           (rotation and lever arm): what the 5 deg gate would see with a perfect solve
//   pair0 = the same with the lever arm left at zero (the prior when nothing observes it)
//   solv  = the same residual under the solved extrinsic (the gate's figure, also when it refused)
//   dz    = vertical (LiDAR z) error of the estimated LiDAR step, cm
void motion_split(const galibr::sim::Scenario& sc, const std::vector<galibr::gpinit::GpKeyframe>& kfs,
                  const galibr::gpinit::InitialExtrinsic& gp, double chord_s, bool per_step) {
  using galibr::Isometry3;
  using galibr::Vec3;
  namespace gi = galibr::gpinit;
  const std::int64_t off = sc.scan_stamps_ns.front();
  const double s = gp.scale_correction;
  const Isometry3 Tt = sc.T_camera_lidar;
  const Vec3 t_true = Tt.inverse().translation();
  const Isometry3 Te = gp.T_camera_lidar;  // solved even when the gates refused it
  const Vec3 t_est = Te.inverse().translation();
  // The calibrator's LiDAR samples sit at the sweep middles (image stamps in the simulator's layout).
  const auto& mids = sc.image_stamps_ns;
  auto interp_true = [&](std::int64_t t) {
    auto it = std::lower_bound(mids.begin(), mids.end(), t);
    if (it == mids.begin() || it == mids.end()) return sc.sim_T_lidar(t);
    const std::int64_t b = *it, a = *(it - 1);
    const double u = static_cast<double>(t - a) / static_cast<double>(b - a);
    const Isometry3 A = sc.sim_T_lidar(a), B = sc.sim_T_lidar(b);
    Isometry3 T = Isometry3::Identity();
    T.linear() = Eigen::Quaterniond(A.linear()).slerp(u, Eigen::Quaterniond(B.linear())).toRotationMatrix();
    T.translation() = (1 - u) * A.translation() + u * B.translation();
    return T;
  };
  auto ang = [](const Vec3& a, const Vec3& b) { return galibr::geometry::rad2deg(std::atan2(a.cross(b).norm(), a.dot(b))); };
  std::vector<double> a_lid, a_lint, a_cam, a_pair, a_pair0, a_solv, a_len, e_cam, e_lid;
  // Signed elevation error of a step direction in the LiDAR axes (deg; camera steps mapped with the
  // true rotation): a systematic one pitches the rotation solved from the motion directions.
  auto elev = [](const Vec3& v) { return galibr::geometry::rad2deg(std::asin(std::clamp(v.z() / v.norm(), -1.0, 1.0))); };
  const galibr::Mat3 R_l_c_true = Tt.linear().transpose();
  if (per_step)
    std::printf("motion split, chords >= %.2f s (deg; dz cm):\n%3s %3s %5s %6s %6s %6s %6s %6s %6s %6s %6s\n", chord_s,
                "k0", "k1", "dt_s", "len_m", "lid", "lint", "cam", "pair", "pair0", "solv", "dz");
  const std::size_t n = kfs.size();
  for (std::size_t k0 = 0; k0 + 1 < n; ++k0) {
    std::size_t k1 = k0 + 1;
    if (chord_s > 0)
      while (k1 + 1 < n && kfs[k1].segment == kfs[k0].segment &&
             1e-9 * static_cast<double>(kfs[k1].stamp_ns - kfs[k0].stamp_ns) < chord_s)
        ++k1;
    if (kfs[k1].segment != kfs[k0].segment) continue;
    if (chord_s > 0 && 1e-9 * static_cast<double>(kfs[k1].stamp_ns - kfs[k0].stamp_ns) < chord_s) continue;
    bool ok = true;
    for (std::size_t j = k0 + 1; j <= k1; ++j) ok = ok && kfs[j].lidar_step_ok;
    if (!ok) continue;
    const std::int64_t t0 = kfs[k0].stamp_ns + off, t1 = kfs[k1].stamp_ns + off;
    const Isometry3 dl = kfs[k0].T_world_lidar.inverse() * kfs[k1].T_world_lidar;
    Isometry3 dc = kfs[k0].T_world_camera.inverse() * kfs[k1].T_world_camera;
    dc.translation() *= s;
    const Isometry3 dl_t = sc.sim_T_lidar(t0).inverse() * sc.sim_T_lidar(t1);
    const Isometry3 dc_t = sc.sim_T_camera(t0).inverse() * sc.sim_T_camera(t1);
    const Isometry3 dl_i = interp_true(t0).inverse() * interp_true(t1);
    if (dl_t.translation().norm() < 0.05) continue;
    const gi::RelativeMotion m{dl.linear(), dl.translation(), dc.linear(), dc.translation()};
    const double lid = ang(dl.translation(), dl_t.translation()), lint = ang(dl_i.translation(), dl_t.translation());
    const double cam = ang(dc.translation(), dc_t.translation());
    const double pair = galibr::geometry::rad2deg(gi::residual_angle(Tt.linear(), gi::motion_direction_pair(m, t_true, 1)));
    const double pair0 = galibr::geometry::rad2deg(gi::residual_angle(Tt.linear(), gi::motion_direction_pair(m, Vec3::Zero(), 1)));
    const double solv = galibr::geometry::rad2deg(gi::residual_angle(Te.linear(), gi::motion_direction_pair(m, t_est, 1)));
    const double dz = 100 * (dl.translation() - dl_t.translation()).z();
    a_lid.push_back(lid);
    a_lint.push_back(lint);
    a_cam.push_back(cam);
    a_pair.push_back(pair);
    a_pair0.push_back(pair0);
    a_solv.push_back(solv);
    a_len.push_back(dl_t.translation().norm());
    e_cam.push_back(elev(R_l_c_true * dc.translation()) - elev(R_l_c_true * dc_t.translation()));
    e_lid.push_back(elev(dl.translation()) - elev(dl_t.translation()));
    if (per_step)
      std::printf("%3zu %3zu %5.2f %6.3f %6.2f %6.2f %6.2f %6.2f %6.2f %6.2f %6.2f\n", k0, k1, 1e-9 * (t1 - t0),
                  dl_t.translation().norm(), lid, lint, cam, pair, pair0, solv, dz);
  }
  auto rms = [](const std::vector<double>& v) {
    double q = 0;
    for (double x : v) q += x * x;
    return v.empty() ? NAN : std::sqrt(q / v.size());
  };
  std::printf("motion split, chords >= %.2f s: %zu chords, median length %.3f m; RMS deg: lid %.2f (lint %.2f) cam %.2f "
              "pair %.2f pair0 %.2f solv %.2f\n",
              chord_s, a_len.size(), median(a_len), rms(a_lid), rms(a_lint), rms(a_cam), rms(a_pair), rms(a_pair0),
              rms(a_solv));
  auto avg = [](const std::vector<double>& v) {
    double q = 0;
    for (double x : v) q += x;
    return v.empty() ? NAN : q / v.size();
  };
  std::printf("  signed elevation error, LiDAR axes (deg, mean): cam %+.3f lid %+.3f\n", avg(e_cam), avg(e_lid));
}

int run(const std::string& dataset, const std::string& preset, int seed, int frames, const std::string& points_out,
        double corridor, const galibr::tools::GpInitOptions& gp_options) {
  auto seq = galibr::drivers::open_sequence(dataset);
  galibr::CalibratorConfig cfg;
  cfg.stop_after = "gp-init";
  gp_options.apply(cfg.initial_extrinsic);
  cfg.ground_corridor.enabled = corridor > 0;
  if (corridor > 0) cfg.ground_corridor.half_width_m = corridor;
  galibr::Calibrator cal(cfg, seq->intrinsics());
  galibr::tools::feed_sequence(*seq, cal);
  const galibr::CalibrationResult res = cal.finish();
  const auto& kfs = cal.gp_keyframes();
  const galibr::gpinit::InitialExtrinsic gp = galibr::gpinit::solve_initial_extrinsic(kfs, cfg.initial_extrinsic);
  auto sc = galibr::sim::make_scenario(galibr::sim::make_preset(preset), static_cast<std::uint64_t>(seed), frames);
  const auto& world = sc->world;
  const auto& terrain = world.terrain();
  const double road = sc->preset.world.road_half_width;
  // The dataset's stamps count from scan 0's start (tools/galibr/lib/sim_writer_kitti.cpp: times.txt
  // minus scan_stamps_ns.front()); the simulator's from t0_ns. Before this offset every truth figure
  // here was taken at the trajectory's start pose (sessions 5-6).
  const std::int64_t off = sc->scan_stamps_ns.front();
  std::FILE* pf = points_out.empty() ? nullptr : std::fopen(points_out.c_str(), "w");
  if (pf) std::fprintf(pf, "kf kept depth_m depth_err_m hit_material hit_above_terrain_m lateral_m est_above_terrain_m\n");
  std::printf("status %s (%s); scale_correction %.4f; planes used %d\n", galibr::to_string(res.status),
              res.reason.c_str(), gp.scale_correction, gp.planes_used);
  std::printf("%3s %4s %4s %5s %7s %7s %7s %7s %7s %8s %8s %7s %7s\n", "kf", "kept", "n", "depth", "derr%", "obj%",
              "curb%", "offrd%", "hitz_cm", "dc_err", "dl_err", "lgz_cm", "estz_cm");
  std::vector<double> all_dc, all_dl, all_hit, all_derr, all_estz, all_lgz;
  // Signed camera-side tilts (kept keyframes): the camera plane normal against the plane through the
  // true hits of its inliers, in the LiDAR axes at that time (forward / lateral components, deg), and
  // the estimated points' height above the terrain against their depth (a tilt is a slope).
  std::vector<double> nerr_fwd, nerr_lat;
  double sd = 0, sz = 0, sdd = 0, sdz = 0;
  int sn = 0;
  for (std::size_t k = 0; k < kfs.size(); ++k) {
    const auto& g = kfs[k];
    const galibr::Isometry3 Tc = sc->sim_T_camera(g.stamp_ns + off), Tl = sc->sim_T_lidar(g.stamp_ns + off);
    const bool kept = k < gp.plane_kept.size() && gp.plane_kept[k];
    std::vector<double> derr, hitz, estz, depth;
    std::vector<galibr::Vec3> hits;
    int obj = 0, curb = 0, offroad = 0;
    for (const auto& p : g.camera_ground) {
      const galibr::Vec3 o = Tc.translation(), d = (Tc.linear() * p).normalized();
      const auto hit = world.raycast(o, d, 0.3, 200.0);
      if (!hit.valid()) continue;
      const double r = p.norm();
      derr.push_back(r - hit.t);
      depth.push_back(hit.t);
      const double hz = hit.point.z() - terrain.height(hit.point.x(), hit.point.y());
      hitz.push_back(hz);
      const galibr::Vec3 pw = Tc * p;
      estz.push_back(pw.z() - terrain.height(pw.x(), pw.y()));
      hits.push_back(hit.point);
      if (kept) { sd += hit.t; sz += estz.back(); sdd += hit.t * hit.t; sdz += hit.t * estz.back(); ++sn; }
      const double lat = world.path_distance().at(hit.point.x(), hit.point.y());
      if (hit.material != galibr::sim::Material::kGround) ++obj;
      if (hit.material == galibr::sim::Material::kCurb) ++curb;
      if (road > 0 && lat > road) ++offroad;
      if (pf)
        std::fprintf(pf, "%zu %d %.3f %.4f %d %.4f %.3f %.4f\n", k, kept ? 1 : 0, hit.t, r - hit.t,
                     static_cast<int>(hit.material), hz, lat, estz.back());
    }
    // True heights above the terrain (vertical; the terrain is near-flat under the vehicle).
    const double hc = Tc.translation().z() - terrain.height(Tc.translation().x(), Tc.translation().y());
    const double hl = Tl.translation().z() - terrain.height(Tl.translation().x(), Tl.translation().y());
    std::vector<double> lgz;
    for (const auto& q : g.lidar_ground) {
      const galibr::Vec3 w = Tl * q;
      lgz.push_back(w.z() - terrain.height(w.x(), w.y()));
    }
    const int n = static_cast<int>(hitz.size());
    const double pct = n ? 100.0 / n : 0;
    const double dc_err = g.camera_plane_ok ? 100 * (g.d_c * gp.scale_correction - hc) : NAN;
    const double dl_err = g.lidar_plane_ok ? 100 * (g.d_l - hl) : NAN;
    std::printf("%3zu %4d %4d %5.1f %7.2f %7.1f %7.1f %7.1f %7.2f %8.2f %8.2f %7.2f %7.2f %s\n", k, kept ? 1 : 0, n,
                median(depth), 100 * median(derr) / std::max(1e-9, median(depth)), obj * pct, curb * pct, offroad * pct,
                100 * mean(hitz), dc_err, dl_err, 100 * median(lgz), 100 * mean(estz),
                g.camera_plane_ok ? "" : g.camera_plane_why.c_str());
    if (kept && hits.size() >= 10) {
      galibr::Vec3 c = galibr::Vec3::Zero();
      for (const auto& h : hits) c += h;
      c /= static_cast<double>(hits.size());
      galibr::Mat3 C = galibr::Mat3::Zero();
      for (const auto& h : hits) C += (h - c) * (h - c).transpose();
      Eigen::SelfAdjointEigenSolver<galibr::Mat3> es(C);
      galibr::Vec3 nt = es.eigenvectors().col(0);
      if (nt.z() < 0) nt = -nt;
      const galibr::Vec3 e = Tl.linear().transpose() * (Tc.linear() * g.n_c.normalized() - nt);
      nerr_fwd.push_back(galibr::geometry::rad2deg(e.x()));
      nerr_lat.push_back(galibr::geometry::rad2deg(e.y()));
    }
    if (kept) {
      all_dc.push_back(dc_err);
      all_dl.push_back(dl_err);
      all_hit.push_back(100 * mean(hitz));
      all_derr.push_back(100 * median(derr) / std::max(1e-9, median(depth)));
      all_estz.push_back(100 * mean(estz));
      all_lgz.push_back(100 * median(lgz));
    }
  }
  if (pf) std::fclose(pf);
  {
    const double den = sn * sdd - sd * sd;
    const double slope = sn > 2 && den > 0 ? (sn * sdz - sd * sz) / den : NAN;
    const double icpt = sn > 2 ? (sz - slope * sd) / sn : NAN;
    std::printf("camera tilt (kept): plane normal minus the true patch normal, LiDAR axes: forward %+.3f deg, "
                "lateral %+.3f deg (mean of %zu); points above terrain vs depth: %+.2f cm + %+.3f cm/m x depth\n",
                mean(nerr_fwd), mean(nerr_lat), nerr_fwd.size(), 100 * icpt, 100 * slope);
  }
  std::printf("kept planes: mean dc_err %.2f cm, dl_err %.2f cm, hit above terrain %.2f cm, depth err %.2f %%, "
              "est. point above terrain %.2f cm, LiDAR ground above terrain %.2f cm\n",
              mean(all_dc), mean(all_dl), mean(all_hit), mean(all_derr), mean(all_estz), mean(all_lgz));
  patch_split(*sc, kfs, gp, res);
  motion_split(*sc, kfs, gp, 0.0, true);
  for (const double c : {0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0}) motion_split(*sc, kfs, gp, c, false);
  if (res.has_init) {
    const galibr::Isometry3 E = res.T_camera_lidar_init * sc->T_camera_lidar.inverse();
    std::printf("GP-init error (camera axes) x %.2f y %.2f z %.2f cm\n", 100 * E.translation().x(),
                100 * E.translation().y(), 100 * E.translation().z());
  }
  return 0;
}

const bool registered = galibr::tools::register_command(
    {"gpdiag", "Simulated sequence: split the GP-init camera height error into its parts (diagnostic)",
     [](CLI::App& app) {
       auto dataset = std::make_shared<std::string>();
       auto preset = std::make_shared<std::string>();
       auto points = std::make_shared<std::string>();
       auto seed = std::make_shared<int>(1);
       auto frames = std::make_shared<int>(0);
       auto corridor = std::make_shared<double>(0.0);
       auto gp_options = std::make_shared<galibr::tools::GpInitOptions>();
       app.add_option("dataset", *dataset, "The simulation's kitti folder")->required();
       app.add_option("--preset", *preset, "Simulator preset it was made with")->required();
       app.add_option("--seed", *seed, "Simulator seed it was made with")->required();
       app.add_option("--frames", *frames, "Scans it was made with (0 = preset default)");
       app.add_option("--points", *points, "Write every camera ground inlier with its truth to this file");
       app.add_option("--corridor", *corridor, "Ground corridor half-width (m); 0 = off (the calibrator's default)")->capture_default_str();
       galibr::tools::add_gpinit_options(app, *gp_options);
       return [=] { return run(*dataset, *preset, *seed, *frames, *points, *corridor, *gp_options); };
     }});

}  // namespace
