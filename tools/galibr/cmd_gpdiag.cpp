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
#include "core/gpinit/initial_extrinsic.hpp"
#include "core/pipeline/calibrator.hpp"
#include "core/sim/presets.hpp"
#include "core/sim/scenario.hpp"
#include "drivers/dataset.hpp"
#include "tools/galibr/command.hpp"
#include "tools/galibr/lib/feed_sequence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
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

int run(const std::string& dataset, const std::string& preset, int seed, int frames, const std::string& points_out,
        double corridor) {
  auto seq = galibr::drivers::open_sequence(dataset);
  galibr::CalibratorConfig cfg;
  cfg.stop_after = "gp-init";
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
  std::FILE* pf = points_out.empty() ? nullptr : std::fopen(points_out.c_str(), "w");
  if (pf) std::fprintf(pf, "kf kept depth_m depth_err_m hit_material hit_above_terrain_m lateral_m est_above_terrain_m\n");
  std::printf("status %s (%s); scale_correction %.4f; planes used %d\n", galibr::to_string(res.status),
              res.reason.c_str(), gp.scale_correction, gp.planes_used);
  std::printf("%3s %4s %4s %5s %7s %7s %7s %7s %7s %8s %8s %7s %7s\n", "kf", "kept", "n", "depth", "derr%", "obj%",
              "curb%", "offrd%", "hitz_cm", "dc_err", "dl_err", "lgz_cm", "estz_cm");
  std::vector<double> all_dc, all_dl, all_hit, all_derr, all_estz, all_lgz;
  for (std::size_t k = 0; k < kfs.size(); ++k) {
    const auto& g = kfs[k];
    const galibr::Isometry3 Tc = sc->sim_T_camera(g.stamp_ns), Tl = sc->sim_T_lidar(g.stamp_ns);
    const bool kept = k < gp.plane_kept.size() && gp.plane_kept[k];
    std::vector<double> derr, hitz, estz, depth;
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
  std::printf("kept planes: mean dc_err %.2f cm, dl_err %.2f cm, hit above terrain %.2f cm, depth err %.2f %%, "
              "est. point above terrain %.2f cm, LiDAR ground above terrain %.2f cm\n",
              mean(all_dc), mean(all_dl), mean(all_hit), mean(all_derr), mean(all_estz), mean(all_lgz));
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
       app.add_option("dataset", *dataset, "The simulation's kitti folder")->required();
       app.add_option("--preset", *preset, "Simulator preset it was made with")->required();
       app.add_option("--seed", *seed, "Simulator seed it was made with")->required();
       app.add_option("--frames", *frames, "Scans it was made with (0 = preset default)");
       app.add_option("--points", *points, "Write every camera ground inlier with its truth to this file");
       app.add_option("--corridor", *corridor, "Ground corridor half-width (m); 0 = off (the calibrator's default)")->capture_default_str();
       return [=] { return run(*dataset, *preset, *seed, *frames, *points, *corridor); };
     }});

}  // namespace
