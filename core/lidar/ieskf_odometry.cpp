#include "core/lidar/ieskf_odometry.hpp"

#include "core/geometry/se3.hpp"
#include "core/lidar/deskew.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>

namespace galibr::lidar {

namespace {

using geometry::skew;
using geometry::so3_exp;
using geometry::so3_log;

Mat3 right_jacobian(const Vec3& phi) {
  const double th = phi.norm();
  const Mat3 W = skew(phi);
  if (th < 1e-6) return Mat3::Identity() - 0.5 * W + W * W / 6.0;
  return Mat3::Identity() - (1.0 - std::cos(th)) / (th * th) * W + (th - std::sin(th)) / (th * th * th) * W * W;
}

// Eigenvalues (ascending) of a symmetric 3x3 matrix and the eigenvector of the smallest, computed
// exactly as Eigen's SelfAdjointEigenSolver::computeDirect does (same steps, same results) but without
// the other two eigenvectors, which the plane fit does not use. Eigen computes the smallest one's
// vector as the kernel of (scaled C - ev0 I) whichever eigenvalue it starts with, except when ev1 ==
// ev0 or all three are equal, where the support is rejected as line- or point-like anyway.
// It uses Eigen's internal helpers of that solver, so it is compiled only for the Eigen series it was
// checked against (3.4, Debian 12); any other version takes the public solver (same results, slower).
void smallest_eigen(const Eigen::Matrix3f& C, Eigen::Vector3f& ev, Eigen::Vector3f& n) {
#if EIGEN_VERSION_AT_LEAST(3, 4, 0) && !EIGEN_VERSION_AT_LEAST(3, 4, 90)
  using Direct = Eigen::internal::direct_selfadjoint_eigenvalues<Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f>, 3, false>;
  const float shift = C.trace() / 3.0f;
  Eigen::Matrix3f scaled = C.selfadjointView<Eigen::Lower>();
  scaled.diagonal().array() -= shift;
  const float scale = scaled.cwiseAbs().maxCoeff();
  if (scale > 0) scaled /= scale;
  Direct::computeRoots(scaled, ev);
  if ((ev(2) - ev(0)) <= Eigen::NumTraits<float>::epsilon()) {
    n = Eigen::Vector3f::UnitX();
  } else {
    Eigen::Matrix3f tmp = scaled;
    tmp.diagonal().array() -= ev(0);
    Eigen::Vector3f representative;
    Direct::extract_kernel(tmp, n, representative);
  }
  ev *= scale;
  ev.array() += shift;
#else
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f> es;
  es.computeDirect(C);
  ev = es.eigenvalues();
  n = es.eigenvectors().col(0);
#endif
}

}  // namespace

IeskfOdometry::IeskfOdometry(const OdometryConfig& config)
    : config_(config),
      map_(VoxelMapConfig{config.voxel_size > 0 ? config.voxel_size : 1.0, config.max_points_per_voxel,
                          config.map_capacity}),
      downsampler_(std::max<std::size_t>(config.max_scan_points / 2, 1024)) {
  raw_.reserve(config_.max_scan_points);
  tau_.reserve(config_.max_scan_points);
  index_.reserve(config_.max_scan_points);
  deskewed_.reserve(config_.max_scan_points);
  insert_.reserve(config_.max_scan_points);
  range_scratch_.reserve(config_.max_scan_points);
  first_raw_.reserve(config_.max_scan_points);
  first_tau_.reserve(config_.max_scan_points);
  first_deskewed_.reserve(config_.max_scan_points);
  source_.reserve(config_.max_scan_points);
  matches_.resize(config_.max_source_points);
  residual_scratch_.reserve(config_.max_source_points);
  reset();
}

void IeskfOdometry::reset() {
  initialised_ = false;
  seeded_ = false;
  updates_ = 0;
  R_.setIdentity();
  p_.setZero();
  v_.setZero();
  w_.setZero();
  dv_.setZero();
  dw_.setZero();
  a_.setZero();
  P_.setZero();
  result_ = OdometryResult{};
  voxel_ = config_.voxel_size;
  map_.clear(voxel_ > 0 ? voxel_ : map_.voxel_size());
}

std::size_t IeskfOdometry::memory_bytes() const {
  return map_.memory_bytes() + downsampler_.memory_bytes() + raw_.capacity() * sizeof(Eigen::Vector3f) +
         tau_.capacity() * sizeof(float) + index_.capacity() * sizeof(std::uint32_t) +
         deskewed_.capacity() * sizeof(Eigen::Vector3f) + source_.capacity() * sizeof(std::uint32_t) +
         insert_.capacity() * sizeof(std::uint32_t) + range_scratch_.capacity() * sizeof(float) +
         matches_.capacity() * sizeof(Match) + residual_scratch_.capacity() * sizeof(float) +
         (first_raw_.capacity() + first_deskewed_.capacity()) * sizeof(Eigen::Vector3f) +
         first_tau_.capacity() * sizeof(float);
}

void IeskfOdometry::load_points(const LidarScan& scan) {
  raw_.clear();
  tau_.clear();
  index_.clear();
  const float rmin2 = static_cast<float>(config_.min_range * config_.min_range);
  const float rmax2 = static_cast<float>(config_.max_range * config_.max_range);
  float tmin = std::numeric_limits<float>::max(), tmax = -std::numeric_limits<float>::max();
  const std::size_t n = scan.points.size();
  for (std::size_t i = 0; i < n && raw_.size() < config_.max_scan_points; ++i) {
    const LidarPoint& q = scan.points[i];
    const Eigen::Vector3f p(q.x, q.y, q.z);
    if (!p.allFinite() || !std::isfinite(q.time_s)) continue;
    const float r2 = p.squaredNorm();
    if (r2 < rmin2 || r2 > rmax2) continue;
    raw_.push_back(p);
    tau_.push_back(q.time_s);
    index_.push_back(static_cast<std::uint32_t>(i));
    tmin = std::min(tmin, q.time_s);
    tmax = std::max(tmax, q.time_s);
  }
  const float tmid = raw_.empty() ? 0.0f : 0.5f * (tmin + tmax);
  for (float& t : tau_) t -= tmid;
  result_.stamp_ns = scan.stamp_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(tmid) * 1e9));
  result_.points_in = static_cast<int>(raw_.size());
}

