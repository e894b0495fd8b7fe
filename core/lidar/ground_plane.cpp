#include "core/lidar/ground_plane.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>

namespace galibr::lidar {

GroundPlaneEstimator::GroundPlaneEstimator(const GroundPlaneConfig& config) : config_(config) {
  cand_.reserve(std::max<std::size_t>(config_.max_candidates, 16));
}

std::uint32_t GroundPlaneEstimator::next() {
  std::uint32_t x = state_;
  x ^= x << 13;
  x ^= x >> 17;
  x ^= x << 5;
  state_ = x;
  return x;
}

const GroundPlane& GroundPlaneEstimator::fit(const Eigen::Vector3f* pts, const PointLabel* labels, std::size_t n) {
  plane_ = GroundPlane{};
  state_ = config_.seed ? config_.seed : 1u;
  cand_.clear();
  for_each_plane_candidate(config_, pts, labels, n, config_.max_candidates,
                           [&](std::size_t i) { cand_.push_back(pts[i]); });
  const int m = static_cast<int>(cand_.size());
  plane_.candidates = m;
  if (m < std::max(3, config_.min_inliers)) return plane_;

  const float th = static_cast<float>(config_.inlier_threshold);
  const std::size_t score_stride =
      config_.score_candidates > 0 ? std::max<std::size_t>(1, cand_.size() / config_.score_candidates) : 1;
  int best = -1;
  Eigen::Vector3f best_n = Eigen::Vector3f::UnitZ();
  float best_d = 0;
  for (int it = 0; it < config_.iterations; ++it) {
    const Eigen::Vector3f& a = cand_[next() % static_cast<std::uint32_t>(m)];
    const Eigen::Vector3f& b = cand_[next() % static_cast<std::uint32_t>(m)];
    const Eigen::Vector3f& c = cand_[next() % static_cast<std::uint32_t>(m)];
    Eigen::Vector3f nrm = (b - a).cross(c - a);
    const float len = nrm.norm();
    if (len < 1e-6f) continue;
    nrm /= len;
    const float d = -nrm.dot(a);
    int count = 0;
    for (std::size_t j = 0; j < cand_.size(); j += score_stride) count += std::abs(nrm.dot(cand_[j]) + d) < th;
    if (count > best) {
      best = count;
      best_n = nrm;
      best_d = d;
    }
  }
  // best counts the scored subset: scale it to all candidates for the early rejection.
  if (best < 0 || static_cast<std::size_t>(best) * score_stride < static_cast<std::size_t>(config_.min_inliers))
    return plane_;
  // Least-squares refit (PCA) on the inliers, twice (inliers re-selected with the refined plane).
  Eigen::Vector3d nrm = best_n.cast<double>();
  double d = best_d;
  int inliers = 0;
  double rms = 0;
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();
    int k = 0;
    for (const auto& p : cand_) {
      const Eigen::Vector3d q = p.cast<double>();
      if (std::abs(nrm.dot(q) + d) >= config_.inlier_threshold) continue;
      s += q;
      ss.noalias() += q * q.transpose();
      ++k;
    }
    if (k < 3) return plane_;
    const Eigen::Vector3d mean = s / k;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(ss / k - mean * mean.transpose());
    nrm = es.eigenvectors().col(0).normalized();
    d = -nrm.dot(mean);
    inliers = k;
    rms = std::sqrt(std::max(0.0, es.eigenvalues()(0)));
  }
  if (d < 0) {
    nrm = -nrm;
    d = -d;
  }
  plane_.normal = nrm;
  plane_.d = d;
  plane_.inliers = inliers;
  plane_.rms = rms;
  plane_.valid = inliers >= config_.min_inliers &&
                 static_cast<double>(inliers) >= config_.min_inlier_ratio * static_cast<double>(m);
  return plane_;
}

}  // namespace galibr::lidar
