#pragma once
// Test-side builders of refinement keyframes from real-looking data: a simulated sequence rendered
// in-process (core/sim) and the shared KITTI drive. They play the role of the calibrator's LiDAR
// stage: per scan, TRAVEL ground segmentation (core/lidar) on the raw points; non-ground points of
// the scans within +-`half_window` of a keyframe image are motion-compensated per point with a pose
// source (the simulator's trajectory, optionally with an odometry-like drift added, or a reference
// LiDAR trajectory for KITTI) and expressed in the LiDAR frame at the image time. Ground points are
// kept too (they occupy depth in the camera view). The refiner only ever sees these keyframes and a
// start extrinsic; the truth is used here to build the start (truth perturbed) and to judge.
#include "core/geometry/se3.hpp"
#include "core/lidar/travel_ground.hpp"
#include "core/refine/edge_refiner.hpp"
#include "core/sim/camera.hpp"
#include "core/sim/lidar.hpp"
#include "core/sim/presets.hpp"
#include "core/sim/scenario.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <vector>

namespace galibr::test {

// Pose of the LiDAR at time t (ns) in some world frame.
using PoseAt = std::function<Isometry3(std::int64_t)>;

struct RawScan {
  std::int64_t stamp_ns = 0;
  std::vector<Eigen::Vector3f> points;  // LiDAR frame at each point's own time
  std::vector<std::int64_t> times_ns;   // per point, absolute
};

inline Isometry3 interpolate_pose(const Isometry3& a, const Isometry3& b, double u) {
  Isometry3 T = Isometry3::Identity();
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  T.linear() = qa.slerp(u, qb).toRotationMatrix();
  T.translation() = (1 - u) * a.translation() + u * b.translation();
  return T;
}

// Non-ground / ground split of every scan, then accumulation around each keyframe image.
struct KeyframeBuilder {
  double half_window_s = 0.15;
  int max_points_per_scan = 30000;
  int max_ground_per_scan = 6000;
  lidar::TravelGroundSegmenter travel;

  struct Labelled {
    std::int64_t stamp_ns = 0;
    std::vector<Eigen::Vector3f> non_ground, ground;
    std::vector<std::int64_t> t_non_ground, t_ground;
  };
  std::vector<Labelled> scans;

  void add_scan(const RawScan& s) {
    Labelled L;
    L.stamp_ns = s.stamp_ns;
    travel.segment(s.points.data(), s.points.size());
    const auto& lab = travel.labels();
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      if (lab[i] == lidar::PointLabel::kNonGround) {
        L.non_ground.push_back(s.points[i]);
        L.t_non_ground.push_back(s.times_ns[i]);
      } else if (lab[i] == lidar::PointLabel::kGround) {
        L.ground.push_back(s.points[i]);
        L.t_ground.push_back(s.times_ns[i]);
      }
    }
    subsample(L.non_ground, L.t_non_ground, static_cast<std::size_t>(max_points_per_scan));
    subsample(L.ground, L.t_ground, static_cast<std::size_t>(max_ground_per_scan));
    scans.push_back(std::move(L));
  }

  refine::RefineKeyframe keyframe(const cv::Mat& image, std::int64_t image_ns, const PoseAt& pose) const {
    refine::RefineKeyframe kf;
    if (image.channels() == 3) cv::cvtColor(image, kf.image, cv::COLOR_BGR2GRAY);
    else kf.image = image;
    kf.stamp_ns = image_ns;
    const Isometry3 T_kf_w = pose(image_ns).inverse();
    const std::int64_t half = static_cast<std::int64_t>(half_window_s * 1e9);
    for (const auto& s : scans) {
      if (s.stamp_ns < image_ns - half - 200'000'000 || s.stamp_ns > image_ns + half) continue;
      auto add = [&](const std::vector<Eigen::Vector3f>& pts, const std::vector<std::int64_t>& ts,
                     std::vector<Eigen::Vector3f>& out) {
        // Poses per 1/64 of the sweep are enough (interpolated between).
        std::int64_t cached_t = -1;
        Eigen::Isometry3f T;
        for (std::size_t i = 0; i < pts.size(); ++i) {
          if (ts[i] < image_ns - half || ts[i] > image_ns + half) continue;
          const std::int64_t tq = ts[i] / 1'500'000 * 1'500'000;
          if (tq != cached_t) {
            T = (T_kf_w * pose(tq)).cast<float>();
            cached_t = tq;
          }
          out.push_back(T * pts[i]);
        }
      };
      add(s.non_ground, s.t_non_ground, kf.points);
      add(s.ground, s.t_ground, kf.ground);
    }
    return kf;
  }

