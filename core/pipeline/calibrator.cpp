#include "core/pipeline/calibrator.hpp"

#include "core/geometry/se3.hpp"
#include "core/gpinit/ground_window.hpp"
#include "core/gpinit/lidar_frontend.hpp"
#include "core/gpinit/metric_scale.hpp"
#include "core/gpinit/motion_direction.hpp"
#include "core/refine/elsed_detector.hpp"
#include "core/refine/ground_agreement.hpp"
#include "core/refine/time_offset_confound.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>

namespace galibr {

const char* to_string(CalibratorState state) {
  switch (state) {
    case CalibratorState::kIdle: return "idle";
    case CalibratorState::kCollecting: return "collecting";
    case CalibratorState::kWaitingForAlignment: return "waiting_for_alignment";
    case CalibratorState::kRefining: return "refining";
    case CalibratorState::kConverged: return "converged";
    case CalibratorState::kNotConverged: return "not_converged";
    case CalibratorState::kFailed: return "failed";
  }
  return "failed";
}

bool is_concluded(CalibratorState state) {
  return state == CalibratorState::kConverged || state == CalibratorState::kNotConverged ||
         state == CalibratorState::kFailed;
}

CalibratorState concluded_state(CalibrationStatus status) {
  switch (status) {
    case CalibrationStatus::kConverged: return CalibratorState::kConverged;
    case CalibrationStatus::kNotConverged: return CalibratorState::kNotConverged;
    case CalibrationStatus::kFailed: return CalibratorState::kFailed;
  }
  return CalibratorState::kFailed;
}

namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

Isometry3 interpolate(const Isometry3& a, const Isometry3& b, double u) {
  Isometry3 T = Isometry3::Identity();
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  T.linear() = qa.slerp(u, qb).toRotationMatrix();
  T.translation() = (1 - u) * a.translation() + u * b.translation();
  return T;
}

}  // namespace

struct Calibrator::Impl {
  // A camera keyframe whose LiDAR data is known (pose interpolated, ground from the nearest scan).
  struct ReadyKeyframe {
    camera::FinalKeyframe kf;
    Isometry3 T_world_lidar = Isometry3::Identity();
    bool lidar_plane_ok = false;
    Vec3 n_l = Vec3::UnitZ();
    double d_l = 0;
    std::vector<Vec3> lidar_ground;
    int scale_segment = 0;      // SfM segment, split where a step collapsed
    double step_ratio = -1;     // LiDAR step / SfM step from the previous keyframe (same segment): collapse check
    // Scans in the LiDAR span of the step from the previous keyframe whose odometry was degenerate
    // along that step's travel (degenerate_along): the step's LiDAR translation is the motion
    // model's there, so it gives no scale and GP-init does not use it (GpKeyframe::lidar_step_ok).
    int degenerate_scans = 0;
  };
  struct RefineCandidate {
    std::int64_t stamp_ns = 0;
    cv::Mat image;
    std::vector<Eigen::Vector3f> points;  // non-ground, LiDAR frame at the image time
    std::vector<Eigen::Vector3f> ground;  // ground (occupies depth in the camera view, never an edge)
  };
  struct KeyframeImage {
    std::int64_t stamp_ns = 0;
    cv::Mat image;
  };

  CalibratorConfig cfg;
  CameraIntrinsics intrinsics;
  std::unique_ptr<camera::MonocularSfm> sfm;
  std::unique_ptr<gpinit::LidarFrontend> lidar;
  std::deque<LidarGroundSample> samples;
  std::deque<double> samples_travel;  // LiDAR path length (m) from the first sample to each sample
  double line_spacing_rad = 0;        // the LiDAR's scan-line spacing (newest measured, 0 = unknown)
  std::deque<camera::FinalKeyframe> pending;
  std::vector<ReadyKeyframe> ready;
  std::map<std::uint32_t, KeyframeImage> window_images;
  std::vector<RefineCandidate> refine_candidates;
  int refine_stride = 1;
  CalibratorState state = CalibratorState::kIdle;
  CalibratorProgress prog;
  CalibrationResult result;
  int ready_total = 0;  // keyframes ever made ready (ready holds the newest max_gp_keyframes of them)
  int ready_at_last_run = 0;
  std::int64_t stamp_at_last_run = 0;  // newest ready keyframe when GP-init last ran (0 = never)
  int scale_segments = 0;
  int collapses = 0;
  int last_sfm_segment = -1;
  double lidar_travel = 0, lidar_rotation = 0;
  bool have_gp = false;
  gpinit::InitialExtrinsic gp;
  bool done = false;

  Impl(const CalibratorConfig& c, const CameraIntrinsics& k) : cfg(c), intrinsics(k) { reset(); }

