// `galibr ground DATASET`: the LiDAR side of GP-init per scan (odometry, TRAVEL ground, RANSAC plane,
// pose to ground, ground window). --csv writes one row per scan; --ply DIR writes every segmented scan,
// --ply-frame K -o seg.ply one of them; --truth prints the accuracy against simulator ground truth.
#include "core/geometry/se3.hpp"
#include "core/gpinit/lidar_frontend.hpp"
#include "drivers/dataset.hpp"
#include "drivers/truth.hpp"
#include "tools/galibr/command.hpp"
#include "tools/galibr/lib/plane_support_options.hpp"
#include "tools/galibr/lib/lidar_eval.hpp"
#include "tools/galibr/lib/ply_writer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

namespace galibr::tools {
namespace {

using geometry::rad2deg;

struct GroundArgs {
  std::string dataset;
  std::string csv;
  std::string ply_dir;
  int ply_frame = -1;
  std::string output;
  bool binary = false;
  std::string truth;
  int max_scans = -1;
  double rate = 10.0;
  PlaneSupportOptions plane_support;
  // Diagnostics: the ground plane's settings (lidar::GroundPlaneConfig; < 0 = its default).
  double plane_radius = -1;
  double plane_inlier_threshold = -1;
  double plane_min_inlier_ratio = -1;
  bool quiet = false;
};

// Why a scan's plane is invalid (the estimator's checks, in its order).
enum class PlaneReject { kNone, kFewCandidates, kFewInliers, kInlierRatio };
PlaneReject plane_reject(const lidar::GroundPlane& p, const lidar::GroundPlaneConfig& c) {
  if (p.valid) return PlaneReject::kNone;
  if (p.candidates < std::max(3, c.min_inliers)) return PlaneReject::kFewCandidates;
  if (p.inliers < c.min_inliers) return PlaneReject::kFewInliers;
  return PlaneReject::kInlierRatio;
}

std::vector<PlyPoint> segmented_cloud(const gpinit::LidarFrontend& f) {
  const auto& pts = f.points();
  const auto& labels = f.labels();
  const auto& cl = f.point_cluster();
  std::vector<PlyPoint> out(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    PlyPoint& p = out[i];
    p.x = pts[i].x();
    p.y = pts[i].y();
    p.z = pts[i].z();
    p.label = static_cast<std::int32_t>(labels[i]);
    if (i < cl.size() && cl[i] >= 0) p.label = 3 + cl[i];
    label_colour(p.label, &p.r, &p.g, &p.b);
  }
  return out;
}

int run_ground(const GroundArgs& a) {
  drivers::OpenOptions opt;
  opt.nominal_rate_hz = a.rate;
  opt.quiet = a.quiet;
  auto seq = drivers::open_sequence(a.dataset, opt);
  std::size_t n = seq->info().lidar_count;
  if (a.max_scans >= 0) n = std::min(n, static_cast<std::size_t>(a.max_scans));
  gpinit::LidarFrontendConfig fcfg;
  a.plane_support.apply(fcfg.odometry);
  if (a.plane_radius >= 0) fcfg.plane.max_radius = a.plane_radius;
  if (a.plane_inlier_threshold >= 0) fcfg.plane.inlier_threshold = a.plane_inlier_threshold;
  if (a.plane_min_inlier_ratio >= 0) fcfg.plane.min_inlier_ratio = a.plane_min_inlier_ratio;
  if (fcfg.plane.max_radius <= fcfg.plane.min_radius || fcfg.plane.inlier_threshold <= 0)
    throw std::runtime_error("ground: --plane-radius must exceed the plane's min_radius and --plane-inlier-threshold be > 0");
  gpinit::LidarFrontend front(fcfg);
  drivers::Truth truth;
  if (!a.truth.empty()) {
    truth = drivers::load_truth(a.truth);
    // The planes are fitted to points deskewed to the sweep middle: judge them there when the truth has it.
    if (!truth.ground_mid.empty()) truth.ground = truth.ground_mid;
    else if (!a.quiet) std::fprintf(stderr, "ground: %s has no ground_mid; judging against scan-start truth\n", a.truth.c_str());
  }
  std::ofstream csv;
  if (!a.csv.empty()) {
    csv.open(a.csv);
    if (!csv) throw std::runtime_error("cannot write " + a.csv);
    csv << "scan,stamp_ns,plane_valid,a,b,c,d,height_m,roll_deg,pitch_deg,ground_points,clusters,odom_degenerate,"
           "x,y,z,window_state,window_reason,win_height_m,win_roll_deg,win_pitch_deg,win_heading_deg,"
           "win_height_std_m,win_roll_std_deg,win_pitch_std_deg,sum_vn,plane_candidates,plane_inliers,plane_rms_m,"
           "plane_reject,win_plane_std_deg,win_mean_shift_deg,win_valid_samples,height_err_m,normal_err_deg\n";
  }
  if (!a.ply_dir.empty()) std::filesystem::create_directories(a.ply_dir);
  std::vector<double> ms, heights, hold_h_err, hold_roll_err, hold_pitch_err, scan_h_err, scan_rp_err;
  int holding = 0;
  int rejects[4] = {0, 0, 0, 0};
  std::vector<double> reject_ratio, valid_ratio, candidates;
  std::vector<double> full_h_std, full_plane_std, full_shift, full_vn;  // windows with N valid samples
  std::map<std::string, int> reasons;
  int hold_within = 0;  // holding windows within 1 cm and 0.2 deg of the truth
  static const char* const kRejectName[] = {"", "few_candidates", "few_inliers", "inlier_ratio"};
  std::vector<std::int64_t> stamps;  // odometry stamp per scan (the window's samples carry these)
  const int N = front.window().config().size;
  for (std::size_t i = 0; i < n; ++i) {
    const LidarScan scan = seq->lidar(i);
    const auto t0 = std::chrono::steady_clock::now();
    const auto& r = front.process(scan);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    const auto& w = r.window;
    stamps.push_back(r.odometry.stamp_ns);
    if (r.plane.valid) heights.push_back(r.plane.d);
    holding += w.holding;
    ++reasons[gpinit::to_string(w.reason)];
    const PlaneReject rej = plane_reject(r.plane, fcfg.plane);
    ++rejects[static_cast<int>(rej)];
    candidates.push_back(r.plane.candidates);
    if (r.plane.candidates > 0)
      (r.plane.valid ? valid_ratio : reject_ratio).push_back(static_cast<double>(r.plane.inliers) / r.plane.candidates);
    if (w.valid_samples >= N) {
      full_h_std.push_back(w.height_std);
      full_plane_std.push_back(rad2deg(w.plane_std));
      full_shift.push_back(rad2deg(w.mean_shift));
      full_vn.push_back(std::abs(w.sum_vn));
    }
    double h_err = std::nan(""), n_err = std::nan("");
    if (!truth.ground.empty() && i < truth.ground.size() && r.plane.valid) {
      const auto& g = truth.ground[i];
      h_err = std::abs(r.plane.d - g.height_m);
      n_err = rad2deg(std::acos(std::clamp(r.plane.normal.dot(g.normal_lidar.normalized()), -1.0, 1.0)));
    }
    if (csv) {
      const Vec3 p = r.odometry.T_world_lidar.translation();
      char line[1024];
      std::snprintf(line, sizeof line,
                    "%zu,%lld,%d,%.6f,%.6f,%.6f,%.5f,%.5f,%.4f,%.4f,%d,%d,%d,%.4f,%.4f,%.4f,%s,%s,%.5f,%.4f,%.4f,%.3f,%.5f,"
                    "%.4f,%.4f,%.4f",
                    i, static_cast<long long>(r.odometry.stamp_ns), r.plane.valid ? 1 : 0, r.plane.normal.x(),
                    r.plane.normal.y(), r.plane.normal.z(), r.plane.d, r.height, rad2deg(r.roll), rad2deg(r.pitch),
                    r.ground.ground_points, r.clusters, r.odometry.degenerate ? 1 : 0, p.x(), p.y(), p.z(),
                    w.holding ? "holding" : "open", gpinit::to_string(w.reason), w.height, rad2deg(w.roll),
                    rad2deg(w.pitch), rad2deg(w.heading), w.height_std, rad2deg(w.roll_std), rad2deg(w.pitch_std),
                    w.sum_vn);
      csv << line;
      std::snprintf(line, sizeof line, ",%d,%d,%.5f,%s,%.4f,%.4f,%d,%.5f,%.4f\n", r.plane.candidates, r.plane.inliers,
                    r.plane.rms, rej == PlaneReject::kNone ? "none" : kRejectName[static_cast<int>(rej)],
                    rad2deg(w.plane_std), rad2deg(w.mean_shift), w.valid_samples, h_err, n_err);
      csv << line;
    }
    if (!a.ply_dir.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "seg_%06zu.ply", i);
      write_ply(std::filesystem::path(a.ply_dir) / name, segmented_cloud(front), a.binary);
    }
    if (a.ply_frame >= 0 && static_cast<std::size_t>(a.ply_frame) == i)
      write_ply(a.output.empty() ? std::string("seg.ply") : a.output, segmented_cloud(front), a.binary);
    // Accuracy against the per-scan truth.
    if (!truth.ground.empty() && i < truth.ground.size()) {
      if (r.plane.valid) {
        scan_h_err.push_back(h_err);
        scan_rp_err.push_back(n_err);
      }
      // The window's newest sample (the front end's window may end a scan before this one).
      std::size_t last = i;
      while (last > 0 && stamps[last] != w.t_end_ns && i - last < 3) --last;
      if (w.holding && stamps[last] == w.t_end_ns && last + 1 >= static_cast<std::size_t>(N)) {
        double h = 0;
        Vec3 nm = Vec3::Zero();
        for (int k = 0; k < N; ++k) {
          h += truth.ground[last - k].height_m;
          nm += truth.ground[last - k].normal_lidar.normalized();
        }
        h /= N;
        nm.normalize();
        hold_h_err.push_back(std::abs(w.height - h));
        hold_roll_err.push_back(std::abs(rad2deg(w.roll - lidar::plane_roll(nm))));
        hold_pitch_err.push_back(std::abs(rad2deg(w.pitch - lidar::plane_pitch(nm))));
        hold_within += hold_h_err.back() <= 0.01 && hold_roll_err.back() <= 0.2 && hold_pitch_err.back() <= 0.2;
      }
    }
    if (!a.quiet && (i % 10 == 0 || i + 1 == n))
      std::fprintf(stderr, "ground: scan %zu/%zu %.1f ms  h %.3f m  roll %.2f pitch %.2f deg  window %s (%s)\n", i + 1, n,
                   ms.back(), r.plane.d, rad2deg(r.roll), rad2deg(r.pitch), w.holding ? "holding" : "open",
                   gpinit::to_string(w.reason));
  }
  std::printf("scans: %zu, median %.2f ms/scan (odometry + ground + clusters + plane + window)\n", n, median(ms));
  std::printf("per-scan height: median %.4f m over %zu scans with a plane\n", median(heights), heights.size());
  std::printf("plane: radius %.1f m, inlier threshold %.3f m, min inlier ratio %.2f: valid %d of %zu; rejected: "
              "few candidates (< %d) %d, few inliers %d, inlier ratio %d; candidates median %.0f; inlier ratio median "
              "%.3f valid / %.3f rejected\n",
              fcfg.plane.max_radius, fcfg.plane.inlier_threshold, fcfg.plane.min_inlier_ratio, rejects[0], n,
              std::max(3, fcfg.plane.min_inliers), rejects[1], rejects[2], rejects[3], median(candidates),
              median(valid_ratio), median(reject_ratio));
  std::printf("window holding: %d of %zu scans; reasons:", holding, n);
  for (const auto& [name, count] : reasons) std::printf(" %s %d", name.c_str(), count);
  std::printf("\n");
  if (!full_h_std.empty())
    std::printf("windows with all %d samples valid: %zu; median height std %.4f m (gate %.3f), world plane std %.3f deg "
                "(gate %.2f), mean shift %.3f deg (gate %.2f), |sum v.n| %.3f (gate %.2f)\n",
                N, full_h_std.size(), median(full_h_std), front.window().config().max_height_std, median(full_plane_std),
                front.window().config().max_plane_std_deg, median(full_shift), front.window().config().max_mean_shift_deg,
                median(full_vn), front.window().config().epsilon);
  const auto& w = front.last().window;
  if (w.valid_samples > 0)
    std::printf("last window: %s (%s), height %.4f m +- %.4f, roll %.3f +- %.3f deg, pitch %.3f +- %.3f deg\n",
                w.holding ? "holding" : "open", gpinit::to_string(w.reason), w.height, w.height_std, rad2deg(w.roll),
                rad2deg(w.roll_std), rad2deg(w.pitch), rad2deg(w.pitch_std));
  if (!truth.ground.empty()) {
    const auto mx = [](const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); };
    std::printf("vs truth, per scan: height error median %.4f m, normal error median %.3f deg (%zu scans)\n",
                median(scan_h_err), median(scan_rp_err), scan_h_err.size());
    std::printf("vs truth, holding windows: %zu, height error median %.4f max %.4f m, roll error median %.3f max %.3f "
                "deg, pitch error median %.3f max %.3f deg\n",
                hold_h_err.size(), median(hold_h_err), mx(hold_h_err), median(hold_roll_err), mx(hold_roll_err),
                median(hold_pitch_err), mx(hold_pitch_err));
    std::printf("vs truth, holding windows within 1 cm and 0.2 deg roll/pitch: %d of %zu\n", hold_within, hold_h_err.size());
  }
  return 0;
}