void IeskfOdometry::choose_voxel_size() {
  if (config_.voxel_size > 0) {
    voxel_ = config_.voxel_size;
  } else if (!raw_.empty()) {
    range_scratch_.clear();
    for (const auto& p : raw_) range_scratch_.push_back(p.norm());
    auto mid = range_scratch_.begin() + static_cast<std::ptrdiff_t>(range_scratch_.size() / 2);
    std::nth_element(range_scratch_.begin(), mid, range_scratch_.end());
    voxel_ = std::clamp(static_cast<double>(*mid) / 10.0, config_.auto_voxel_min, config_.auto_voxel_max);
  } else {
    voxel_ = config_.auto_voxel_max;
  }
  map_.clear(voxel_);
}

void IeskfOdometry::choose_line_spacing() {
  // Elevation step between the sensor's scan lines, from the raw points of the first scan: their
  // elevations (sensor frame, beyond 5 m where beam-origin offsets do not blur them) cluster on the
  // lines; the median of the gaps above 0.05 deg between sorted elevations is the line spacing.
  line_spacing_ = geometry::deg2rad(config_.line_spacing_deg);
  if (config_.line_spacing_deg > 0 || !(config_.plane_min_line_span > 0)) return;
  range_scratch_.clear();
  const std::size_t stride = std::max<std::size_t>(1, raw_.size() / 50000);
  for (std::size_t i = 0; i < raw_.size(); i += stride) {
    const float r = raw_[i].norm();
    if (r > 5.0f) range_scratch_.push_back(std::asin(std::clamp(raw_[i].z() / r, -1.0f, 1.0f)));
  }
  std::sort(range_scratch_.begin(), range_scratch_.end());
  const float min_gap = static_cast<float>(geometry::deg2rad(0.05));
  std::size_t gaps = 0;
  for (std::size_t i = 1; i < range_scratch_.size(); ++i) {
    const float g = range_scratch_[i] - range_scratch_[i - 1];
    if (g > min_gap) range_scratch_[gaps++] = g;  // gaps++ < i: overwrites values already read
  }
  line_spacing_ = 0;
  if (gaps < 3) return;  // not a multi-line spinning sensor: no line test
  range_scratch_.resize(gaps);
  auto mid = range_scratch_.begin() + static_cast<std::ptrdiff_t>(gaps / 2);
  std::nth_element(range_scratch_.begin(), mid, range_scratch_.end());
  line_spacing_ = *mid;
}