  void reset() {
    sfm = std::make_unique<camera::MonocularSfm>(cfg.sfm, intrinsics);
    lidar.reset();  // built on the first add_scan(): callers feeding samples never pay for it
    samples.clear();
    samples_travel.clear();
    pending.clear();
    ready.clear();
    window_images.clear();
    refine_candidates.clear();
    // cv::Mat's move constructor is not noexcept, so a growing vector would copy every candidate's
    // point clouds: hold the capacity the thinning below needs from the start.
    refine_candidates.reserve(static_cast<std::size_t>(std::max(cfg.pipeline.max_refine_keyframes, 0)) + 1);
    refine_stride = 1;
    state = CalibratorState::kIdle;
    prog = {};
    prog.phase = "idle";
    result = {};
    ready_total = 0;
    ready_at_last_run = 0;
    stamp_at_last_run = 0;
    scale_segments = 0;
    collapses = 0;
    last_sfm_segment = -1;
    lidar_travel = lidar_rotation = 0;
    have_gp = false;
    gp = {};
    gp_keyframes.clear();
    done = false;
  }

  void touch() {
    if (state == CalibratorState::kIdle) state = CalibratorState::kCollecting;
  }

  void add_sample(LidarGroundSample s) {
    if (!samples.empty()) {
      if (s.stamp_ns <= samples.back().stamp_ns) return;  // out of order: dropped
      const Isometry3 d = samples.back().T_world_lidar.inverse() * s.T_world_lidar;
      lidar_travel += d.translation().norm();
      lidar_rotation += geometry::so3_log(d.linear()).norm();
    }
    prog.lidar_window_fill = s.window_fill;
    if (s.line_spacing_rad > 0) line_spacing_rad = s.line_spacing_rad;
    samples.push_back(std::move(s));
    samples_travel.push_back(lidar_travel);
    while (static_cast<int>(samples.size()) > cfg.pipeline.max_lidar_samples) {
      samples.pop_front();
      samples_travel.pop_front();
    }
    ++prog.scans;
  }

  // LiDAR path length up to the last sample at or before `t`: decisions taken at a keyframe use
  // this, not the travel so far, so that they do not depend on how far the LiDAR stream has run
  // ahead of the camera (in the daemon it lags; offline it is interleaved by time).
  double travel_at(std::int64_t t) const {
    const auto it = std::upper_bound(samples.begin(), samples.end(), t,
                                     [](std::int64_t v, const LidarGroundSample& s) { return v < s.stamp_ns; });
    if (it == samples.begin()) return 0.0;
    return samples_travel[static_cast<std::size_t>(it - samples.begin()) - 1];
  }

  // Scans whose odometry was degenerate along `travel_world` (degenerate_along) among those the
  // poses at t0 and t1 are interpolated from (the sample at or before t0 to the one at or after t1).
  int degenerate_scans_between(std::int64_t t0, std::int64_t t1, const Vec3& travel_world) const {
    auto first = std::upper_bound(samples.begin(), samples.end(), t0,
                                  [](std::int64_t v, const LidarGroundSample& s) { return v < s.stamp_ns; });
    if (first != samples.begin()) --first;
    int n = 0;
    for (auto it = first; it != samples.end(); ++it) {
      if (degenerate_along(*it, travel_world, cfg.pipeline.degenerate_travel_min_cos)) ++n;
      if (it->stamp_ns >= t1) break;
    }
    return n;
  }

  // LiDAR pose at `t` by interpolation; false when t is not bracketed.
  bool lidar_pose(std::int64_t t, Isometry3* T, std::size_t* nearest) const {
    if (samples.empty() || t < samples.front().stamp_ns || t > samples.back().stamp_ns) return false;
    auto it = std::lower_bound(samples.begin(), samples.end(), t,
                               [](const LidarGroundSample& s, std::int64_t v) { return s.stamp_ns < v; });
    const std::size_t b = static_cast<std::size_t>(it - samples.begin());
    if (samples[b].stamp_ns == t || b == 0) {
      *T = samples[b].T_world_lidar;
      *nearest = b;
      return true;
    }
    const auto& A = samples[b - 1];
    const auto& B = samples[b];
    const double u = static_cast<double>(t - A.stamp_ns) / static_cast<double>(B.stamp_ns - A.stamp_ns);
    *T = interpolate(A.T_world_lidar, B.T_world_lidar, u);
    *nearest = u < 0.5 ? b - 1 : b;
    return true;
  }

  std::vector<Eigen::Vector3f> accumulate_non_ground(std::int64_t t, const Isometry3& T_w_l,
                                                    std::vector<Eigen::Vector3f>* ground = nullptr) const {
    std::vector<Eigen::Vector3f> out;
    const std::int64_t half = static_cast<std::int64_t>(cfg.pipeline.refine_accumulate_s * 1e9);
    const Isometry3 T_l_w = T_w_l.inverse();
    // Exact sizes first: a growing vector holds up to twice its points (these are kept per candidate).
    std::size_t n_out = 0, n_ground = 0;
    for (const auto& s : samples) {
      if (s.stamp_ns < t - half || s.stamp_ns > t + half || s.non_ground.empty()) continue;
      n_out += s.non_ground.size();
      n_ground += s.ground.size();
    }
    out.reserve(n_out);
    if (ground != nullptr) ground->reserve(ground->size() + n_ground);
    for (const auto& s : samples) {
      if (s.stamp_ns < t - half || s.stamp_ns > t + half || s.non_ground.empty()) continue;
      const Eigen::Isometry3f T = (T_l_w * s.T_world_lidar).cast<float>();
      for (const auto& p : s.non_ground) out.push_back(T * p);
      if (ground != nullptr)
        for (const auto& p : s.ground) ground->push_back(T * p);
    }
    return out;
  }

