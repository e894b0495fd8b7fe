#pragma once
// The LiDAR ground where the camera sees it (GP-init's ground rows, initial_extrinsic.cpp): a
// keyframe's LiDAR ground points indexed along the ground, the local plane under a set of camera
// ground points, and the per-point comparison of camera points with the LiDAR surface at each.
#include "core/gpinit/initial_extrinsic.hpp"
#include "core/types.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace galibr::gpinit {

// A keyframe's LiDAR ground points binned on a grid in the ground's own 2-D coordinates (axes
// orthogonal to the scan's ground normal), cells a little larger than the local radius. Built once
// per solve: the local plane is then found from each camera point's 3 x 3 neighbouring cells
// instead of every LiDAR point against every camera point, on every pass, for every keyframe.
struct GroundIndex {
  Vec3 up = Vec3::UnitZ(), e1 = Vec3::UnitX(), e2 = Vec3::UnitY();
  double cell = 1;
  struct Entry {
    std::int64_t i, j;
    int point;  // index into the keyframe's lidar_ground
  };
  std::vector<Entry> entries;  // sorted by cell
  bool built = false;

  static bool before(const Entry& a, const Entry& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; }
  void cell_of(const Vec3& v, std::int64_t* i, std::int64_t* j) const {
    *i = static_cast<std::int64_t>(std::floor(v.dot(e1) / cell));
    *j = static_cast<std::int64_t>(std::floor(v.dot(e2) / cell));
  }
  void build(const GpKeyframe& kf, double radius) {
    up = kf.n_l;
    e1 = up.unitOrthogonal();
    e2 = up.cross(e1);
    cell = 1.01 * radius;  // > radius: a neighbour within radius is at most one cell away
    entries.clear();
    entries.reserve(kf.lidar_ground.size());
    for (std::size_t k = 0; k < kf.lidar_ground.size(); ++k) {
      Entry e{0, 0, static_cast<int>(k)};
      cell_of(kf.lidar_ground[k], &e.i, &e.j);
      entries.push_back(e);
    }
    std::stable_sort(entries.begin(), entries.end(), before);
    built = true;
  }
};

// Local LiDAR ground plane under the camera's ground points (all in the LiDAR frame): one plane
// through the LiDAR ground points within `radius` (along the ground) of any camera point.
// False: fewer than min_pts neighbours or not a ground patch (normal > 20 deg off the scan's).
bool local_plane(const GpKeyframe& kf, GroundIndex& index, const std::vector<Vec3>& cam_pts_l, double radius,
                 int min_pts, Vec3* n, double* d);

// Pointwise ground row: every camera ground point (LiDAR frame, `cam_pts_l`) against the plane
// through the LiDAR ground within `radius` of that point alone, i.e. the LiDAR surface at the
// point (on ground that is planar over `radius` but not over the whole patch the camera points
// cover: a verge beside a road, a crest, the row is exact where one plane through all is not).
// Averaged over the points with at least `min_pts` neighbours spread over two directions: the
// mean normal, the mean of n_i . q_i (q_i = `cam_vec_l[i]`, the vector the camera scale
// multiplies) and the mean plane offset d_i. False when fewer than 3 points have a local plane.
bool pointwise_ground(const GpKeyframe& kf, GroundIndex& index, const std::vector<Vec3>& cam_pts_l,
                      const std::vector<Vec3>& cam_vec_l, double radius, int min_pts, Vec3* n_mean,
                      double* nq_mean, double* d_mean);

}  // namespace galibr::gpinit
