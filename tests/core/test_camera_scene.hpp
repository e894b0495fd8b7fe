#pragma once
// Synthetic camera scenes for E's tests: a textured ground plane (world z = 0, z up) with
// optional textured walls, rendered by ray casting into a pinhole camera, and a rig moving over
// it with exact LiDAR ground samples. Test-only helper (header, no main).
#include "core/geometry/se3.hpp"
#include "core/pipeline/calibrator.hpp"
#include "core/types.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

namespace galibr::test_scene {

inline cv::Mat make_texture(unsigned seed, int size = 1024) {
  cv::Mat noise(size, size, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::Mat a, b;
  cv::GaussianBlur(noise, a, cv::Size(0, 0), 2.0);
  cv::GaussianBlur(noise, b, cv::Size(0, 0), 8.0);
  cv::Mat t = a + 0.7 * b;
  cv::normalize(t, t, 0, 255, cv::NORM_MINMAX);
  cv::Mat out;
  t.convertTo(out, CV_8U);
  return out;
}

// A textured plane: points p with normal.dot(p) = offset; u/v axes span texture metres.
struct TexturedPlane {
  Vec3 normal, u_axis, v_axis;
  double offset = 0;
  double px_per_m = 100;
};

struct Scene {
  std::vector<TexturedPlane> planes;
  cv::Mat texture;
  bool ground = true;
  static Scene ground_only(unsigned seed = 7) {
    Scene s;
    s.texture = make_texture(seed);
    s.planes.push_back({Vec3::UnitZ(), Vec3::UnitX(), Vec3::UnitY(), 0.0, 100});
    return s;
  }
  void add_front_wall(double x) { planes.push_back({Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), x, 60}); }
  void add_side_wall(double y) { planes.push_back({Vec3::UnitY(), Vec3::UnitX(), Vec3::UnitZ(), y, 60}); }
};

inline cv::Mat render(const Scene& scene, const CameraIntrinsics& K, const Isometry3& T_world_camera) {
  cv::Mat mx(K.height, K.width, CV_32F), my(K.height, K.width, CV_32F);
  const Mat3 R = T_world_camera.linear();
  const Vec3 o = T_world_camera.translation();
  const int tw = scene.texture.cols;
  for (int v = 0; v < K.height; ++v) {
    float* px = mx.ptr<float>(v);
    float* py = my.ptr<float>(v);
    for (int u = 0; u < K.width; ++u) {
      const Vec3 d = R * Vec3((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
      double best = std::numeric_limits<double>::infinity();
      double tu = -1, tv = -1;
      for (const auto& p : scene.planes) {
        const double den = p.normal.dot(d);
        if (std::abs(den) < 1e-9) continue;
        const double t = (p.offset - p.normal.dot(o)) / den;
        if (t <= 0.05 || t >= best || t > 80) continue;
        const Vec3 x = o + t * d;
        best = t;
        tu = x.dot(p.u_axis) * p.px_per_m;
        tv = x.dot(p.v_axis) * p.px_per_m;
      }
      if (!std::isfinite(best)) { px[u] = -1e6f; py[u] = -1e6f; continue; }
      px[u] = static_cast<float>(std::fmod(std::fmod(tu, tw) + tw, tw));
      py[u] = static_cast<float>(std::fmod(std::fmod(tv, tw) + tw, tw));
    }
  }
  cv::Mat out;
  cv::remap(scene.texture, out, mx, my, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(128));
  return out;
}

inline CameraIntrinsics vga() {
  CameraIntrinsics K;
  K.width = 640;
  K.height = 480;
  K.fx = K.fy = 500;
  K.cx = 319.5;
  K.cy = 239.5;
  return K;
}

// Rig: LiDAR (x fwd, y left, z up) and camera related by T_camera_lidar.
inline Isometry3 rig_T_camera_lidar(double roll_deg, double pitch_deg, double yaw_deg, const Vec3& t_l_c) {
  Mat3 R_l_c0;  // nominal: camera z = LiDAR x, camera x = -LiDAR y, camera y = -LiDAR z
  R_l_c0.col(0) = -Vec3::UnitY();
  R_l_c0.col(1) = -Vec3::UnitZ();
  R_l_c0.col(2) = Vec3::UnitX();
  const Mat3 tilt = geometry::rpy_to_rotation(
      Vec3(geometry::deg2rad(roll_deg), geometry::deg2rad(pitch_deg), geometry::deg2rad(yaw_deg)));
  Isometry3 T_l_c = Isometry3::Identity();
  T_l_c.linear() = tilt * R_l_c0;  // tilt expressed in the LiDAR frame
  T_l_c.translation() = t_l_c;
  return T_l_c.inverse();
}

// A straight street: ground, walls 7 m either side, a front wall at 60 m; and the rig the calibrator
// tests drive through it (camera tilted 1.5/-2/1 deg, lever arm 25/6/-30 cm).
inline Scene street_scene() {
  Scene s = Scene::ground_only(11);
  s.add_side_wall(7.0);
  s.add_side_wall(-7.0);
  s.add_front_wall(60.0);
  return s;
}
inline const Isometry3 kStreetRig = rig_T_camera_lidar(1.5, -2.0, 1.0, Vec3(0.25, 0.06, -0.3));

// Exact LiDAR ground sample over the world ground z = 0.
inline LidarGroundSample lidar_sample(std::int64_t stamp, const Isometry3& T_world_lidar, bool ground = true) {
  LidarGroundSample s;
  s.stamp_ns = stamp;
  s.T_world_lidar = T_world_lidar;
  s.plane_ok = ground;
  const Isometry3 T_l_w = T_world_lidar.inverse();
  s.normal = T_l_w.linear() * Vec3::UnitZ();
  s.d = T_world_lidar.translation().z();
  if (ground) {
    const Vec3 c = T_world_lidar.translation();
    for (double x = -20; x <= 30; x += 0.5)
      for (double y = -15; y <= 15; y += 0.5)
        s.ground.push_back((T_l_w * Vec3(c.x() + x, c.y() + y, 0.0)).cast<float>());
  }
  return s;
}

// Feeds a calibrator with a rig moving along `pose(t)` (T_world_lidar at time t in s):
// camera at `cam_hz`, LiDAR at `lidar_hz` with an offset between the two clocks. `lidar_fault`, when
// given, may alter each LiDAR sample (at its time t) before it is fed: the odometry's errors.
inline void drive(Calibrator& cal, const Scene& scene, const CameraIntrinsics& K, const Isometry3& T_camera_lidar,
                  const std::function<Isometry3(double)>& pose, double duration_s, double cam_hz = 30,
                  double lidar_hz = 10, double lidar_offset_s = 0.013,
                  const std::function<void(double, LidarGroundSample&)>& lidar_fault = {}) {
  const Isometry3 T_l_c = T_camera_lidar.inverse();
  int ci = 0, li = 0;
  while (true) {
    const double tc = ci / cam_hz, tl = lidar_offset_s + li / lidar_hz;
    if (tc > duration_s && tl > duration_s) break;
    if (tl <= tc) {
      LidarGroundSample ls = lidar_sample(static_cast<std::int64_t>(tl * 1e9), pose(tl), scene.ground);
      if (lidar_fault) lidar_fault(tl, ls);
      cal.add_lidar_sample(ls);
      ++li;
    } else {
      CameraFrame f;
      f.stamp_ns = static_cast<std::int64_t>(tc * 1e9);
      f.index = static_cast<std::uint32_t>(ci);
      f.image = render(scene, K, pose(tc) * T_l_c);
      cal.add_frame(f);
      ++ci;
    }
    cal.step();
  }
}

inline Isometry3 pose_at(double x, double y, double z, double yaw, double pitch = 0, double roll = 0) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = geometry::rpy_to_rotation(Vec3(roll, pitch, yaw));
  T.translation() = Vec3(x, y, z);
  return T;
}

}  // namespace galibr::test_scene