  void move_pending_to_ready(bool final_pass) {
    const std::int64_t margin = static_cast<std::int64_t>(cfg.pipeline.refine_accumulate_s * 1e9);
    while (!pending.empty()) {
      camera::FinalKeyframe& kf = pending.front();
      if (!final_pass && (samples.empty() || samples.back().stamp_ns < kf.stamp_ns + margin)) break;
      Isometry3 T_w_l;
      std::size_t near = 0;
      if (!lidar_pose(kf.stamp_ns, &T_w_l, &near)) {
        pending.pop_front();  // outside the LiDAR's time span: unusable
        continue;
      }
      ReadyKeyframe r;
      r.T_world_lidar = T_w_l;
      const LidarGroundSample& s = samples[near];
      const Isometry3 T_k_s = T_w_l.inverse() * s.T_world_lidar;
      r.lidar_plane_ok = s.plane_ok;
      r.n_l = T_k_s.linear() * s.normal;
      r.d_l = s.d - r.n_l.dot(T_k_s.translation());
      r.lidar_ground.reserve(s.ground.size());
      for (const auto& p : s.ground) r.lidar_ground.push_back(T_k_s * p.cast<double>());
      // Scale segments: SfM segments, split where one SfM step disagrees with the LiDAR step.
      if (kf.segment != last_sfm_segment) {
        ++scale_segments;
        last_sfm_segment = kf.segment;
      } else if (!ready.empty()) {
        const ReadyKeyframe& prev = ready.back();
        r.degenerate_scans = degenerate_scans_between(prev.kf.stamp_ns, kf.stamp_ns,
                                                      T_w_l.translation() - prev.T_world_lidar.translation());
        const double sl = (prev.T_world_lidar.inverse() * T_w_l).translation().norm();
        const double sc = (prev.kf.T_world_camera.inverse() * kf.T_world_camera).translation().norm();
        // A degenerate step is neither a ratio nor a collapse: the SfM chain is intact there.
        if (sc > 1e-9 && sl >= cfg.initial_extrinsic.min_step_m && r.degenerate_scans == 0) {
          std::vector<double> ratios;
          for (auto it = ready.rbegin(); it != ready.rend() && it->scale_segment == scale_segments; ++it)
            if (it->step_ratio > 0) ratios.push_back(it->step_ratio);
          const double ratio = sl / sc;
          if (ratios.size() >= 3 && std::abs(ratio / median_of(ratios) - 1) > cfg.pipeline.collapse_ratio) {
            ++scale_segments;  // collapse: the scale chain is cut here
            ++collapses;
          } else {
            r.step_ratio = ratio;
          }
        }
      }
      r.scale_segment = scale_segments;
      // Refinement keyframe candidates: every refine_stride-th keyframe with its image.
      auto img = window_images.find(kf.frame_index);
      if (img != window_images.end() && kf.id % refine_stride == 0) {
        RefineCandidate c;
        c.stamp_ns = kf.stamp_ns;
        c.image = img->second.image;
        c.points = accumulate_non_ground(kf.stamp_ns, T_w_l, &c.ground);
        refine_candidates.push_back(std::move(c));
        if (static_cast<int>(refine_candidates.size()) > cfg.pipeline.max_refine_keyframes) {
          std::vector<RefineCandidate> kept;
          kept.reserve(refine_candidates.capacity());
          for (std::size_t i = 0; i < refine_candidates.size(); i += 2) kept.push_back(std::move(refine_candidates[i]));
          refine_candidates.swap(kept);
          refine_stride *= 2;
        }
      }
      window_images.erase(window_images.begin(), window_images.upper_bound(kf.frame_index));
      r.kf = std::move(kf);
      pending.pop_front();
      ready.push_back(std::move(r));
      ++ready_total;
      if (static_cast<int>(ready.size()) > std::max(cfg.pipeline.max_gp_keyframes, cfg.pipeline.min_keyframes))
        ready.erase(ready.begin());
      if (!final_pass && on_keyframe_ready()) break;  // concluded online
    }
    // Heavy per-scan vectors are only needed around keyframes not yet ready.
    std::int64_t keep_from = samples.empty() ? 0 : samples.back().stamp_ns;
    if (!pending.empty()) keep_from = std::min(keep_from, pending.front().stamp_ns);
    if (!window_images.empty()) keep_from = std::min(keep_from, window_images.begin()->second.stamp_ns);
    keep_from -= 2 * margin + 1'000'000'000LL;
    for (auto& s : samples) {
      if (s.stamp_ns >= keep_from) break;
      if (!s.ground.empty()) std::vector<Eigen::Vector3f>().swap(s.ground);
      if (!s.non_ground.empty()) std::vector<Eigen::Vector3f>().swap(s.non_ground);
    }
    prog.keyframes = static_cast<int>(ready.size());
  }

