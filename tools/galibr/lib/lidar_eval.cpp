#include "tools/galibr/lib/lidar_eval.hpp"

#include "core/geometry/se3.hpp"

#include <algorithm>
#include <cmath>

namespace galibr::tools {

namespace {
// Path length of the reference from its first pose to each pose (the segments' length measure).
std::vector<double> path_lengths(const std::vector<Isometry3>& ref, std::size_t n) {
  std::vector<double> cum(n, 0.0);
  for (std::size_t k = 1; k < n; ++k)
    cum[k] = cum[k - 1] + (ref[k].translation() - ref[k - 1].translation()).norm();
  return cum;
}
}  // namespace

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

DriftFigures drift_figures(const std::vector<Isometry3>& est, const std::vector<Isometry3>& ref) {
  DriftFigures f;
  const std::size_t n = std::min(est.size(), ref.size());
  if (n < 2) return f;
  const std::vector<double> cum = path_lengths(ref, n);
  f.path_length_m = cum[n - 1];
  const Isometry3 rel_ref = ref[0].inverse() * ref[n - 1];
  const Isometry3 rel_est = est[0].inverse() * est[n - 1];
  const Isometry3 err = rel_ref.inverse() * rel_est;
  f.endpoint_error_m = err.translation().norm();
  f.rotation_error_deg = geometry::rad2deg(Eigen::AngleAxisd(err.linear()).angle());
  if (f.path_length_m > 1e-6) {
    f.endpoint_error_percent = 100.0 * f.endpoint_error_m / f.path_length_m;
    f.rotation_deg_per_m = f.rotation_error_deg / f.path_length_m;
  }
  // Relative error over segments of ~10 m (KITTI-style, one length), falling back to the whole path.
  const double seg = std::min(10.0, f.path_length_m);
  double sum = 0;
  int count = 0;
  for (std::size_t i = 0; i < n && seg > 1e-6; ++i) {
    std::size_t j = i;
    while (j < n && cum[j] - cum[i] < seg) ++j;
    if (j >= n) break;
    const Isometry3 e = (ref[i].inverse() * ref[j]).inverse() * (est[i].inverse() * est[j]);
    sum += 100.0 * e.translation().norm() / (cum[j] - cum[i]);
    ++count;
  }
  f.rpe_percent = count ? sum / count : f.endpoint_error_percent;
  return f;
}

std::vector<SegmentErrors> segment_errors(const std::vector<Isometry3>& est, const std::vector<Isometry3>& ref,
                                          const std::vector<double>& lengths_m) {
  std::vector<SegmentErrors> out(lengths_m.size() + 1);
  const std::size_t n = std::min(est.size(), ref.size());
  const std::vector<double> cum = path_lengths(ref, n);
  SegmentErrors& all = out.back();
  for (std::size_t l = 0; l < lengths_m.size(); ++l) {
    SegmentErrors& s = out[l];
    s.length_m = lengths_m[l];
    if (!(s.length_m > 0)) continue;
    std::size_t j = 0;
    for (std::size_t i = 0; i < n; ++i) {
      j = std::max(j, i);
      while (j < n && cum[j] - cum[i] < s.length_m) ++j;
      if (j >= n) break;
      const Isometry3 e = (ref[i].inverse() * ref[j]).inverse() * (est[i].inverse() * est[j]);
      const double t = 100.0 * e.translation().norm() / s.length_m;
      const double r = geometry::rad2deg(Eigen::AngleAxisd(e.linear()).angle()) / s.length_m;
      s.translation_percent += t;
      s.rotation_deg_per_m += r;
      ++s.count;
      all.translation_percent += t;
      all.rotation_deg_per_m += r;
      ++all.count;
    }
    if (s.count > 0) {
      s.translation_percent /= s.count;
      s.rotation_deg_per_m /= s.count;
    }
  }
  if (all.count > 0) {
    all.translation_percent /= all.count;
    all.rotation_deg_per_m /= all.count;
  }
  return out;
}

}  // namespace galibr::tools
