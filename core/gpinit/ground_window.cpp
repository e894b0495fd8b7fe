#include "core/gpinit/ground_window.hpp"

#include "core/geometry/se3.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace galibr::gpinit {

const char* to_string(WindowReason reason) {
  switch (reason) {
    case WindowReason::kNone: return "holding";
    case WindowReason::kFilling: return "filling";
    case WindowReason::kStandingStill: return "standing_still";
    case WindowReason::kNoGround: return "no_ground";
    case WindowReason::kPlaneTooSteep: return "plane_too_steep";
    case WindowReason::kMotionNotParallel: return "motion_not_parallel";
    case WindowReason::kOdometryDegenerate: return "odometry_degenerate";
    case WindowReason::kSpreadTooLarge: return "spread_too_large";
  }
  return "unknown";
}

Isometry3 sensor_from_ground(const Vec3& normal, double height, const Vec3& motion) {
  const Vec3 n = normal.normalized();
  Vec3 x = motion - motion.dot(n) * n;
  if (x.norm() < 1e-9 * std::max(1.0, motion.norm())) x = Vec3::UnitX() - n.x() * n;
  if (x.norm() < 1e-9) x = Vec3::UnitY() - n.y() * n;
  x.normalize();
  const Vec3 y = n.cross(x);
  Isometry3 T = Isometry3::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = n;
  T.translation() = -height * n;  // the ground origin: the foot of the sensor on the plane
  return T;
}

void GroundWindow::Sums::add(const Entry& e, double sign) {
  n += sign * e.n;
  v += sign * e.v;
  nn += sign * e.n * e.n.transpose();
  nw += sign * e.nw;
  nwnw += sign * e.nw * e.nw.transpose();
  vv += sign * e.v * e.v.transpose();
  d += sign * e.d;
  dd += sign * e.d * e.d;
  vn += sign * e.v.dot(e.n);
  valid += sign > 0 ? 1 : -1;
}

GroundWindow::GroundWindow(const GroundWindowConfig& config) : config_(config) {
  if (config_.size < 2) throw std::invalid_argument("GroundWindowConfig: size must be >= 2");
  if (config_.motion_history < 2) throw std::invalid_argument("GroundWindowConfig: motion_history must be >= 2");
  ring_.resize(static_cast<std::size_t>(config_.size));
  history_.resize(static_cast<std::size_t>(config_.motion_history));
  reset();
}

void GroundWindow::reset() {
  std::fill(ring_.begin(), ring_.end(), Entry{});
  head_ = count_ = updates_ = 0;
  total_ = last_invalid_seq_ = 0;
  has_invalid_ = false;
  sums_ = Sums{};
  has_prev_ = false;
  std::fill(history_.begin(), history_.end(), PastPose{});
  hist_head_ = hist_count_ = 0;
  status_ = GroundWindowStatus{};
}

void GroundWindow::rebuild() {
  sums_ = Sums{};
  for (int i = 0; i < count_; ++i)
    if (ring_[static_cast<std::size_t>(i)].valid) sums_.add(ring_[static_cast<std::size_t>(i)], 1.0);
  // The newer half: the newest size/2 samples (head_ is the next write position).
  const int half = config_.size / 2;
  for (int age = 1; age <= std::min(half, count_); ++age) {
    const Entry& e = ring_[static_cast<std::size_t>((head_ - age + config_.size) % config_.size)];
    if (!e.valid) continue;
    sums_.n_new += e.n;
    ++sums_.valid_new;
  }
}