  // Metric scale of each scale segment: median LiDAR/SfM ratio over >= scale_chord_s chords
  // (gpinit/metric_scale.hpp; needs two steps).
  std::map<int, double> segment_scales() const {
    std::vector<gpinit::ScaleKeyframe> keys(ready.size());
    for (std::size_t i = 0; i < ready.size(); ++i) {
      const ReadyKeyframe& r = ready[i];
      keys[i].key = gpinit::ChordKeyframe{r.kf.stamp_ns, r.scale_segment, r.degenerate_scans == 0};
      keys[i].p_lidar = r.T_world_lidar.translation();
      keys[i].p_camera = r.kf.T_world_camera.translation();
    }
    gpinit::MetricScaleConfig mc;
    mc.chord_s = cfg.pipeline.scale_chord_s;
    mc.min_chord_m = cfg.initial_extrinsic.min_step_m;
    return gpinit::segment_scales(keys, mc);
  }

  std::vector<CameraTrajectoryPose> trajectory() const {
    std::vector<CameraTrajectoryPose> out;
    const auto scale = segment_scales();
    Isometry3 T_c_l = Isometry3::Identity();
    if (result.has_init) {
      T_c_l = result.T_camera_lidar_init;
    } else {
      Mat3 R;  // nominal mount: camera z = LiDAR x, camera x = -LiDAR y
      R << 0, -1, 0, 0, 0, -1, 1, 0, 0;
      T_c_l.linear() = R;
    }
    for (std::size_t i = 0; i < ready.size(); ++i) {
      const ReadyKeyframe& r = ready[i];
      CameraTrajectoryPose p;
      p.stamp_ns = r.kf.stamp_ns;
      p.frame_index = r.kf.frame_index;
      p.segment = r.scale_segment;
      auto s = scale.find(r.scale_segment);
      p.scaled = s != scale.end();
      p.scale = p.scaled ? s->second : 0;
      p.T_segment_camera = r.kf.T_world_camera;
      p.T_world_lidar = r.T_world_lidar;
      if (!out.empty()) {
        const ReadyKeyframe& q = ready[i - 1];
        Isometry3 rel;
        if (p.scaled && q.scale_segment == r.scale_segment) {
          rel = q.kf.T_world_camera.inverse() * r.kf.T_world_camera;
          rel.translation() *= s->second;
        } else {
          rel = T_c_l * (q.T_world_lidar.inverse() * r.T_world_lidar) * T_c_l.inverse();
        }
        p.T_world_camera = out.back().T_world_camera * rel;
      }
      out.push_back(p);
    }
    return out;
  }

  // Builds GP-init keyframes: metric scale per scale segment, camera planes, camera window.
  std::vector<gpinit::GpKeyframe> build_gp_keyframes() {
    const auto scale = segment_scales();
    std::vector<gpinit::GpKeyframe> out;
    gpinit::GroundWindowConfig wc;
    wc.size = cfg.pipeline.window_keyframes;
    wc.up_axis = -Vec3::UnitY();
    wc.min_step = 0.01;
    wc.max_tilt_deg = cfg.camera_ground.max_tilt_deg;
    wc.epsilon = cfg.pipeline.window_max_mean_dot * wc.size;
    wc.max_height_std = 0.15;
    wc.max_normal_std_deg = 3.0;
    wc.max_heading_std_deg = 20.0;
    gpinit::GroundWindow window(wc);
    // Camera path per SfM segment (raw SfM frame and scale: only directions are taken from it).
    std::vector<gpinit::PathPose> path(ready.size());
    for (std::size_t i = 0; i < ready.size(); ++i)
      path[i] = gpinit::PathPose{ready[i].kf.stamp_ns, ready[i].kf.segment, ready[i].kf.T_world_camera};
    int fill = 0;
    bool held = false;
    for (std::size_t i = 0; i < ready.size(); ++i) {
      const ReadyKeyframe& r = ready[i];
      auto sit = scale.find(r.scale_segment);
      if (sit == scale.end()) continue;
      const double s = sit->second;
      gpinit::GpKeyframe g;
      g.stamp_ns = r.kf.stamp_ns;
      g.T_world_lidar = r.T_world_lidar;
      g.lidar_plane_ok = r.lidar_plane_ok;
      g.n_l = r.n_l;
      g.d_l = r.d_l;
      g.lidar_ground = r.lidar_ground;
      g.segment = r.scale_segment;
      g.lidar_step_ok = r.degenerate_scans == 0;
      g.T_world_camera = r.kf.T_world_camera;
      g.T_world_camera.translation() *= s;
      // Motion direction for the plane's motion check: mean over ± ground_motion_half_span_s.
      const Vec3 v = gpinit::mean_motion_direction(path, i, cfg.pipeline.ground_motion_half_span_s);
      std::vector<Vec3> pts;
      pts.reserve(r.kf.points_camera.size());
      for (const auto& p : r.kf.points_camera) pts.push_back(s * p);
      // Ground candidates from the strip the camera drives over next (its own later keyframes).
      if (cfg.ground_corridor.enabled) {
        std::vector<Vec3> ahead;
        const Isometry3 T_i_w = r.kf.T_world_camera.inverse();
        const double reach = cfg.camera_ground.max_depth_m + cfg.ground_corridor.half_width_m;
        for (std::size_t j = i + 1; j < ready.size() && ready[j].kf.segment == r.kf.segment; ++j) {
          const Vec3 c = s * (T_i_w * ready[j].kf.T_world_camera.translation());
          ahead.push_back(c);
          if (c.norm() > reach) break;
        }
        pts = gpinit::corridor_points(pts, ahead, v, -Vec3::UnitY(), cfg.ground_corridor);
      }
      gpinit::CameraGroundConfig cg = cfg.camera_ground;
      cg.seed = cfg.camera_ground.seed + static_cast<std::uint32_t>(r.kf.id);
      const gpinit::CameraGroundPlane plane = gpinit::fit_camera_ground(pts, v, cg);
      g.camera_plane_ok = plane.valid;
      g.n_c = plane.normal;
      g.d_c = plane.d;
      g.camera_ground = plane.inlier_points;
      g.camera_candidates = plane.candidates;
      g.camera_plane_why = plane.why;
      gpinit::GroundSample gs;
      gs.stamp_ns = g.stamp_ns;
      gs.R_world_sensor = g.T_world_camera.linear();
      gs.p_world_sensor = g.T_world_camera.translation();
      gs.has_ground = plane.valid;
      gs.normal = plane.normal;
      gs.offset = plane.d;
      const auto& st = window.add(gs);
      held = held || st.holding;
      fill = st.valid_samples;
      out.push_back(std::move(g));
    }
    prog.camera_window_fill = fill;
    camera_window_held = held;
    return out;
  }
  bool camera_window_held = false;
  std::vector<gpinit::GpKeyframe> gp_keyframes;