void IeskfOdometry::propagate(double dt) {
  const Vec3 wdt = w_ * dt;
  Mat12 F = Mat12::Identity();
  F.block<3, 3>(0, 0) = so3_exp(-wdt);
  F.block<3, 3>(0, 9) = right_jacobian(wdt) * dt;
  F.block<3, 3>(3, 6) = Mat3::Identity() * dt;
  Mat12 Q = Mat12::Zero();
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  const double qa = config_.accel_psd, qw = config_.angular_accel_psd;
  Q.block<3, 3>(0, 0) = Mat3::Identity() * qw * dt3 / 3.0;
  Q.block<3, 3>(0, 9) = Mat3::Identity() * qw * dt2 / 2.0;
  Q.block<3, 3>(9, 0) = Mat3::Identity() * qw * dt2 / 2.0;
  Q.block<3, 3>(9, 9) = Mat3::Identity() * qw * dt;
  Q.block<3, 3>(3, 3) = Mat3::Identity() * qa * dt3 / 3.0;
  Q.block<3, 3>(3, 6) = Mat3::Identity() * qa * dt2 / 2.0;
  Q.block<3, 3>(6, 3) = Mat3::Identity() * qa * dt2 / 2.0;
  Q.block<3, 3>(6, 6) = Mat3::Identity() * qa * dt;
  R_ = R_ * so3_exp(wdt);
  p_ = p_ + v_ * dt;
  P_ = F * P_ * F.transpose() + Q;
  P_ = 0.5 * (P_ + P_.transpose());
}

int IeskfOdometry::associate(const Mat3& R, const Vec3& p, const Eigen::Vector3f& v_body,
                             const Eigen::Vector3f& w, const Eigen::Vector3f& a, bool full) {
  // Two instances, so that the constant-rate deskew (the default) runs the loop it always ran.
  return a.squaredNorm() > 0.0f ? associate_points<true>(R, p, v_body, w, a, full)
                                : associate_points<false>(R, p, v_body, w, a, full);
}

template <bool kAccel>
int IeskfOdometry::associate_points(const Mat3& R, const Vec3& p, const Eigen::Vector3f& v_body,
                                    const Eigen::Vector3f& w, const Eigen::Vector3f& a, bool full) {
  const float reuse = static_cast<float>(config_.reassociate_shift * voxel_);
  const float reuse2 = reuse * reuse;
  const Eigen::Matrix3f Rf = R.cast<float>();
  const Eigen::Vector3f pf = p.cast<float>();
  const int k = std::clamp(config_.plane_neighbours, 3, 8);
  const double nd = config_.neighbour_max_dist > 0 ? config_.neighbour_max_dist : 2.0 * voxel_;
  const float max_d2 = static_cast<float>(nd * nd);
  const float plane_err = static_cast<float>(
      config_.plane_max_error_per_voxel > 0 ? config_.plane_max_error_per_voxel * voxel_ : config_.plane_max_error);
  const float min_span = static_cast<float>(config_.plane_min_line_span * line_spacing_);
  Eigen::Vector3f nb[8];
  float nd2[8];
  int matched = 0;
  for (std::size_t s = 0; s < source_.size(); ++s) {
    Match& m = matches_[s];
    const std::uint32_t i = source_[s];
    Eigen::Vector3f pb;
    if constexpr (kAccel) pb = deskew_point(raw_[i], tau_[i], v_body, w, a);
    else pb = deskew_point(raw_[i], tau_[i], v_body, w);
    m.body = pb;
    m.rotated = pb - v_body * tau_[i];
    const Eigen::Vector3f q = Rf * pb + pf;
    if (!full && (q - m.query).squaredNorm() < reuse2) {
      matched += m.valid;  // barely moved since its last search: same neighbours, same plane
      continue;
    }
    m.valid = false;
    m.query = q;
    ++result_.searches;
    if (map_.nearest(q, k, max_d2, nb, nd2) < k) continue;
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    for (int j = 0; j < k; ++j) mean += nb[j];
    mean /= static_cast<float>(k);
    // The gates are independent rejections: the cheap span test goes before the eigen-decomposition.
    if (min_span > 0.0f) {
      // The support must span more than one scan line of the sensor (elevation, seen from the
      // current sensor origin): points of a single line lie in that line's cone, and on a crease or
      // a curved surface their PCA "plane" is the cone's tangent plane, which moves with the sensor.
      const Eigen::Vector3f dv = mean - pf;
      const float D = dv.norm();
      const Eigen::Vector3f ua = Rf.col(2).cross(dv).normalized();
      const Eigen::Vector3f ue = (dv / D).cross(ua);
      float lo = std::numeric_limits<float>::max(), hi = -lo;
      for (int j = 0; j < k; ++j) {
        const float b = ue.dot(nb[j] - mean);
        lo = std::min(lo, b);
        hi = std::max(hi, b);
      }
      if (hi - lo < min_span * D) continue;
    }
    Eigen::Matrix3f C = Eigen::Matrix3f::Zero();
    for (int j = 0; j < k; ++j) {
      const Eigen::Vector3f e = nb[j] - mean;
      C += e * e.transpose();
    }
    C /= static_cast<float>(k);
    Eigen::Vector3f ev, n;
    smallest_eigen(C, ev, n);
    if (!(ev(1) > 4.0f * ev(0)) || ev(1) < 1e-4f) continue;  // line-like or point-like support
    n.normalize();
    const float d = -n.dot(mean);
    const float r = n.dot(q) + d;
    if (std::abs(r) * 9.0f >= std::sqrt(pb.norm())) continue;  // far points may have larger residuals
    bool planar = true;
    for (int j = 0; j < k && planar; ++j) planar = std::abs(n.dot(nb[j]) + d) <= plane_err;
    if (!planar) continue;
    m.normal = n;
    m.d = d;
    m.valid = true;
    ++matched;
  }
  return matched;
}