 private:
  template <class A, class B>
  static void subsample(A& a, B& b, std::size_t cap) {
    if (a.size() <= cap) return;
    const double stride = static_cast<double>(a.size()) / cap;
    A a2;
    B b2;
    for (double x = 0; static_cast<std::size_t>(x) < a.size(); x += stride) {
      a2.push_back(a[static_cast<std::size_t>(x)]);
      b2.push_back(b[static_cast<std::size_t>(x)]);
    }
    a.swap(a2);
    b.swap(b2);
  }
};

inline RawScan sim_raw_scan(const sim::Scenario& s, std::size_t k) {
  const sim::SimScan scan = sim::simulate_scan(s.world, s.trajectory, s.rays, s.preset.lidar_noise, s.preset.style,
                                               s.scan_stamps_ns[k], s.t0_ns, s.scan_seed(k));
  RawScan out;
  out.stamp_ns = scan.stamp_ns;
  for (int m = 0; m < scan.columns; ++m)
    for (int u = 0; u < scan.rows; ++u) {
      const std::uint32_t r = scan.range_mm[s.rays.index(u, m)];
      if (r == 0) continue;
      out.points.push_back(sim::lidar_point(s.rays, u, m, r).cast<float>());
      out.times_ns.push_back(scan.stamp_ns + s.rays.column_offset_ns(m));
    }
  return out;
}

// Odometry-like pose source for a scenario: the true LiDAR trajectory with a slowly growing drift
// (translation drift_per_s m/s and rotation rot_drift_per_s rad/s about a fixed random axis).
inline PoseAt sim_odometry(const sim::Scenario& s, double drift_per_s, double rot_drift_per_s, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  const Vec3 dv = Vec3(n(rng), n(rng), n(rng)).normalized() * drift_per_s;
  const Vec3 dw = Vec3(n(rng), n(rng), n(rng)).normalized() * rot_drift_per_s;
  const sim::Scenario* sp = &s;
  return [sp, dv, dw](std::int64_t t) {
    const double tt = sp->seconds(t);
    Isometry3 D = Isometry3::Identity();
    D.linear() = geometry::so3_exp(dw * tt);
    D.translation() = dv * tt;
    return sp->T_world_lidar(t) * D;
  };
}

struct SimKeyframes {
  std::unique_ptr<sim::Scenario> scenario;
  std::vector<refine::RefineKeyframe> keyframes;
};

// `keyframes` images, one every `stride` scans starting at scan `first`, each with the scans around it.
inline SimKeyframes sim_keyframes(const std::string& preset, std::uint64_t seed, int keyframes, int stride,
                                  double half_window_s = 0.15, int first = 2) {
  SimKeyframes out;
  const int frames = first + (keyframes - 1) * stride + 3;
  out.scenario = sim::make_scenario(sim::make_preset(preset), seed, frames);
  const sim::Scenario& s = *out.scenario;
  const PoseAt pose = sim_odometry(s, 0.01, geometry::deg2rad(0.05), static_cast<unsigned>(seed));
  const int reach = static_cast<int>(std::ceil(half_window_s * s.preset.lidar_rate_hz)) + 1;
  for (int k = 0; k < keyframes; ++k) {
    const int c = first + k * stride;
    KeyframeBuilder b;
    b.half_window_s = half_window_s;
    for (int j = std::max(0, c - reach); j <= std::min(static_cast<int>(s.scan_stamps_ns.size()) - 1, c + reach); ++j)
      b.add_scan(sim_raw_scan(s, static_cast<std::size_t>(j)));
    const std::int64_t t_img = s.image_stamps_ns[static_cast<std::size_t>(c)];
    const cv::Mat image = sim::render(s.world, s.preset.style, s.camera, s.sim_T_camera(t_img),
                                      s.image_seed(static_cast<std::size_t>(c)));
    out.keyframes.push_back(b.keyframe(image, t_img, pose));
  }
  return out;
}

// A start extrinsic a GP-init-sized error away from `T`: rotation of `deg` degrees and translation of
// `m` metres, in random directions.
inline Isometry3 perturbed_start(const Isometry3& T, double deg, double m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  Isometry3 D = Isometry3::Identity();
  D.linear() = geometry::so3_exp(Vec3(n(rng), n(rng), n(rng)).normalized() * geometry::deg2rad(deg));
  D.translation() = Vec3(n(rng), n(rng), n(rng)).normalized() * m;
  return D * T;
}

}  // namespace galibr::test