  // Reason when GP-init cannot run or fails, from what the data showed.
  void explain_failure(ReasonCode fallback_code, const std::string& fallback) {
    result.status = CalibrationStatus::kNotConverged;
    if (prog.scans == 0 || prog.frames == 0) {
      result.reason_code = ReasonCode::kNotEnoughData;
      result.reason = prog.scans == 0 ? "no LiDAR scans" : "no camera frames";
    } else if (lidar_travel < cfg.pipeline.min_travel_m) {
      if (lidar_rotation > cfg.pipeline.pure_rotation_rad) {
        result.reason_code = ReasonCode::kPureRotation;
        result.reason = "the robot turned (" + std::to_string(geometry::rad2deg(lidar_rotation)) +
                        " deg) without travelling (" + std::to_string(lidar_travel) + " m): no translation";
      } else {
        result.reason_code = ReasonCode::kNoMotion;
        result.reason = "standing still: the LiDAR travelled " + std::to_string(lidar_travel) + " m";
      }
    } else {
      result.reason_code = fallback_code;
      result.reason = fallback;
    }
  }

  void run_gpinit() {
    ready_at_last_run = ready_total;
    stamp_at_last_run = ready.empty() ? 0 : ready.back().kf.stamp_ns;
    gp_keyframes = build_gp_keyframes();
    const auto& kfs = gp_keyframes;
    int planes = 0;
    for (const auto& k : kfs) planes += k.camera_plane_ok ? 1 : 0;
    result.camera_frames_used = static_cast<int>(kfs.size());
    result.lidar_frames_used = prog.scans;
    result.quality["camera_keyframes"] = static_cast<double>(kfs.size());
    result.quality["camera_planes"] = planes;
    result.quality["sfm_segments"] = sfm->segment() + 1;
    result.quality["sfm_collapses"] = collapses;
    // Travel up to the newest keyframe GP-init uses, not of every sample received so far: the same
    // decision in the daemon (LiDAR ahead or behind) as offline.
    const double travel = ready.empty() ? lidar_travel : travel_at(ready.back().kf.stamp_ns);
    result.quality["lidar_travel_m"] = travel;
    result.quality["lidar_rotation_deg"] = geometry::rad2deg(lidar_rotation);
    // Keyframe steps left out because the LiDAR odometry was degenerate along their travel.
    int steps = 0, degenerate_steps = 0;
    for (std::size_t i = 1; i < ready.size(); ++i) {
      if (ready[i].kf.segment != ready[i - 1].kf.segment) continue;
      ++steps;
      if (ready[i].degenerate_scans > 0) ++degenerate_steps;
    }
    result.quality["lidar_degenerate_steps"] = degenerate_steps;
    const std::string degenerate_note =
        degenerate_steps == 0 ? std::string()
                              : "; " + std::to_string(degenerate_steps) + " of " + std::to_string(steps) +
                                    " keyframe steps not used for the scale or the motion (LiDAR odometry "
                                    "degenerate along the travel)";
    if (travel < cfg.pipeline.min_travel_m || static_cast<int>(kfs.size()) < cfg.pipeline.min_keyframes) {
      have_gp = false;
      explain_failure(degenerate_steps > 0 ? ReasonCode::kDegenerateDirection : ReasonCode::kNotEnoughData,
                      "only " + std::to_string(kfs.size()) + " scaled camera keyframes (need " +
                          std::to_string(cfg.pipeline.min_keyframes) + ")" + degenerate_note);
      return;
    }
    gp = gpinit::solve_initial_extrinsic(kfs, cfg.initial_extrinsic);
    for (const auto& [k, v] : gp.quality) result.quality[k] = v;
    gp.reason += degenerate_note;
    if (!gp.ok) {
      have_gp = false;
      explain_failure(gp.reason_code, gp.reason);
      return;
    }
    have_gp = true;
    result.has_init = true;
    result.T_camera_lidar_init = gp.T_camera_lidar;
    result.T_camera_lidar = gp.T_camera_lidar;
    result.sigma = gp.sigma;
    // GP-init's sigma stays in the result after a converged refinement replaces `sigma`.
    for (std::size_t i = 0; i < 6; ++i) result.quality["gpinit_sigma_" + std::to_string(i)] = gp.sigma[i];
    result.translation_source = gp.translation_source;
    result.stage = "gp-init";
    // GP-init's own gates.
    const auto& gc = cfg.gpinit_gates;
    std::string bad;
    const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    std::string by_motion;  // axes within the sigma gate whose lever arm comes from the motion rows
    for (int i = 0; i < 3; ++i) {
      const std::string& src = gp.translation_source[i];
      const bool motion = src.find("motion") != std::string::npos || src.find("hand-eye") != std::string::npos;
      if (gp.sigma[i] > gc.max_sigma_translation_m)
        bad += std::string(bad.empty() ? "" : ", ") + names[i];
      else if (motion && !gc.motion_translation_converges)
        by_motion += std::string(by_motion.empty() ? "" : ", ") + names[i];
    }
    // Rotation: the axis about the ground normal is the motion-direction (yaw-like) one.
    const Vec3 up_c = gp.T_camera_lidar.linear() * Vec3::UnitZ();
    for (int i = 3; i < 6; ++i) {
      const bool about_normal = std::abs(up_c(i - 3)) > 0.7;
      const double lim = about_normal ? gc.max_sigma_yaw_rad : gc.max_sigma_roll_pitch_rad;
      if (gp.sigma[i] > lim) bad += std::string(bad.empty() ? "" : ", ") + names[i];
    }
    if (bad.empty() && by_motion.empty()) {
      result.status = CalibrationStatus::kConverged;
      result.reason_code = ReasonCode::kNone;
      result.reason = gp.reason + "; all GP-init gates pass";
    } else {
      result.status = CalibrationStatus::kNotConverged;
      result.reason_code = ReasonCode::kHighUncertainty;
      result.reason = gp.reason;
      if (!bad.empty())
        result.reason += "; sigma too large on " + bad +
                         (gp.turns_used == 0 ? " (no turns: the horizontal lever arm is not observable from "
                                               "ground and straight motion; refinement must find it)"
                                             : "");
      if (!by_motion.empty())
        result.reason += "; lever arm on " + by_motion + " from the motion rows (LiDAR odometry), left to refinement";
    }
  }

