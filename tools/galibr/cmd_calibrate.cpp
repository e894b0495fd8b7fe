// `galibr calibrate DATASET [--stage gp-init|refine] -o R.yaml [--overlay out.png]`: runs the
// calibrator (the same object the daemon runs) over a recorded sequence, scans and frames fed in
// time order, progress on stderr, the result written with drivers/io/result_file.
#include "core/pipeline/calibrator.hpp"
#include "drivers/dataset.hpp"
#include "drivers/io/result_file.hpp"
#include "drivers/io/png_encoder.hpp"
#include "tools/galibr/command.hpp"
#include "tools/galibr/lib/gpinit_options.hpp"
#include "tools/galibr/lib/trajectory_writer.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// Overlay: every LiDAR point of the scan nearest to the middle frame, projected and coloured by
// depth; top panel with the GP-init extrinsic (before), bottom with the reported one (after).
cv::Mat overlay_panel(const galibr::CameraFrame& f, const galibr::LidarScan& scan, const galibr::CameraIntrinsics& K,
                      const galibr::Isometry3& T, const std::string& label) {
  cv::Mat img;
  if (f.image.channels() == 1) cv::cvtColor(f.image, img, cv::COLOR_GRAY2BGR);
  else img = f.image.clone();
  for (const auto& p : scan.points) {
    const galibr::Vec3 c = T * galibr::Vec3(p.x, p.y, p.z);
    if (c.z() < 0.5) continue;
    const double u = K.fx * c.x() / c.z() + K.cx, v = K.fy * c.y() / c.z() + K.cy;
    if (u < 0 || v < 0 || u >= img.cols || v >= img.rows) continue;
    const double t = std::min(1.0, c.z() / 40.0);
    cv::circle(img, cv::Point(static_cast<int>(u), static_cast<int>(v)), 1,
               cv::Scalar(255 * t, 255 * (1 - std::abs(2 * t - 1)), 255 * (1 - t)), -1);
  }
  cv::putText(img, label, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 3);
  cv::putText(img, label, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(255, 255, 255), 1);
  return img;
}

void write_overlay(galibr::drivers::Sequence& seq, const galibr::CalibrationResult& r, const std::string& path) {
  if (seq.info().frame_count == 0 || seq.info().lidar_count == 0) return;
  const std::size_t fi = seq.info().frame_count / 2;
  galibr::CameraFrame f = seq.frame(fi);
  const std::size_t si = galibr::drivers::nearest_scan(seq, f.stamp_ns);
  const galibr::LidarScan scan = seq.lidar(si);
  const auto& K = seq.intrinsics();
  const std::string after = std::string("after: ") + r.stage + ", " + galibr::to_string(r.status);
  cv::Mat out = overlay_panel(f, scan, K, r.T_camera_lidar, after);
  if (r.has_init) {
    const cv::Mat before = overlay_panel(f, scan, K, r.T_camera_lidar_init, "before: GP-init");
    cv::vconcat(before, out, out);
  }
  galibr::drivers::write_png_file(path, out);
}

// Everything the command line sets; tuning values at 0 / negative / false leave the config default.
struct CalibrateOptions {
  std::string dataset;
  std::string stage = "refine";
  std::string out = "result.yaml";
  std::string overlay;
  int max_frames = 0;
  int progress_every = 50;
  std::string vo;
  bool online = false;
  bool halves_from_solution = false;
  bool basin_search = false;
  int refine_keyframes = 0;
  bool estimate_time_offset = false;
  double time_offset_sigma = 0;
  double refine_accumulate = 0;
  bool no_top_edges = false;
  double gap_shift = -1;
  double ring_shift = -1;
  bool ring_phases = false;
  bool coarse_lever_arm = false;
  bool chronological_halves = false;
  galibr::tools::GpInitOptions gp_init;  // --motion-chord, --pointwise-ground, --rows-follow-rotation, --no-sigma-model-height
  double scale_chord = -1;
  bool lever_arm_from_wobble = false;
  double local_radius = -1;
  bool within_sweep = false;
  bool unsolved_sigma_from_data = false;
};