void IeskfOdometry::accumulate(const Mat3& R, const Vec3& p, Mat6& A, Vec6& b, double& rms_range2) const {
  // Residual of a source point (raw p_i at time tau_i from the reference time), deskewed with the
  // current twist: r = n^T (R Exp(w tau) p_i + v tau + p) + d. Only the pose rows are used:
  // [dtheta, dp] = [Exp(w tau) p_i x R^T n, n]. The twist is left to the motion model (its p-v
  // correlation): the map was deskewed with earlier estimates of the same twist, so the scan's own
  // shear would pull v and w towards the map's distortion rather than towards the motion.
  A.setZero();
  b.setZero();
  double wsum = 0, r2sum = 0;
  const Eigen::Matrix3f Rf = R.cast<float>();
  const Eigen::Vector3f pf = p.cast<float>();
  const double c2 = robust_c_ * robust_c_;
  for (std::size_t s = 0; s < source_.size(); ++s) {
    const Match& m = matches_[s];
    if (!m.valid) continue;
    const Eigen::Vector3f q = Rf * m.body + pf;
    const double r = static_cast<double>(m.normal.dot(q) + m.d);
    const double wt = 1.0 / (1.0 + r * r / c2);
    const Vec3 n = m.normal.cast<double>();
    const Vec3 prot = m.rotated.cast<double>();  // Exp(w tau) p_i
    Vec6 g;
    g.head<3>() = prot.cross(R.transpose() * n);
    g.tail<3>() = n;
    A.selfadjointView<Eigen::Upper>().rankUpdate(g, wt);
    b += (wt * r) * g;
    wsum += wt;
    r2sum += wt * prot.squaredNorm();
  }
  A = A.selfadjointView<Eigen::Upper>();
  rms_range2 = wsum > 0 ? r2sum / wsum : 1.0;
}

void IeskfOdometry::accumulate_sweep(const Mat3& R, const Vec3& p, const Vec9& dn_held, Mat15& A, Vec15& b,
                                     double& rms_range2) const {
  // As accumulate(), plus the rows of the sweep's deskew corrections n = [dv, dw, a]: the point is
  // Exp(w tau + a tau^2 / 2) p_i + v tau, so (to first order in the sweep's rotation) d r / d dv =
  // tau R^T n, d r / d dw = tau d r / d theta, d r / d a = (tau^2 / 2) d r / d theta. The held points
  // were deskewed with the n of their association; dn_held (n now minus that) moves them to first order.
  A.setZero();
  b.setZero();
  double wsum = 0, r2sum = 0;
  const Eigen::Matrix3f Rf = R.cast<float>();
  const Eigen::Vector3f pf = p.cast<float>();
  const double c2 = robust_c_ * robust_c_;
  for (std::size_t s = 0; s < source_.size(); ++s) {
    const Match& m = matches_[s];
    if (!m.valid) continue;
    const Eigen::Vector3f q = Rf * m.body + pf;
    const Vec3 n = m.normal.cast<double>();
    const Vec3 prot = m.rotated.cast<double>();
    const double t = static_cast<double>(tau_[source_[s]]);
    Vec15 g;
    g.head<3>() = prot.cross(R.transpose() * n);
    g.segment<3>(3) = n;
    g.segment<3>(6) = t * (R.transpose() * n);
    g.segment<3>(9) = t * g.head<3>();
    g.tail<3>() = (0.5 * t * t) * g.head<3>();
    const double r = static_cast<double>(m.normal.dot(q) + m.d) + g.tail<9>().dot(dn_held);
    const double wt = 1.0 / (1.0 + r * r / c2);
    A.selfadjointView<Eigen::Upper>().rankUpdate(g, wt);
    b += (wt * r) * g;
    wsum += wt;
    r2sum += wt * prot.squaredNorm();
  }
  A = A.selfadjointView<Eigen::Upper>();
  rms_range2 = wsum > 0 ? r2sum / wsum : 1.0;
}