  // ---- REFINEMENT HOOK (F edits inside this function only) --------------------------------
  // Called after a successful GP-init when stop_after == "refine". Keyframes: images with the
  // non-ground LiDAR points accumulated over ±refine_accumulate_s with odometry, in the LiDAR
  // frame at the image time. The GP-init result stays in result.T_camera_lidar_init.
  void run_refinement() {
    // The candidates' point clouds are moved into the keyframes for the refinement and back after it
    // (copies were ~20 MB of the peak on KITTI). Reserved: RefineKeyframe's move is not noexcept
    // (cv::Mat), so a growing vector would copy every keyframe's clouds.
    std::vector<refine::RefineKeyframe> kfs;
    kfs.reserve(refine_candidates.size());
    for (auto& c : refine_candidates) {
      refine::RefineKeyframe k;
      k.image = c.image;
      k.points = std::move(c.points);
      k.ground = std::move(c.ground);
      k.stamp_ns = c.stamp_ns;
      // The LiDAR's motion at the image time: the refiner estimates the LiDAR-camera time offset.
      k.has_motion = lidar_velocity(c.stamp_ns, &k.velocity) && lidar_angular_velocity(c.stamp_ns, &k.angular_velocity);
      kfs.push_back(std::move(k));
    }
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    refine::RefineConfig rc = cfg.refine;
    if (!(rc.occlusion.ring_step_rad > 0)) rc.occlusion.ring_step_rad = line_spacing_rad;
    const refine::RefineResult r = refine::refine_extrinsic(rc, intrinsics, kfs, result.T_camera_lidar_init, gp.sigma);
    for (std::size_t i = 0; i < kfs.size(); ++i) {
      refine_candidates[i].points = std::move(kfs[i].points);
      refine_candidates[i].ground = std::move(kfs[i].ground);
    }
    result.timings_s["refine"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result.timings_s["refine_cpu"] = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;  // process CPU
    refine::apply_to_result(r, result);
    result.quality["refine_line_spacing_deg"] = geometry::rad2deg(rc.occlusion.ring_step_rad);
    result.stage = "refine";
    prog.residual_px = r.figures.residual_px;
    if (result.status == CalibrationStatus::kConverged) check_ground_agreement();
    // With the time offset estimated, its confound with the translation is inside the refined
    // sigma (the marginal over dt); otherwise the translation sigma gets the fixed bound.
    if (result.status == CalibrationStatus::kConverged && !r.time_offset_estimated) check_time_offset_confound();
  }

  // A converged refinement must agree with GP-init on what the ground measures: the camera's height
  // above it and its tilt against the normal (refine/ground_agreement.hpp). Otherwise the edges and
  // the ground disagree, and the reported extrinsic stays GP-init's.
  void check_ground_agreement() {
    const Vec3 n_lidar = gp.T_ground_lidar.linear().row(2).transpose();  // ground z axis in the LiDAR frame
    const refine::GroundAgreement g = refine::ground_agreement(result.T_camera_lidar_init, result.T_camera_lidar, n_lidar);
    result.quality["refine_ground_height_disagreement_m"] = g.height_m;
    result.quality["refine_ground_tilt_disagreement_deg"] = geometry::rad2deg(g.tilt_rad);
    const auto& gates = cfg.refine.gates;
    if (std::abs(g.height_m) <= gates.max_ground_height_disagreement_m && g.tilt_rad <= gates.max_ground_tilt_disagreement_rad)
      return;
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "edge refinement not converged: the edges and the ground disagree: the refined camera is %.1f cm "
                  "%s and tilted %.2f deg against the ground compared with GP-init (bounds %.1f cm, %.2f deg)",
                  100 * std::abs(g.height_m), g.height_m >= 0 ? "higher" : "lower", geometry::rad2deg(g.tilt_rad),
                  100 * gates.max_ground_height_disagreement_m, geometry::rad2deg(gates.max_ground_tilt_disagreement_rad));
    unconfirm_refinement(ReasonCode::kSubsetDisagreement, buf);
  }

