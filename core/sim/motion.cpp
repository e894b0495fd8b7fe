#include "core/sim/motion.hpp"

#include "core/sim/rng.hpp"

#include <algorithm>
#include <cmath>

namespace galibr::sim {
namespace {
constexpr double kTwoPi = 6.283185307179586;
}

PlanarPath::PlanarPath(const MotionConfig& config, std::uint64_t seed, double t_begin, double t_end)
    : cfg_(config), t0_(t_begin) {
  Rng rng(stream_id(seed, 0x50A7));
  yaw0_ = rng.uniform(-3.14159, 3.14159);
  phase_v_ = rng.uniform(0, kTwoPi);
  for (int k = 0; k < 2; ++k) {
    const double period = rng.uniform(config.yaw_period_min, config.yaw_period_max);
    freq_[k] = 1.0 / period;
    amp_[k] = config.yaw_rate_amplitude * (k == 0 ? rng.uniform(0.7, 1.0) : rng.uniform(0.3, 0.6)) *
              (rng.bernoulli(0.5) ? 1 : -1);
    phase_[k] = rng.uniform(0, kTwoPi);
  }
  const std::size_t n = static_cast<std::size_t>(std::ceil((t_end - t_begin) / dt_)) + 2;
  xs_.resize(n);
  ys_.resize(n);
  // Position at t = 0 is the origin: integrate forwards and backwards from the sample nearest 0.
  double x = 0, y = 0;
  const double t_zero = 0.0;
  // Integrate from t_zero to every sample with midpoint steps (path is smooth; dt = 2 ms).
  auto vx = [&](double t) { return speed(t) * std::cos(yaw(t)); };
  auto vy = [&](double t) { return speed(t) * std::sin(yaw(t)); };
  const long k0 = std::lround((t_zero - t0_) / dt_);
  // Exact offset of sample k0 from t_zero is zero when t0 is a multiple of dt (we make it so).
  t0_ = t_zero - static_cast<double>(k0) * dt_;
  for (long k = k0; k < static_cast<long>(n); ++k) {
    xs_[static_cast<std::size_t>(k)] = x;
    ys_[static_cast<std::size_t>(k)] = y;
    const double t = t0_ + k * dt_;
    x += vx(t + 0.5 * dt_) * dt_;
    y += vy(t + 0.5 * dt_) * dt_;
  }
  x = 0;
  y = 0;
  for (long k = k0; k >= 0; --k) {
    xs_[static_cast<std::size_t>(k)] = x;
    ys_[static_cast<std::size_t>(k)] = y;
    const double t = t0_ + k * dt_;
    x -= vx(t - 0.5 * dt_) * dt_;
    y -= vy(t - 0.5 * dt_) * dt_;
  }
}

double PlanarPath::speed(double t) const {
  return cfg_.speed * (1.0 + cfg_.speed_variation * std::sin(kTwoPi * t / cfg_.speed_period + phase_v_));
}

double PlanarPath::yaw_rate(double t) const {
  double w = 0;
  for (int k = 0; k < 2; ++k) w += amp_[k] * std::sin(kTwoPi * freq_[k] * t + phase_[k]);
  return w;
}

double PlanarPath::yaw(double t) const {
  double y = yaw0_;
  for (int k = 0; k < 2; ++k) {
    const double w = kTwoPi * freq_[k];
    y += amp_[k] / w * (std::cos(phase_[k]) - std::cos(w * t + phase_[k]));
  }
  return y;
}

PlanarPath::State PlanarPath::at(double t) const {
  State s;
  s.yaw = yaw(t);
  s.speed = speed(t);
  s.yaw_rate = yaw_rate(t);
  const double u = std::clamp((t - t0_) / dt_, 0.0, static_cast<double>(xs_.size()) - 1.000001);
  const auto k = static_cast<std::size_t>(u);
  const double f = u - static_cast<double>(k);
  const double ta = t0_ + static_cast<double>(k) * dt_, tb = ta + dt_;
  // Cubic Hermite with the analytic velocities at both knots.
  const double h00 = 2 * f * f * f - 3 * f * f + 1, h10 = f * f * f - 2 * f * f + f;
  const double h01 = -2 * f * f * f + 3 * f * f, h11 = f * f * f - f * f;
  const double va = speed(ta), vb = speed(tb), ya = yaw(ta), yb = yaw(tb);
  s.x = h00 * xs_[k] + h10 * dt_ * va * std::cos(ya) + h01 * xs_[k + 1] + h11 * dt_ * vb * std::cos(yb);
  s.y = h00 * ys_[k] + h10 * dt_ * va * std::sin(ya) + h01 * ys_[k + 1] + h11 * dt_ * vb * std::sin(yb);
  return s;
}

std::vector<PlanarPath::State> PlanarPath::samples_by_distance(double spacing) const {
  std::vector<State> out;
  double acc = spacing;
  for (std::size_t k = 0; k < xs_.size(); ++k) {
    if (k > 0) acc += std::hypot(xs_[k] - xs_[k - 1], ys_[k] - ys_[k - 1]);
    if (acc >= spacing) {
      out.push_back(at(t0_ + static_cast<double>(k) * dt_));
      acc = 0;
    }
  }
  return out;
}

Trajectory::Trajectory(const MotionConfig& config, PlanarPath path, const Terrain* terrain, std::uint64_t seed)
    : cfg_(config), path_(std::move(path)), terrain_(terrain) {
  Rng rng(stream_id(seed, 0x6A17));
  for (double& p : gait_phase_) p = rng.uniform(0, kTwoPi);
}

Mat3 lidar_mount_rotation(const MotionConfig& config) {
  // Ry(pitch)·Rx(roll): the order of the ground-truth roll/pitch (core/sim/ground_truth.hpp), so a
  // level body on flat ground reports exactly the mount's angles.
  return (Eigen::AngleAxisd(config.lidar_pitch, Vec3::UnitY()) * Eigen::AngleAxisd(config.lidar_roll, Vec3::UnitX()))
      .toRotationMatrix();
}

Isometry3 Trajectory::pose(double t) const {
  const PlanarPath::State s = path_.at(t);
  const Vec3 f(std::cos(s.yaw), std::sin(s.yaw), 0), l(-std::sin(s.yaw), std::cos(s.yaw), 0);
  const double hl = 0.5 * cfg_.footprint_length, hw = 0.5 * cfg_.footprint_width;
  const Vec3 c(s.x, s.y, 0);
  auto ground = [&](const Vec3& p) { return terrain_ ? terrain_->height(p.x(), p.y()) : 0.0; };
  const double zfl = ground(c + hl * f + hw * l), zfr = ground(c + hl * f - hw * l);
  const double zbl = ground(c - hl * f + hw * l), zbr = ground(c - hl * f - hw * l);
  const double z_mean = 0.25 * (zfl + zfr + zbl + zbr);
  const Vec3 fx = (2 * hl * f + Vec3(0, 0, 0.5 * ((zfl + zfr) - (zbl + zbr)))).normalized();
  const Vec3 ly = (2 * hw * l + Vec3(0, 0, 0.5 * ((zfl + zbl) - (zfr + zbr)))).normalized();
  const Vec3 n = fx.cross(ly).normalized();
  const Vec3 x_axis = (fx - fx.dot(n) * n).normalized();
  Mat3 R_align;
  R_align.col(0) = x_axis;
  R_align.col(1) = n.cross(x_axis);
  R_align.col(2) = n;
  const double wg = kTwoPi * cfg_.gait_frequency;
  double roll = cfg_.gait_roll_amplitude * std::sin(wg * t + gait_phase_[0]) +
                cfg_.roll_per_lateral_accel * s.speed * s.yaw_rate;
  double pitch = cfg_.gait_pitch_amplitude * std::sin(wg * t + gait_phase_[1]);
  const double bob = cfg_.gait_bob_amplitude * std::sin(2 * wg * t + gait_phase_[2]);
  const Mat3 R_gait = (Eigen::AngleAxisd(roll, Vec3::UnitX()) * Eigen::AngleAxisd(pitch, Vec3::UnitY())).toRotationMatrix();
  Isometry3 T = Isometry3::Identity();
  T.linear() = R_align * R_gait * lidar_mount_rotation(cfg_);
  T.translation() = Vec3(s.x, s.y, z_mean) + n * (cfg_.sensor_height + bob);
  return T;
}

}  // namespace galibr::sim