const GroundWindowStatus& GroundWindow::add(const GroundSample& s) {
  Entry e;
  e.stamp_ns = s.stamp_ns;
  e.n = s.normal.normalized();
  e.d = s.offset;
  double vn = 0;
  WindowReason why = WindowReason::kNone;
  e.nw = s.R_world_sensor * e.n;
  const double step = (s.p_world_sensor - prev_p_).norm();
  // Motion direction: the step since the previous sample, or the chord from the newest earlier
  // sample at least motion_span_s old (the oldest kept when the history is shorter than the span).
  Vec3 from = prev_p_;
  if (config_.motion_span_s > 0 && hist_count_ > 0) {
    const auto span_ns = static_cast<std::int64_t>(std::llround(config_.motion_span_s * 1e9));
    const int cap = config_.motion_history;
    for (int age = 1; age <= hist_count_; ++age) {
      const PastPose& q = history_[static_cast<std::size_t>((hist_head_ - age + cap) % cap)];
      from = q.p;
      if (s.stamp_ns - q.stamp_ns >= span_ns) break;
    }
  }
  const Vec3 dp = s.R_world_sensor.transpose() * (s.p_world_sensor - from);
  if (dp.norm() > 0) e.v = dp.normalized();
  const Vec3 up = config_.up_axis.normalized();
  // No ground is the more basic reason (a scan without ground often also leaves the odometry weak).
  if (!s.has_ground || !s.normal.allFinite() || s.normal.norm() < 0.5) why = WindowReason::kNoGround;
  else if (s.degenerate) why = WindowReason::kOdometryDegenerate;
  else if (e.n.dot(up) < std::cos(geometry::deg2rad(config_.max_tilt_deg))) why = WindowReason::kPlaneTooSteep;
  else if (!has_prev_) why = WindowReason::kFilling;
  else if (step < config_.min_step) why = WindowReason::kStandingStill;
  else {
    vn = e.v.dot(e.n);
    if (std::abs(vn) > std::sin(geometry::deg2rad(config_.max_sample_angle_deg))) why = WindowReason::kMotionNotParallel;
  }
  e.valid = why == WindowReason::kNone;
  e.reason = why;
  prev_p_ = s.p_world_sensor;
  has_prev_ = true;
  history_[static_cast<std::size_t>(hist_head_)] = PastPose{s.stamp_ns, s.p_world_sensor};
  hist_head_ = (hist_head_ + 1) % config_.motion_history;
  hist_count_ = std::min(hist_count_ + 1, config_.motion_history);

  // Ring update with running sums.
  Entry& slot = ring_[static_cast<std::size_t>(head_)];
  if (count_ == config_.size && slot.valid) sums_.add(slot, -1.0);
  slot = e;
  if (e.valid) {
    sums_.add(e, 1.0);
    sums_.n_new += e.n;
    ++sums_.valid_new;
  }
  // The sample now size/2 steps old leaves the newer half (for size/2 >= 1 it is still in the ring).
  const int half = config_.size / 2;
  if (count_ + 1 > half) {
    const Entry& out = ring_[static_cast<std::size_t>((head_ - half + config_.size) % config_.size)];
    if (out.valid) {
      sums_.n_new -= out.n;
      --sums_.valid_new;
    }
  }
  head_ = (head_ + 1) % config_.size;
  count_ = std::min(count_ + 1, config_.size);
  if (++updates_ % config_.size == 0) rebuild();
  if (!e.valid) {
    has_invalid_ = true;
    last_invalid_seq_ = total_;
    last_invalid_reason_ = why;
  }
  ++total_;

  status_.last_sample = why;
  status_.sample_vn = vn;
  summarise();
  return status_;
}