  // The interval [a, b] of odometry around t for a motion estimate: +-50 ms, clipped to the LiDAR's
  // time span (keyframes near either end), at least 20 ms long.
  bool motion_interval(std::int64_t t, std::int64_t* a, std::int64_t* b) const {
    constexpr std::int64_t kHalf = 50'000'000, kMin = 20'000'000;
    if (samples.empty()) return false;
    *a = std::max(t - kHalf, samples.front().stamp_ns);
    *b = std::min(t + kHalf, samples.back().stamp_ns);
    return *b - *a >= kMin && t >= *a && t <= *b;
  }
  // LiDAR velocity at t in the LiDAR frame at t (difference over motion_interval of odometry).
  bool lidar_velocity(std::int64_t t, Vec3* v) const {
    std::int64_t ta, tb;
    Isometry3 A, B, C;
    std::size_t n;
    if (!motion_interval(t, &ta, &tb) || !lidar_pose(ta, &A, &n) || !lidar_pose(tb, &B, &n) || !lidar_pose(t, &C, &n))
      return false;
    *v = C.linear().transpose() * (B.translation() - A.translation()) / (1e-9 * static_cast<double>(tb - ta));
    return true;
  }
  // LiDAR angular velocity at t in the LiDAR frame (same interval).
  bool lidar_angular_velocity(std::int64_t t, Vec3* w) const {
    std::int64_t ta, tb;
    Isometry3 A, B;
    std::size_t n;
    if (!motion_interval(t, &ta, &tb) || !lidar_pose(ta, &A, &n) || !lidar_pose(tb, &B, &n)) return false;
    *w = geometry::so3_log(A.linear().transpose() * B.linear()) / (1e-9 * static_cast<double>(tb - ta));
    return true;
  }

  // A converged refinement whose translation is bounded by the time-offset confound (speed x
  // time_offset_sigma_s) beyond the gate is not converged: edges cannot tell a lever arm from a time
  // offset along the direction of travel.
  void check_time_offset_confound() {
    std::vector<Vec3> v_camera;
    for (const auto& c : refine_candidates) {
      Vec3 v;
      if (lidar_velocity(c.stamp_ns, &v)) v_camera.push_back(result.T_camera_lidar.linear() * v);
    }
    const auto s_t = refine::time_offset_translation_sigma(v_camera, cfg.refine.time_offset_sigma_s);
    const char* axes[3] = {"x", "y", "z"};
    std::string bad;
    for (int i = 0; i < 3; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      result.quality[std::string("time_offset_sigma_") + axes[i] + "_m"] = s_t[k];
      result.sigma[k] = std::hypot(result.sigma[k], s_t[k]);
      if (result.sigma[k] > cfg.refine.gates.max_sigma_translation_m)
        bad += std::string(bad.empty() ? "" : ", ") + axes[i] + " " + std::to_string(100 * result.sigma[k]) + " cm";
    }
    if (bad.empty()) return;
    unconfirm_refinement(ReasonCode::kDegenerateDirection,
                         "edge refinement not converged: translation confounded with the LiDAR-camera time offset (+-" +
                             std::to_string(1000 * cfg.refine.time_offset_sigma_s) + " ms at the rig's speed): sigma " +
                             bad);
  }

  // A converged refinement that a later check rejects: not converged, and the reported extrinsic goes
  // back to GP-init's, as for any unconfirmed refinement.
  void unconfirm_refinement(ReasonCode code, const std::string& reason) {
    result.status = CalibrationStatus::kNotConverged;
    result.reason_code = code;
    result.reason = reason;
    result.T_camera_lidar = result.T_camera_lidar_init;
    result.sigma = gp.sigma;
    result.translation_source = gp.translation_source;
  }
  // ---- END REFINEMENT HOOK -----------------------------------------------------------------

  bool stop_after_gpinit() const { return std::string(cfg.stop_after) == "gp-init"; }