double IeskfOdometry::residual_scale(const Mat3& R, const Vec3& p) {
  if (!config_.adaptive_robust_scale) return config_.robust_scale;
  residual_scratch_.clear();
  const Eigen::Matrix3f Rf = R.cast<float>();
  const Eigen::Vector3f pf = p.cast<float>();
  for (std::size_t s = 0; s < source_.size(); ++s) {
    const Match& m = matches_[s];
    if (!m.valid) continue;
    const Eigen::Vector3f q = Rf * m.body + pf;
    residual_scratch_.push_back(std::abs(m.normal.dot(q) + m.d));
  }
  if (residual_scratch_.empty()) return config_.robust_scale;
  auto mid = residual_scratch_.begin() + static_cast<std::ptrdiff_t>(residual_scratch_.size() / 2);
  std::nth_element(residual_scratch_.begin(), mid, residual_scratch_.end());
  return std::max(config_.robust_scale, 2.385 * 1.4826 * static_cast<double>(*mid));
}

int IeskfOdometry::analyse_degeneracy(const Mat6& A, double L) {
  // A: pose information per unit-weight point, rows [dtheta (LiDAR frame), dp (world)].
  const Mat3 Arr = A.topLeftCorner<3, 3>(), Art = A.topRightCorner<3, 3>(), Att = A.bottomRightCorner<3, 3>();
  // Schur complements (each block with the other marginalised); a tiny ridge keeps a singular block
  // (no information at all) from producing NaN.
  const double ridge = 1e-9 * std::max(1.0, A.trace());
  const Mat3 Srot = Arr - Art * (Att + ridge * Mat3::Identity()).ldlt().solve(Art.transpose());
  const Mat3 Stra = Att - Art.transpose() * (Arr + ridge * Mat3::Identity()).ldlt().solve(Art);
  Eigen::SelfAdjointEigenSolver<Mat3> er(0.5 * (Srot + Srot.transpose()));
  Eigen::SelfAdjointEigenSolver<Mat3> et(0.5 * (Stra + Stra.transpose()));
  const double sigma = config_.measurement_sigma;
  const double max_rot_std = geometry::deg2rad(config_.degeneracy_max_rotation_std_deg);
  const double tra_below = std::max(config_.degeneracy_min_info, config_.degeneracy_min_ratio * et.eigenvalues().mean());
  const double rot_ratio_below = config_.degeneracy_min_rotation_ratio * er.eigenvalues().mean();
  int weak = 0;
  for (int k = 0; k < 3; ++k) {
    const double lt = std::max(et.eigenvalues()(k), 0.0);
    result_.translation_information[k] = lt;
    if (lt < tra_below) {
      WeakDirection& wd = result_.weak[weak++];
      wd.rotation.setZero();
      wd.translation = R_.transpose() * et.eigenvectors().col(k);
      wd.information = lt;
      wd.std_dev = lt > 0 ? sigma / std::sqrt(lt) : std::numeric_limits<double>::infinity();
    }
  }
  for (int k = 0; k < 3; ++k) {
    const double lr = std::max(er.eigenvalues()(k), 0.0);
    const double std_rad = lr > 0 ? sigma / std::sqrt(lr) : std::numeric_limits<double>::infinity();
    result_.rotation_information[k] = lr / (L * L);
    result_.rotation_std_deg[k] = geometry::rad2deg(std_rad);
    if (std_rad > max_rot_std || lr < rot_ratio_below) {
      WeakDirection& wd = result_.weak[weak++];
      wd.rotation = er.eigenvectors().col(k);
      wd.translation.setZero();
      wd.information = lr / (L * L);
      wd.std_dev = std_rad;
    }
  }
  result_.weak_count = weak;
  result_.degenerate = weak > 0;
  result_.scale_m = L;
  return weak;
}

