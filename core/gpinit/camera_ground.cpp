#include "core/gpinit/camera_ground.hpp"

#include "core/geometry/se3.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <random>

namespace galibr::gpinit {

namespace {

struct Plane {
  Vec3 n = Vec3::Zero();
  double d = 0;
};

// Orients the plane so its normal points to the camera side (d > 0).
Plane oriented(Vec3 n, double d) {
  if (d < 0) { n = -n; d = -d; }
  return {n, d};
}

bool acceptable(const Plane& p, const Vec3& v, const CameraGroundConfig& c) {
  const double tilt = std::acos(std::clamp(-p.n.y(), -1.0, 1.0));
  if (tilt > geometry::deg2rad(c.max_tilt_deg)) return false;
  if (v.squaredNorm() > 0.5 && std::abs(p.n.dot(v)) > std::sin(geometry::deg2rad(c.max_motion_angle_deg))) return false;
  return p.d > 0;
}

double band(const Vec3& x, const CameraGroundConfig& c) { return c.inlier_base_m + c.inlier_per_m * x.z(); }

Plane weighted_fit(const std::vector<Vec3>& pts, const std::vector<double>& w) {
  double sw = 0;
  Vec3 mean = Vec3::Zero();
  for (std::size_t i = 0; i < pts.size(); ++i) { mean += w[i] * pts[i]; sw += w[i]; }
  mean /= sw;
  Mat3 C = Mat3::Zero();
  for (std::size_t i = 0; i < pts.size(); ++i) C += w[i] * (pts[i] - mean) * (pts[i] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> es(C);
  const Vec3 n = es.eigenvectors().col(0);
  return oriented(n, -n.dot(mean));
}

}  // namespace

CameraGroundPlane fit_camera_ground(const std::vector<Vec3>& points, const Vec3& motion_dir,
                                    const CameraGroundConfig& c) {
  CameraGroundPlane out;
  std::vector<Vec3> cand;
  for (const auto& p : points)
    if (p.allFinite() && p.z() >= c.min_depth_m && p.z() <= c.max_depth_m && p.y() >= c.min_below_m) cand.push_back(p);
  out.candidates = static_cast<int>(cand.size());
  if (out.candidates < c.min_inliers) {
    out.why = "too few ground candidates";
    return out;
  }
  std::mt19937 rng(c.seed);
  std::uniform_int_distribution<std::size_t> pick(0, cand.size() - 1);
  Plane best;
  double best_score = -1;
  for (int it = 0; it < c.iterations; ++it) {
    const std::size_t i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) continue;
    const Vec3 n0 = (cand[j] - cand[i]).cross(cand[k] - cand[i]);
    if (n0.norm() < 1e-9) continue;
    const Vec3 n = n0.normalized();
    const Plane p = oriented(n, -n.dot(cand[i]));
    if (!acceptable(p, motion_dir, c)) continue;
    double score = 0;
    for (const auto& x : cand) {
      const double r = std::abs(p.n.dot(x) + p.d), b = band(x, c);
      if (r < b) score += 1.0 - (r / b) * (r / b);  // MSAC-like: prefers tight planes
      else if (p.n.dot(x) + p.d < -c.below_band_factor * b) score -= c.below_penalty;  // seen through the ground
    }
    if (score > best_score) { best_score = score; best = p; }
  }
  if (best_score < 0) {
    out.why = "no plane compatible with an upright camera moving along it";
    return out;
  }
  Plane p = best;
  std::vector<Vec3> in;
  for (int refit = 0; refit < 3; ++refit) {
    in.clear();
    std::vector<double> w;
    for (const auto& x : cand) {
      const double b = band(x, c);
      if (std::abs(p.n.dot(x) + p.d) < b) { in.push_back(x); w.push_back(1.0 / (b * b)); }
    }
    if (static_cast<int>(in.size()) < c.min_inliers) break;
    p = weighted_fit(in, w);
  }
  out.inliers = static_cast<int>(in.size());
  if (out.inliers < c.min_inliers || out.inliers < c.min_inlier_fraction * out.candidates) {
    out.why = "plane has too little support";
    return out;
  }
  if (!acceptable(p, motion_dir, c)) {
    out.why = "refitted plane fails the upright/motion check";
    return out;
  }
  double s2 = 0;
  for (const auto& x : in) s2 += std::pow(p.n.dot(x) + p.d, 2);
  out.rms_m = std::sqrt(s2 / in.size());
  out.normal = p.n;
  out.d = p.d;
  out.inlier_points = std::move(in);
  out.valid = true;
  return out;
}

}  // namespace galibr::gpinit
