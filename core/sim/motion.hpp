#pragma once
// Continuous-time motion of the robot: a planar path (speed and yaw-rate as smooth functions of
// time, integrated once into a fine table and read back with cubic Hermite interpolation), laid
// onto the terrain through a footprint (four feet / wheels), plus gait-induced roll, pitch and
// height bobbing. pose(t) is defined for every t, so every LiDAR column and every camera frame
// samples the one trajectory exactly.
#include "core/sim/terrain.hpp"
#include "core/types.hpp"

#include <cstdint>
#include <vector>

namespace galibr::sim {

struct MotionConfig {
  double speed = 0.8;               // m/s (mean)
  double speed_variation = 0.15;    // relative amplitude
  double speed_period = 7.0;        // s
  double yaw_rate_amplitude = 0.3;  // rad/s, sum of two sines of this amplitude each (scaled)
  double yaw_period_min = 5.0, yaw_period_max = 12.0;  // s
  // Footprint laid on the terrain (m): distance between front and back feet/axles, left-right.
  double footprint_length = 0.6, footprint_width = 0.35;
  double sensor_height = 0.55;  // LiDAR origin above the footprint's mean ground height (m)
  // LiDAR mount on the body (rad): 0 = level; pitch > 0 tilts it nose-down (about the body's y axis),
  // roll > 0 right side down (about x). The camera's mount is drawn relative to the body.
  double lidar_pitch = 0.0, lidar_roll = 0.0;
  // Gait (quadruped); zero for a car.
  double gait_frequency = 2.0;      // Hz
  double gait_roll_amplitude = 0.035;   // rad
  double gait_pitch_amplitude = 0.025;  // rad
  double gait_bob_amplitude = 0.015;    // m (at twice the gait frequency)
  // Car body roll per lateral acceleration (rad per m/s^2).
  double roll_per_lateral_accel = 0.0;
};

// R_body_lidar of the LiDAR mount above (Ry(pitch)·Rx(roll)).
Mat3 lidar_mount_rotation(const MotionConfig& config);

// Planar path: x, y, yaw over time (t in seconds from the first scan).
class PlanarPath {
 public:
  PlanarPath() = default;
  PlanarPath(const MotionConfig& config, std::uint64_t seed, double t_begin, double t_end);
  struct State {
    double x = 0, y = 0, yaw = 0, speed = 0, yaw_rate = 0;
  };
  State at(double t) const;
  double t_begin() const { return t0_; }
  double t_end() const { return t0_ + dt_ * (static_cast<double>(xs_.size()) - 1); }
  // Samples every `spacing` metres of arc length (for world generation).
  std::vector<State> samples_by_distance(double spacing) const;

 private:
  double speed(double t) const;
  double yaw(double t) const;
  double yaw_rate(double t) const;

  MotionConfig cfg_;
  double t0_ = 0, dt_ = 0.002;
  double yaw0_ = 0, phase_v_ = 0;
  double amp_[2] = {0, 0}, freq_[2] = {0, 0}, phase_[2] = {0, 0};
  std::vector<double> xs_, ys_;
};

class Trajectory {
 public:
  Trajectory() = default;
  Trajectory(const MotionConfig& config, PlanarPath path, const Terrain* terrain, std::uint64_t seed);
  // T_world_lidar at time t (s).
  Isometry3 pose(double t) const;
  const PlanarPath& path() const { return path_; }

 private:
  MotionConfig cfg_;
  PlanarPath path_;
  const Terrain* terrain_ = nullptr;
  double gait_phase_[3] = {0, 0, 0};
};

}  // namespace galibr::sim