IeskfOdometry::Vec12 IeskfOdometry::sweep_step(const Mat12& P0inv, const Vec12& dx, double inv_s2) {
  // State [dtheta, dp, dv, dw | n]: the filter's prior, n's independent zero-mean prior, the scan on
  // the pose and n rows (A15_, b15_ from accumulate_sweep). Updates n; returns the filter state's step.
  const auto inv2 = [](double s) { return 1.0 / (s * s); };
  Vec9 prior_n;
  prior_n << Vec3::Constant(inv2(config_.deskew_velocity_sigma)), Vec3::Constant(inv2(config_.deskew_rate_sigma)),
      Vec3::Constant(inv2(config_.deskew_accel_sigma));
  S21_.setZero();
  S21_.topLeftCorner<12, 12>() = P0inv;
  S21_.bottomRightCorner<9, 9>().diagonal() = prior_n;
  S21_.topLeftCorner<6, 6>() += A15_.topLeftCorner<6, 6>() * inv_s2;
  S21_.topRightCorner<6, 9>() += A15_.topRightCorner<6, 9>() * inv_s2;
  S21_.bottomLeftCorner<9, 6>() += A15_.bottomLeftCorner<9, 6>() * inv_s2;
  S21_.bottomRightCorner<9, 9>() += A15_.bottomRightCorner<9, 9>() * inv_s2;
  Vec9 n;
  n << dv_, dw_, a_;
  Vec21 g;
  g.head<12>() = P0inv * dx;
  g.tail<9>() = n.cwiseProduct(prior_n);
  g.head<6>() += b15_.head<6>() * inv_s2;
  g.tail<9>() += b15_.tail<9>() * inv_s2;
  const Vec21 step = -S21_.ldlt().solve(g);
  dv_ += step.segment<3>(12);
  dw_ += step.segment<3>(15);
  a_ += step.tail<3>();
  sweep_solved_ = true;
  return step.head<12>();
}