static const bool registered = register_command({
    "ground", "LiDAR GP-init per scan: ground plane, pose to ground, ground window (CSV/PLY)",
    [](CLI::App& app) {
      auto a = std::make_shared<GroundArgs>();
      app.add_option("dataset", a->dataset, "dataset folder (KITTI odometry/raw, recording)")->required();
      app.add_option("--csv", a->csv, "per-scan CSV output");
      app.add_option("--ply", a->ply_dir, "write every segmented scan as DIR/seg_NNNNNN.ply");
      app.add_option("--ply-frame", a->ply_frame, "write scan K as a segmented PLY (see -o)");
      app.add_option("-o,--output", a->output, "PLY file for --ply-frame (default seg.ply)");
      app.add_flag("--binary", a->binary, "binary little-endian PLY (default ascii)");
      app.add_option("--truth", a->truth, "truth.yaml (simulator) to print the accuracy against");
      app.add_option("--max-scans", a->max_scans, "process at most this many scans");
      add_plane_support_options(app, a->plane_support);
      app.add_option("--plane-radius", a->plane_radius,
                     "diagnostic: ground plane fitted to TRAVEL ground within this horizontal radius (m; default "
                     "GroundPlaneConfig::max_radius)");
      app.add_option("--plane-inlier-threshold", a->plane_inlier_threshold,
                     "diagnostic: RANSAC inlier distance of the ground plane (m; default GroundPlaneConfig's)");
      app.add_option("--plane-min-inlier-ratio", a->plane_min_inlier_ratio,
                     "diagnostic: the plane is rejected below this inlier share of its candidates (default "
                     "GroundPlaneConfig's)")
          ->check(CLI::Range(0.0, 1.0));
      app.add_option("--rate", a->rate, "nominal LiDAR rate when the dataset has no timestamps");
      app.add_flag("-q,--quiet", a->quiet, "no progress on stderr");
      return [a] { return run_ground(*a); };
    }});

}  // namespace
}  // namespace galibr::tools