  // Online: GP-init holds and enough refinement keyframes are held (see CalibratorPipelineConfig).
  bool ready_to_conclude_online() const {
    return cfg.pipeline.conclude_online && have_gp && camera_window_held && !stop_after_gpinit() &&
           static_cast<int>(refine_candidates.size()) >= cfg.pipeline.online_refine_keyframes &&
           !ready.empty() && travel_at(ready.back().kf.stamp_ns) >= cfg.pipeline.online_min_travel_m;
  }

  void conclude() {
    if (have_gp && !stop_after_gpinit()) {
      state = CalibratorState::kRefining;
      run_refinement();
    }
    state = concluded_state(result.status);
    prog.phase = to_string(state);
    done = true;
  }

  // Everything that is decided while data streams in (GP-init reruns, the online conclusion) is
  // decided here, once per keyframe as it becomes ready, from the keyframes ready so far: the same
  // data gives the same decisions whether step() runs after every input (offline) or after a batch
  // of them (the daemon's calibration thread). Returns true when the calibration concluded.
  bool on_keyframe_ready() {
    const int n = static_cast<int>(ready.size());
    if (n >= cfg.pipeline.min_keyframes && state != CalibratorState::kRefining)
      state = CalibratorState::kWaitingForAlignment;
    const bool rerun_due =
        ready_total - ready_at_last_run >= cfg.pipeline.rerun_every_keyframes &&
        (stamp_at_last_run == 0 ||
         static_cast<double>(ready.back().kf.stamp_ns - stamp_at_last_run) >= cfg.pipeline.rerun_every_s * 1e9);
    if (n >= cfg.pipeline.min_keyframes && rerun_due && state == CalibratorState::kWaitingForAlignment) {
      run_gpinit();
      if (have_gp && camera_window_held && result.status == CalibrationStatus::kConverged) {
        if (stop_after_gpinit()) {
          state = CalibratorState::kConverged;
          done = true;
          return true;
        }
        state = CalibratorState::kRefining;
      }
    }
    if (ready_to_conclude_online()) {
      conclude();
      return true;
    }
    return false;
  }

  void step() {
    if (done) return;
    for (auto& kf : sfm->take_finalized()) pending.push_back(std::move(kf));
    move_pending_to_ready(false);
    prog.phase = to_string(state);
  }

  CalibrationResult finish() {
    if (done) return result;
    for (auto& kf : sfm->take_finalized()) pending.push_back(std::move(kf));
    sfm->flush();
    for (auto& kf : sfm->take_finalized()) pending.push_back(std::move(kf));
    move_pending_to_ready(true);
    run_gpinit();
    conclude();
    return result;
  }
};

Calibrator::Calibrator(const CalibratorConfig& config, const CameraIntrinsics& intrinsics)
    : impl_(std::make_unique<Impl>(config, intrinsics)) {}
Calibrator::~Calibrator() = default;

void Calibrator::add_scan(const LidarScan& scan) {
  if (impl_->done) return;
  impl_->touch();
  if (!impl_->lidar) impl_->lidar = std::make_unique<gpinit::LidarFrontend>(impl_->cfg.lidar);
  const gpinit::LidarFrameResult& r = impl_->lidar->process(scan);
  impl_->add_sample(make_lidar_sample(*impl_->lidar, r, impl_->cfg.pipeline));
}

void Calibrator::add_lidar_sample(const LidarGroundSample& sample) {
  if (impl_->done) return;
  impl_->touch();
  impl_->add_sample(sample);
}

void Calibrator::add_frame(const CameraFrame& frame) {
  if (impl_->done) return;
  impl_->touch();
  cv::Mat gray;
  if (frame.image.channels() == 3) cv::cvtColor(frame.image, gray, cv::COLOR_BGR2GRAY);
  else if (frame.image.channels() == 4) cv::cvtColor(frame.image, gray, cv::COLOR_BGRA2GRAY);
  else gray = frame.image;
  ++impl_->prog.frames;
  if (!impl_->sfm->process(frame.stamp_ns, frame.index, gray)) return;
  // Keyframe images wait for the refinement, which only detects edges in them: kept gray with the
  // edge detector's own conversion (its segments are those of the colour image; a third of the memory).
  cv::Mat kept;
  if (frame.image.channels() == 1) {
    kept = frame.image.clone();
  } else {
    kept.create(frame.image.rows, frame.image.cols, CV_8UC1);
    refine::elsed_gray(frame.image, kept);
  }
  impl_->window_images[frame.index] = Impl::KeyframeImage{frame.stamp_ns, kept};
}

void Calibrator::step() { impl_->step(); }
CalibrationResult Calibrator::finish() { return impl_->finish(); }
void Calibrator::reset() { impl_->reset(); }
CalibratorState Calibrator::state() const { return impl_->state; }
CalibratorProgress Calibrator::progress() const { return impl_->prog; }
const CalibrationResult& Calibrator::result() const { return impl_->result; }
std::vector<CameraTrajectoryPose> Calibrator::camera_trajectory() const { return impl_->trajectory(); }
const std::vector<gpinit::GpKeyframe>& Calibrator::gp_keyframes() const { return impl_->gp_keyframes; }

}  // namespace galibr