int run(const CalibrateOptions& o) {
  const std::string& dataset = o.dataset;
  const std::string& stage = o.stage;
  const std::string& out = o.out;
  const std::string& overlay = o.overlay;
  const std::string& vo = o.vo;
  const int max_frames = o.max_frames, progress_every = o.progress_every;
  auto seq = galibr::drivers::open_sequence(dataset);
  galibr::CalibratorConfig cfg;
  cfg.stop_after = stage == "gp-init" ? "gp-init" : "refine";
  cfg.pipeline.conclude_online = o.online;
  cfg.refine.subset_start_from_solution = o.halves_from_solution;
  cfg.refine.basin_search = o.basin_search;
  cfg.refine.estimate_time_offset = o.estimate_time_offset;
  if (o.time_offset_sigma > 0) cfg.refine.time_offset_sigma_s = o.time_offset_sigma;
  if (o.refine_accumulate > 0) cfg.pipeline.refine_accumulate_s = o.refine_accumulate;
  cfg.refine.use_top_silhouettes = !o.no_top_edges;
  if (o.gap_shift >= 0) cfg.refine.occlusion.gap_shift_fraction = o.gap_shift;
  if (o.ring_shift >= 0) cfg.refine.occlusion.ring_shift_fraction = o.ring_shift;
  if (o.ring_phases) cfg.refine.occlusion.ring_phase_count = true;
  cfg.refine.coarse_levels_solve_weak_translation = o.coarse_lever_arm;
  if (o.chronological_halves) cfg.refine.subset_split = galibr::refine::RefineConfig::SubsetSplit::kChronological;
  o.gp_init.apply(cfg.initial_extrinsic);
  if (o.scale_chord >= 0) cfg.pipeline.scale_chord_s = o.scale_chord;
  if (o.lever_arm_from_wobble) cfg.initial_extrinsic.lever_arm_from_turns = false;
  if (o.local_radius > 0) cfg.initial_extrinsic.local_radius_m = o.local_radius;
  cfg.lidar.odometry.deskew_within_sweep = o.within_sweep;
  if (o.unsolved_sigma_from_data) cfg.initial_extrinsic.unsolved_variance_is_prior = false;
  if (o.refine_keyframes > 0) cfg.pipeline.max_refine_keyframes = o.refine_keyframes;
  galibr::Calibrator cal(cfg, seq->intrinsics());
  const std::size_t ns = seq->info().lidar_count;
  std::size_t nf = seq->info().frame_count;
  if (max_frames > 0) nf = std::min<std::size_t>(nf, static_cast<std::size_t>(max_frames));
  std::size_t si = 0, fi = 0;
  double t_lidar = 0, t_camera = 0, t_step = 0, t_read = 0;
  double c_lidar = 0, c_camera = 0, c_step = 0, c_read = 0;  // process CPU time (wall above is inflated on a busy machine)
  auto cpu = [] { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
  const std::int64_t last_frame_stamp = nf ? seq->frame_stamp_ns(nf - 1) : 0;
  std::fprintf(stderr, "calibrate: %s (%s): %zu scans, %zu frames%s\n", dataset.c_str(),
               galibr::drivers::to_string(seq->info().kind), ns, nf,
               seq->info().nominal_timestamps ? " (nominal timestamps)" : "");
  int items = 0;
  galibr::LidarScan scan;  // one scan's memory, reused for every scan
  while (si < ns || fi < nf) {
    const bool take_scan = si < ns && (fi >= nf || seq->lidar_stamp_ns(si) <= seq->frame_stamp_ns(fi));
    if (take_scan) {
      if (fi >= nf && seq->lidar_stamp_ns(si) > last_frame_stamp + 1'000'000'000LL) break;
      const auto r0 = Clock::now();
      const double cr0 = cpu();
      seq->read_lidar(si++, scan);
      t_read += seconds(Clock::now() - r0);
      c_read += cpu() - cr0;
      const auto t0 = Clock::now();
      const double c0 = cpu();
      cal.add_scan(scan);
      t_lidar += seconds(Clock::now() - t0);
      c_lidar += cpu() - c0;
    } else {
      const auto r0 = Clock::now();
      const double cr0 = cpu();
      const galibr::CameraFrame frame = seq->frame(fi++);
      t_read += seconds(Clock::now() - r0);
      c_read += cpu() - cr0;
      const auto t0 = Clock::now();
      const double c0 = cpu();
      cal.add_frame(frame);
      t_camera += seconds(Clock::now() - t0);
      c_camera += cpu() - c0;
    }
    const auto t0 = Clock::now();
    const double c0 = cpu();
    cal.step();
    t_step += seconds(Clock::now() - t0);
    c_step += cpu() - c0;
    if (o.online && galibr::is_concluded(cal.state())) {
      std::fprintf(stderr, "calibrate: concluded online after %zu scans, %zu frames\n", si, fi);
      break;
    }
    if (progress_every > 0 && ++items % progress_every == 0) {
      const auto p = cal.progress();
      std::fprintf(stderr, "  [%s] scans %d frames %d keyframes %d lidar-window %d camera-window %d residual %.2f px\n",
                   p.phase.c_str(), p.scans, p.frames, p.keyframes, p.lidar_window_fill, p.camera_window_fill,
                   p.residual_px);
    }
  }
  const auto t0 = Clock::now();
  const double c0 = cpu();
  galibr::CalibrationResult r = cal.finish();
  const double t_finish = seconds(Clock::now() - t0);
  const double c_finish = cpu() - c0;
  r.timings_s["lidar"] = t_lidar;
  r.timings_s["camera"] = t_camera;
  // finish() runs the last GP-init and the refinement; the calibrator times the refinement itself.
  const double t_refine = r.timings_s.count("refine") ? r.timings_s["refine"] : 0.0;
  r.timings_s["gp_init"] = t_step + t_finish - t_refine;
  const double c_refine = r.timings_s.count("refine_cpu") ? r.timings_s["refine_cpu"] : 0.0;
  r.timings_s["lidar_cpu"] = c_lidar;
  r.timings_s["camera_cpu"] = c_camera;
  r.timings_s["gp_init_cpu"] = c_step + c_finish - c_refine;
  r.timings_s["read"] = t_read;  // decoding the scans and images from disk
  r.timings_s["read_cpu"] = c_read;
  r.timings_s["total_cpu"] = cpu();  // the whole process so far, start-up included
  galibr::drivers::write_result_file(out, r);
  const auto p = cal.progress();
  std::fprintf(stderr,
               "calibrate: %s (%s): %s; stage %s; keyframes %d; lidar %.2f s, camera %.2f s, gp-init %.2f s, "
               "refinement %.2f s\n",
               galibr::to_string(r.status), galibr::to_string(r.reason_code), r.reason.c_str(), r.stage.c_str(),
               p.keyframes, t_lidar, t_camera, t_step + t_finish - t_refine, t_refine);
  std::fprintf(stderr,
               "calibrate: CPU time: reading %.2f s, lidar %.2f s, camera %.2f s, gp-init %.2f s, refinement %.2f s; "
               "process %.2f s\n",
               c_read, c_lidar, c_camera, c_step + c_finish - c_refine, c_refine, cpu());
  if (r.quality.count("refine_time_offset_ms") != 0)
    std::fprintf(stderr, "calibrate: LiDAR-camera time offset (refined, points at image stamp + dt): %.2f +- %.2f ms\n",
                 r.quality["refine_time_offset_ms"], r.quality["refine_time_offset_sigma_ms"]);
  if (!overlay.empty()) write_overlay(*seq, r, overlay);
  if (!vo.empty()) galibr::tools::write_camera_trajectory(cal.camera_trajectory(), vo);
  return r.status == galibr::CalibrationStatus::kFailed ? 1 : 0;
}

const bool registered = galibr::tools::register_command(
    {"calibrate", "Calibrate a recorded sequence (KITTI odometry/raw, onboard recording)", [](CLI::App& app) {
       auto o = std::make_shared<CalibrateOptions>();
       app.add_option("dataset", o->dataset, "Sequence folder")->required();
       app.add_option("--stage", o->stage, "Last stage to run")->check(CLI::IsMember({"gp-init", "refine"}));
       app.add_option("-o,--output", o->out, "Result YAML");
       app.add_option("--overlay", o->overlay, "Write a PNG with the LiDAR projected by the result");
       app.add_option("--max-frames", o->max_frames, "Use at most this many camera frames (0 = all)");
       app.add_option("--progress-every", o->progress_every, "Progress line every N inputs (0 = off)");
       app.add_option("--vo", o->vo, "Also write the metric camera keyframe trajectory (KITTI pose format)");
       app.add_flag("--online", o->online,
                    "Conclude as galibrd does: as soon as GP-init holds and enough refinement keyframes are held");
       app.add_flag("--halves-from-solution", o->halves_from_solution,
                    "Refinement stability check: start the two keyframe halves around the full solution "
                    "(displaced +-4 cm / 0.2 deg), not around GP-init");
       app.add_flag("--basin-search", o->basin_search,
                    "Refinement: search GP-init's weak translation axes before the fine levels "
                    "(RefineConfig::basin_search, off by default: see edge_refiner.hpp)");
       app.add_option("--refine-keyframes", o->refine_keyframes,
                      "Refinement keyframe budget (pipeline.max_refine_keyframes; 0 = default)");
       app.add_flag("--estimate-time-offset", o->estimate_time_offset,
                    "Refinement: estimate the LiDAR-camera time offset as a 7th parameter "
                    "(RefineConfig::estimate_time_offset, off by default: see edge_refiner.hpp)");
       app.add_option("--time-offset-sigma", o->time_offset_sigma,
                      "Refinement: prior sigma (s) of the LiDAR-camera time offset (refine.time_offset_sigma_s; "
                      "0 = default)");
       app.add_option("--refine-accumulate", o->refine_accumulate,
                      "Refinement keyframes: accumulate non-ground scans within +- this (s) of each image "
                      "(pipeline.refine_accumulate_s; 0 = default)");
       app.add_flag("--refine-no-top-edges", o->no_top_edges,
                    "Refinement diagnostic: do not use object-top silhouettes (RefineConfig::use_top_silhouettes)");
       app.add_option("--refine-gap-shift", o->gap_shift,
                      "Refinement: move each occlusion edge point outward by this fraction of the local sampling "
                      "gap (OcclusionEdgeConfig::gap_shift_fraction; negative = default)");
       app.add_option("--refine-ring-shift", o->ring_shift,
                      "Refinement: move object tops and bottoms outward by this fraction of the LiDAR's scan-line "
                      "step (OcclusionEdgeConfig::ring_shift_fraction; negative = default)");
       app.add_flag("--refine-ring-phases", o->ring_phases,
                    "Refinement: scale the ring-step shift by the line phases the accumulated scans sample "
                    "(OcclusionEdgeConfig::ring_phase_count)");
       app.add_flag("--refine-coarse-lever-arm", o->coarse_lever_arm,
                    "Refinement: the coarse levels solve GP-init's weak translation axes with its rotation held, "
                    "instead of the rotation (RefineConfig::coarse_levels_solve_weak_translation)");
       app.add_flag("--refine-chronological-halves", o->chronological_halves,
                    "Refinement: the subset check compares the first and second half of the run instead of the "
                    "even and odd keyframes (RefineConfig::subset_split)");
       galibr::tools::add_gpinit_options(app, o->gp_init);
       app.add_option("--scale-chord", o->scale_chord,
                      "Metric camera scale: median LiDAR/SfM ratio over keyframe chords of at least this "
                      "duration (s) (pipeline.scale_chord_s; < 0 = default, 0 = consecutive keyframes)");
       app.add_flag("--deskew-within-sweep", o->within_sweep,
                    "LiDAR odometry: each scan also estimates its own deskew corrections and angular acceleration "
                    "(OdometryConfig::deskew_within_sweep)");
       app.add_option("--local-radius", o->local_radius, "A/B: GP-init local LiDAR ground radius (m; default 1)");
       app.add_flag("--lever-arm-from-wobble", o->lever_arm_from_wobble,
                    "GP-init diagnostic: lever-arm directions solved from every rotation, gait/terrain wobble "
                    "included (initial_extrinsic.lever_arm_from_turns = false)");
       app.add_flag("--unsolved-sigma-from-data", o->unsolved_sigma_from_data,
                    "GP-init diagnostic: unsolved lever-arm directions keep the data's information in their sigma "
                    "(initial_extrinsic.unsolved_variance_is_prior = false)");
       return [o] { return run(*o); };
     }});

}  // namespace