void IeskfOdometry::update() {
  const Mat3 R0 = R_;
  const Vec3 p0 = p_, v0 = v_, w0 = w_;
  const Mat12 P0inv = P_.ldlt().solve(Mat12::Identity());
  const double inv_s2 = 1.0 / (config_.measurement_sigma * config_.measurement_sigma);
  bool need_assoc = true;
  bool fresh = false;
  int associations = 0;
  Mat12 S = P0inv;
  result_.converged = false;
  result_.iterations = 0;
  result_.associations = 0;
  result_.searches = 0;
  result_.weak_count = 0;
  result_.degenerate = false;
  // The first updates start from an unknown velocity: deskew and pose converge jointly, slowly.
  const int max_it = updates_ < 3 ? 4 * config_.max_iterations : config_.max_iterations;
  const int max_assoc = updates_ < 3 ? 4 * config_.max_associations : config_.max_associations;
  ++updates_;
  // Deskew-then-register: the source points are deskewed with the twist at the latest association and
  // kept so through the Gauss-Newton steps (re-deskewing inside them feeds each pose step back through
  // the p-v correlation into the points, which converges slowly or not at all under a gait's wobble);
  // a re-association re-deskews them with the updated twist.
  Eigen::Vector3f v_body = Eigen::Vector3f::Zero(), wf = Eigen::Vector3f::Zero(), af = Eigen::Vector3f::Zero();
  // Within-sweep motion (OdometryConfig::deskew_within_sweep): the sweep's deskew corrections
  // n = [dv (LiDAR frame), dw, a], zero-mean priors, solved with the pose and dropped after the scan.
  const bool sweep = config_.deskew && config_.deskew_within_sweep;
  dv_.setZero();
  dw_.setZero();
  a_.setZero();
  n_assoc_.setZero();
  sweep_solved_ = false;
  for (int it = 0; it < max_it; ++it) {
    fresh = false;
    if (need_assoc) {
      if (config_.deskew) {
        v_body = (R_.transpose() * v_).cast<float>();
        wf = w_.cast<float>();
        if (sweep) {
          v_body += dv_.cast<float>();
          wf += dw_.cast<float>();
          af = a_.cast<float>();
          n_assoc_ << dv_, dw_, a_;
        }
      }
      result_.matched_points = associate(R_, p_, v_body, wf, af, associations == 0);
      robust_c_ = residual_scale(R_, p_);
      ++associations;
      result_.associations = associations;
      need_assoc = false;
      fresh = true;
    }
    result_.iterations = it + 1;
    if (result_.matched_points < config_.min_matches) {
      // Nothing to register against: keep the prediction, report it.
      result_.degenerate = true;
      result_.weak_count = 6;
      result_.rotation_information.fill(0.0);
      result_.translation_information.fill(0.0);
      result_.rotation_std_deg.fill(std::numeric_limits<double>::infinity());
      for (int k = 0; k < 6; ++k) {
        result_.weak[k] = WeakDirection{};
        result_.weak[k].std_dev = std::numeric_limits<double>::infinity();
        if (k < 3) result_.weak[k].translation(k) = 1.0; else result_.weak[k].rotation(k - 3) = 1.0;
      }
      R_ = R0;
      p_ = p0;
      v_ = v0;
      w_ = w0;
      dv_.setZero();
      dw_.setZero();
      a_.setZero();
      S = P0inv;
      sweep_solved_ = false;
      break;
    }
    Mat6 A;
    Vec6 b;
    double rms2 = 1.0;
    if (sweep) {
      Vec9 n_now;
      n_now << dv_, dw_, a_;
      accumulate_sweep(R_, p_, n_now - n_assoc_, A15_, b15_, rms2);
      A = A15_.topLeftCorner<6, 6>();
      b = b15_.head<6>();
    } else {
      accumulate(R_, p_, A, b, rms2);
    }
    // Degeneracy analysis, per block (see OdometryConfig::degeneracy_*).
    const double L = std::sqrt(std::max(rms2, 1e-6));
    const int weak = analyse_degeneracy(A, L);
    if (config_.remap_degenerate && weak > 0) {
      // Solution remapping: the measurement's pose rows are projected off the weak directions (unit
      // 6-vectors with disjoint rotation / translation support, orthonormal within each block).
      Mat6 Tp = Mat6::Identity();
      for (int k = 0; k < weak; ++k) {
        Vec6 u;
        u.head<3>() = result_.weak[k].rotation;
        u.tail<3>() = R_ * result_.weak[k].translation;  // world frame, as the pose rows
        Tp -= u * u.transpose();
      }
      A = Tp * A * Tp.transpose();
      b = Tp * b;
    }
    // Gauss-Newton step on the MAP cost (information form of the iterated Kalman update).
    Vec12 dx;
    dx.segment<3>(0) = so3_log(R0.transpose() * R_);
    dx.segment<3>(3) = p_ - p0;
    dx.segment<3>(6) = v_ - v0;
    dx.segment<3>(9) = w_ - w0;
    Vec12 step;
    if (sweep) {
      step = sweep_step(P0inv, dx, inv_s2);
    } else {
      S = P0inv;
      S.topLeftCorner<6, 6>() += A * inv_s2;
      Vec12 g = P0inv * dx;
      g.head<6>() += b * inv_s2;
      step = -S.ldlt().solve(g);
    }
    R_ = R_ * so3_exp(step.segment<3>(0));
    p_ += step.segment<3>(3);
    v_ += step.segment<3>(6);
    w_ += step.segment<3>(9);
    const bool conv = step.segment<3>(0).norm() < config_.converge_rotation &&
                      step.segment<3>(3).norm() < config_.converge_translation;
    if (conv) {
      if (fresh || associations >= max_assoc) {
        result_.converged = true;
        break;
      }
      need_assoc = true;
    }
  }
  if (sweep && sweep_solved_) {
    // n is this sweep's only: the filter keeps the state's marginal covariance.
    P_ = S21_.ldlt().solve(Mat21::Identity()).topLeftCorner<12, 12>();
  } else {
    P_ = S.ldlt().solve(Mat12::Identity());
  }
  P_ = 0.5 * (P_ + P_.transpose());
  R_ = geometry::nearest_rotation(R_);
}

void IeskfOdometry::insert_map() {
  downsampler_.run(deskewed_.data(), deskewed_.size(), config_.map_voxel_factor * voxel_, insert_);
  const Eigen::Matrix3f Rf = R_.cast<float>();
  const Eigen::Vector3f pf = p_.cast<float>();
  for (std::uint32_t i : insert_) map_.insert(Rf * deskewed_[i] + pf);
}