void GroundWindow::summarise() {
  GroundWindowStatus& st = status_;
  st.samples = count_;
  st.valid_samples = sums_.valid;
  const int oldest = (count_ == config_.size) ? head_ : 0;
  st.t_begin_ns = ring_[static_cast<std::size_t>(oldest)].stamp_ns;
  st.t_end_ns = ring_[static_cast<std::size_t>((head_ + config_.size - 1) % config_.size)].stamp_ns;
  st.sum_vn = sums_.vn;
  // The newest invalid sample still in the window decides the reason (O(1): tracked on insertion).
  // The window holds the sequence numbers [total_ - count_, total_ - 1].
  const WindowReason invalid =
      (has_invalid_ && total_ - last_invalid_seq_ <= static_cast<std::int64_t>(count_)) ? last_invalid_reason_
                                                                                       : WindowReason::kNone;
  const int m = sums_.valid;
  if (m > 0) {
    const Vec3 mean_n = sums_.n / m;
    const Vec3 nbar = mean_n.normalized();
    const double h = sums_.d / m;
    const Vec3 mean_v = sums_.v / m;
    st.T_sensor_ground = sensor_from_ground(nbar, h, mean_v);
    const Vec3 rpy = geometry::rotation_to_rpy(st.T_sensor_ground.linear().transpose());
    st.roll = rpy.x();
    st.pitch = rpy.y();
    st.heading = rpy.z();
    st.height = h;
    const Vec3 xg = st.T_sensor_ground.linear().col(0), yg = st.T_sensor_ground.linear().col(1);
    const Mat3 Cn = sums_.nn / m - mean_n * mean_n.transpose();
    const Mat3 Cv = sums_.vv / m - mean_v * mean_v.transpose();
    st.height_std = std::sqrt(std::max(0.0, sums_.dd / m - h * h));
    st.pitch_std = std::sqrt(std::max(0.0, xg.dot(Cn * xg)));
    st.roll_std = std::sqrt(std::max(0.0, yg.dot(Cn * yg)));
    st.heading_std = std::sqrt(std::max(0.0, yg.dot(Cv * yg)));
    // Spread of the world-frame normals about their mean, along its two tangent axes.
    const Vec3 mean_nw = sums_.nw / m;
    const Mat3 Cw = sums_.nwnw / m - mean_nw * mean_nw.transpose();
    Eigen::SelfAdjointEigenSolver<Mat3> es(0.5 * (Cw + Cw.transpose()));
    // The smallest eigen-direction is (nearly) the mean normal itself; the other two are tangent.
    st.plane_std = std::sqrt(std::max(0.0, es.eigenvalues()(2)));
    // Stationarity of the mean sensor-frame attitude: the two halves' mean normals.
    const int m_new = sums_.valid_new, m_old = m - sums_.valid_new;
    st.mean_shift = 0;
    if (m_new > 0 && m_old > 0) {
      const Vec3 a = (sums_.n - sums_.n_new).normalized(), b = sums_.n_new.normalized();
      st.mean_shift = std::atan2(a.cross(b).norm(), a.dot(b));
    }
  }
  st.holding = false;
  // Attitude agreement: the sensor-frame spread (rigid mount), or, with world_frame_planes, one world-frame
  // plane with a stationary mean attitude (see GroundWindowConfig).
  st.sensor_frame_consistent = m > 0 && std::max(st.roll_std, st.pitch_std) <= geometry::deg2rad(config_.max_normal_std_deg);
  const bool plane_ok = config_.max_plane_std_deg <= 0 || st.plane_std <= geometry::deg2rad(config_.max_plane_std_deg);
  const bool world_ok = config_.world_frame_planes && config_.max_plane_std_deg > 0 && plane_ok &&
                        st.mean_shift <= geometry::deg2rad(config_.max_mean_shift_deg);
  const bool attitude_ok = config_.world_frame_planes ? (st.sensor_frame_consistent || world_ok)
                                                      : (st.sensor_frame_consistent && plane_ok);
  if (invalid != WindowReason::kNone) st.reason = invalid;
  else if (count_ < config_.size) st.reason = WindowReason::kFilling;
  else if (std::abs(sums_.vn) > config_.epsilon) st.reason = WindowReason::kMotionNotParallel;
  else if (st.height_std > config_.max_height_std || !attitude_ok ||
           st.heading_std > geometry::deg2rad(config_.max_heading_std_deg))
    st.reason = WindowReason::kSpreadTooLarge;
  else {
    st.reason = WindowReason::kNone;
    st.holding = true;
  }
}

}  // namespace galibr::gpinit
