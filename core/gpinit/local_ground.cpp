#include "core/gpinit/local_ground.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace galibr::gpinit {

namespace {

double angle(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// The LiDAR ground points of `kf` within sqrt(r2) of x measured across the index's up direction
// (the cells around x's cell), into `nb`.
void horizontal_neighbours(const GpKeyframe& kf, const GroundIndex& index, const Vec3& x, double r2,
                           std::vector<int>& nb) {
  std::int64_t xi, xj;
  index.cell_of(x, &xi, &xj);
  nb.clear();
  for (std::int64_t di = -1; di <= 1; ++di)
    for (std::int64_t dj = -1; dj <= 1; ++dj) {
      const GroundIndex::Entry key{xi + di, xj + dj, -1};
      const auto range = std::equal_range(index.entries.begin(), index.entries.end(), key, GroundIndex::before);
      for (auto it = range.first; it != range.second; ++it) {
        Vec3 dv = kf.lidar_ground[it->point] - x;
        dv -= dv.dot(index.up) * index.up;
        if (dv.squaredNorm() < r2) nb.push_back(it->point);
      }
    }
}

}  // namespace

// Local LiDAR ground plane under the camera's ground points (all in the LiDAR frame): the LiDAR
// ground points within `radius` of a camera ground point, measured along the ground.
bool local_plane(const GpKeyframe& kf, GroundIndex& index, const std::vector<Vec3>& cam_pts_l, double radius,
                 int min_pts, Vec3* n, double* d) {
  if (kf.lidar_ground.empty() || cam_pts_l.empty() || !(radius > 0)) return false;
  if (!index.built) index.build(kf, radius);
  const Vec3 up = index.up;
  const double r2 = radius * radius;
  std::vector<double> weight(kf.lidar_ground.size(), 0.0);
  std::vector<int> nb;
  for (const Vec3& c : cam_pts_l) {
    horizontal_neighbours(kf, index, c, r2, nb);
    for (int j : nb) weight[j] = 1.0;
  }
  int count = 0;
  double wsum = 0;
  Vec3 mean = Vec3::Zero();
  for (std::size_t k = 0; k < weight.size(); ++k)
    if (weight[k] > 0) { ++count; wsum += weight[k]; mean += weight[k] * kf.lidar_ground[k]; }
  if (count < min_pts) return false;
  mean /= wsum;
  Mat3 C = Mat3::Zero();
  for (std::size_t k = 0; k < weight.size(); ++k)
    if (weight[k] > 0) C += weight[k] * (kf.lidar_ground[k] - mean) * (kf.lidar_ground[k] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> es(C);
  Vec3 nn = es.eigenvectors().col(0);
  if (nn.dot(up) < 0) nn = -nn;
  if (angle(nn, up) > 0.35) return false;  // not a ground patch
  *n = nn;
  *d = -nn.dot(mean);
  return true;
}

// Pointwise ground row: every camera ground point (LiDAR frame, `cam_pts_l`) against the plane
// through the LiDAR ground within `radius` of that point alone, i.e. the LiDAR surface at the
// point; averaged over the points with at least `min_pts` neighbours. Returns the mean normal, the
// mean of n_i . q_i (q_i = the camera point's own vector, R_l_c p_i, which the scale multiplies)
// and the mean plane offset d_i; false when fewer than 3 points have a local plane.
bool pointwise_ground(const GpKeyframe& kf, GroundIndex& index, const std::vector<Vec3>& cam_pts_l,
                      const std::vector<Vec3>& cam_vec_l, double radius, int min_pts, Vec3* n_mean,
                      double* nq_mean, double* d_mean) {
  if (kf.lidar_ground.empty() || cam_pts_l.empty() || !(radius > 0)) return false;
  if (!index.built) index.build(kf, radius);
  const Vec3 up = index.up;
  const double r2 = radius * radius;
  Vec3 ns = Vec3::Zero();
  double nqs = 0, ds = 0;
  int used = 0;
  std::vector<int> nb;
  for (std::size_t c = 0; c < cam_pts_l.size(); ++c) {
    horizontal_neighbours(kf, index, cam_pts_l[c], r2, nb);
    if (static_cast<int>(nb.size()) < min_pts) continue;
    Vec3 mean = Vec3::Zero();
    for (int j : nb) mean += kf.lidar_ground[j];
    mean /= static_cast<double>(nb.size());
    Mat3 C = Mat3::Zero();
    for (int j : nb) C += (kf.lidar_ground[j] - mean) * (kf.lidar_ground[j] - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Mat3> es(C);
    // A neighbourhood on one scan line fixes no plane: its two largest spreads must both be real.
    if (es.eigenvalues()(1) < 0.05 * es.eigenvalues()(2)) continue;
    Vec3 nn = es.eigenvectors().col(0);
    if (nn.dot(up) < 0) nn = -nn;
    if (angle(nn, up) > 0.35) continue;
    ns += nn;
    nqs += nn.dot(cam_vec_l[c]);
    ds += -nn.dot(mean);
    ++used;
  }
  if (used < 3) return false;
  *n_mean = ns / used;
  *nq_mean = nqs / used;
  *d_mean = ds / used;
  return true;
}

}  // namespace galibr::gpinit