const OdometryResult& IeskfOdometry::process(const LidarScan& scan) {
  load_points(scan);
  result_.frame_id = scan.frame_id;
  result_.first_scan = !initialised_;
  if (!initialised_) {
    choose_voxel_size();
    choose_line_spacing();
    P_.setZero();
    P_.block<3, 3>(0, 0) = Mat3::Identity() * 1e-8;
    P_.block<3, 3>(3, 3) = Mat3::Identity() * 1e-8;
    P_.block<3, 3>(6, 6) = Mat3::Identity() * config_.init_velocity_sigma * config_.init_velocity_sigma;
    P_.block<3, 3>(9, 9) = Mat3::Identity() * config_.init_rate_sigma * config_.init_rate_sigma;
  }
  result_.voxel_size = voxel_;
  result_.line_spacing_deg = geometry::rad2deg(line_spacing_);

  // Source points: voxel downsample of the raw points, stride-capped.
  downsampler_.run(raw_.data(), raw_.size(), config_.source_voxel_factor * voxel_, source_);
  if (source_.size() > config_.max_source_points) {
    const std::size_t n = source_.size();
    const std::size_t m = config_.max_source_points;
    for (std::size_t j = 0; j < m; ++j) source_[j] = source_[j * n / m];
    source_.resize(m);
  }
  result_.source_points = static_cast<int>(source_.size());

  const bool second = initialised_ && !seeded_;
  if (initialised_) {
    double dt = static_cast<double>(result_.stamp_ns - last_stamp_ns_) * 1e-9;
    if (!(dt > 1e-4)) dt = config_.nominal_scan_period;
    propagate(dt);
    if (second) {
      // The first scan entered the map before any motion was known (not deskewed). With the second
      // scan, the twist becomes observable: alternate "deskew the first scan with the current twist,
      // rebuild the map from it" and "register the second scan", a few times.
      const Mat3 R0 = R_;
      const Vec3 p0 = p_, v0 = v_, w0 = w_;
      const Mat12 P0 = P_;
      for (int pass = 0; pass < 3; ++pass) {
        const Eigen::Vector3f vb = config_.deskew ? Eigen::Vector3f(v_.cast<float>()) : Eigen::Vector3f::Zero();  // world = first LiDAR frame
        const Eigen::Vector3f wf = config_.deskew ? Eigen::Vector3f(w_.cast<float>()) : Eigen::Vector3f::Zero();
        first_deskewed_.resize(first_raw_.size());
        deskew(first_raw_.data(), first_tau_.data(), first_raw_.size(), vb, wf, first_deskewed_.data());
        map_.clear(voxel_);
        downsampler_.run(first_deskewed_.data(), first_deskewed_.size(), config_.map_voxel_factor * voxel_, insert_);
        for (std::uint32_t i : insert_) map_.insert(first_deskewed_[i]);
        // Every pass starts from the same prior; only the map (the first scan's deskew) changes.
        // (Keeping the previous pass's twist as the prior mean would add the same correction again.)
        R_ = R0;
        p_ = p0;
        v_ = v0;
        w_ = w0;
        P_ = P0;
        update();
      }
      seeded_ = true;
    } else {
      update();
    }
  } else {
    first_raw_.assign(raw_.begin(), raw_.end());
    first_tau_.assign(tau_.begin(), tau_.end());
    result_.matched_points = 0;
    result_.iterations = 0;
    result_.converged = true;
    result_.degenerate = false;
    result_.weak_count = 0;
  }

  // Deskew the whole cloud with the final twist.
  deskewed_.resize(raw_.size());
  Eigen::Vector3f v_final = config_.deskew ? Eigen::Vector3f((R_.transpose() * v_).cast<float>()) : Eigen::Vector3f::Zero();
  Eigen::Vector3f w_final = config_.deskew ? Eigen::Vector3f(w_.cast<float>()) : Eigen::Vector3f::Zero();
  Eigen::Vector3f a_final = Eigen::Vector3f::Zero();
  if (config_.deskew && config_.deskew_within_sweep) {
    v_final += dv_.cast<float>();
    w_final += dw_.cast<float>();
    a_final = a_.cast<float>();
  }
  if (a_final.squaredNorm() > 0.0f)
    deskew(raw_.data(), tau_.data(), raw_.size(), v_final, w_final, a_final, deskewed_.data());
  else
    deskew(raw_.data(), tau_.data(), raw_.size(), v_final, w_final, deskewed_.data());
  insert_map();

  last_stamp_ns_ = result_.stamp_ns;
  initialised_ = true;
  result_.T_world_lidar.linear() = R_;
  result_.T_world_lidar.translation() = p_;
  result_.velocity_world = v_;
  result_.angular_velocity = w_;
  result_.deskew_velocity = dv_;
  result_.deskew_rate = dw_;
  result_.angular_acceleration = a_;
  result_.pose_covariance = P_.topLeftCorner<6, 6>();
  result_.map_voxels = map_.size();
  return result_;
}

}  // namespace galibr::lidar
