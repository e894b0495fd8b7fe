#include "core/camera/monocular_sfm.hpp"

#include "core/camera/triangulation.hpp"
#include "core/geometry/se3.hpp"

#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <unordered_set>

namespace galibr::camera {

namespace {
// Reorders `v` (the caller's scratch buffer: no copy on the per-frame path).
double quantile_of(std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * v.size()));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}
// Rotation R (b_cur ~ R * b_last) fitted to unit bearings by SVD (Kabsch), over the pairs whose
// residual is at most max_resid (all pairs when resid is null).
Mat3 fit_rotation(const std::vector<Vec3>& last, const std::vector<Vec3>& cur, const std::vector<double>* resid,
                  double max_resid) {
  Mat3 H = Mat3::Zero();
  for (std::size_t i = 0; i < last.size(); ++i)
    if (resid == nullptr || (*resid)[i] <= max_resid) H += cur[i] * last[i].transpose();
  Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) D(2, 2) = -1;
  return svd.matrixU() * D * svd.matrixV().transpose();
}
}  // namespace

MonocularSfm::MonocularSfm(const SfmConfig& config, const CameraIntrinsics& intrinsics)
    : config_(config), intrinsics_(intrinsics), tracker_(config.tracker) {
  focal_ = 0.5 * (intrinsics.fx + intrinsics.fy);
  config_.ba.focal_px = focal_;
  // Per-frame buffers sized for the tracker's fixed budget.
  const std::size_t n = static_cast<std::size_t>(std::max(0, config_.tracker.max_features));
  current_xy_.reserve(n);
  flow_.reserve(n);
  bearing_last_.reserve(n);
  bearing_cur_.reserve(n);
  rotation_residual_.reserve(n);
  distorted_px_.reserve(n);
  undistorted_px_.reserve(n);
  K_ = (cv::Mat_<double>(3, 3) << intrinsics.fx, 0, intrinsics.cx, 0, intrinsics.fy, intrinsics.cy, 0, 0, 1);
  if (!intrinsics.distortion.empty()) distortion_ = cv::Mat(intrinsics.distortion, true);
}

Eigen::Vector2d MonocularSfm::normalise(const cv::Point2f& px) const {
  return {(px.x - intrinsics_.cx) / intrinsics_.fx, (px.y - intrinsics_.cy) / intrinsics_.fy};
}

SfmKeyframe MonocularSfm::make_keyframe(std::int64_t stamp_ns, std::uint32_t frame_index,
                                        const Isometry3& T_w_c) {
  SfmKeyframe kf;
  kf.id = next_kf_id_++;
  kf.segment = segment_;
  kf.stamp_ns = stamp_ns;
  kf.frame_index = frame_index;
  kf.T_world_camera = T_w_c;
  const auto& feats = tracker_.features();
  kf.track_ids.reserve(feats.size());
  for (std::size_t i = 0; i < feats.size(); ++i) {
    kf.index[feats[i].id] = static_cast<int>(kf.track_ids.size());
    kf.track_ids.push_back(feats[i].id);
    kf.xy.push_back(current_xy_[i]);
    kf.px.push_back(feats[i].px);
  }
  return kf;
}

void MonocularSfm::start_segment(std::int64_t stamp_ns, std::uint32_t frame_index) {
  while (!window_.empty()) finalize_front();
  points_.clear();
  ++segment_;
  initialized_ = false;
  window_.push_back(make_keyframe(stamp_ns, frame_index, Isometry3::Identity()));
}

void MonocularSfm::restart() {
  while (!window_.empty()) finalize_front();
  points_.clear();
  initialized_ = false;
}

bool MonocularSfm::process(std::int64_t stamp_ns, std::uint32_t frame_index, const cv::Mat& gray) {
  const auto& feats = tracker_.process(gray);
  current_xy_.resize(feats.size());
  if (!distortion_.empty() && !feats.empty()) {
    distorted_px_.clear();
    for (const auto& f : feats) distorted_px_.push_back(f.px);
    cv::undistortPoints(distorted_px_, undistorted_px_, K_, distortion_);
    for (std::size_t i = 0; i < feats.size(); ++i) current_xy_[i] = {undistorted_px_[i].x, undistorted_px_[i].y};
  } else {
    for (std::size_t i = 0; i < feats.size(); ++i) current_xy_[i] = normalise(feats[i].px);
  }
  if (window_.empty()) {
    start_segment(stamp_ns, frame_index);
    return true;
  }
  const SfmKeyframe& last = window_.back();
  std::vector<double>& flow = flow_;
  flow.clear();
  bearing_last_.clear();
  bearing_cur_.clear();
  for (std::size_t i = 0; i < feats.size(); ++i) {
    auto it = last.index.find(feats[i].id);
    if (it == last.index.end()) continue;
    const Eigen::Vector2d& a = last.xy[it->second];
    flow.push_back((current_xy_[i] - a).norm());
    bearing_last_.push_back(Vec3(a.x(), a.y(), 1).normalized());
    bearing_cur_.push_back(Vec3(current_xy_[i].x(), current_xy_[i].y(), 1).normalized());
  }
  if (static_cast<int>(flow.size()) < config_.min_tracks) {
    start_segment(stamp_ns, frame_index);  // tracking lost
    return true;
  }
  if (config_.parallax_without_rotation) {
    // Rotation from all shared tracks, then again from the half with the smaller residual (far
    // points, which move with the rotation only); the parallax is the flow the rotation leaves.
    Mat3 R = fit_rotation(bearing_last_, bearing_cur_, nullptr, 0);
    rotation_residual_.clear();
    for (std::size_t j = 0; j < bearing_last_.size(); ++j)
      rotation_residual_.push_back(std::acos(std::clamp((R * bearing_last_[j]).dot(bearing_cur_[j]), -1.0, 1.0)));
    flow.assign(rotation_residual_.begin(), rotation_residual_.end());
    R = fit_rotation(bearing_last_, bearing_cur_, &rotation_residual_, quantile_of(flow, 0.5));
    for (std::size_t j = 0; j < bearing_last_.size(); ++j) {
      const Vec3 p = R * bearing_last_[j], &q = bearing_cur_[j];
      flow[j] = p.z() > 1e-6 ? std::hypot(p.x() / p.z() - q.x() / q.z(), p.y() / p.z() - q.y() / q.z()) : 1.0;
    }
  }
  const double parallax = quantile_of(flow, config_.parallax_quantile);
  if (parallax < config_.keyframe_parallax) return false;

  if (!initialized_) {
    const SfmKeyframe& first = window_.front();
    std::vector<Eigen::Vector2d> a, b;
    std::vector<std::int64_t> ids;
    for (std::size_t i = 0; i < feats.size(); ++i) {
      auto it = first.index.find(feats[i].id);
      if (it == first.index.end()) continue;
      a.push_back(first.xy[it->second]);
      b.push_back(current_xy_[i]);
      ids.push_back(feats[i].id);
    }
    const TwoViewResult tv = estimate_two_view(a, b, focal_, config_.two_view);
    if (!tv.ok) {
      if (parallax > 4 * config_.keyframe_parallax) start_segment(stamp_ns, frame_index);
      return false;
    }
    const Isometry3 T_w_c1 = first.T_world_camera * tv.T_b_a.inverse();
    window_.push_back(make_keyframe(stamp_ns, frame_index, T_w_c1));
    const int made = triangulate_new(geometry::deg2rad(config_.min_triangulation_deg));
    if (made < config_.min_tracks) {
      window_.pop_back();
      --next_kf_id_;
      for (auto it = points_.begin(); it != points_.end();) it = points_.erase(it);
      if (parallax > 4 * config_.keyframe_parallax) start_segment(stamp_ns, frame_index);
      return false;
    }
    initialized_ = true;
    return true;
  }

  // PnP against the triangulated map.
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (std::size_t i = 0; i < feats.size(); ++i) {
    auto it = points_.find(feats[i].id);
    if (it == points_.end() || !it->second.valid) continue;
    obj.emplace_back(it->second.X.x(), it->second.X.y(), it->second.X.z());
    img.emplace_back(current_xy_[i].x(), current_xy_[i].y());
  }
  bool ok = static_cast<int>(obj.size()) >= config_.min_pnp_inliers;
  Isometry3 T_c_w = last.T_world_camera.inverse();
  if (ok) {
    cv::Mat rvec, tvec;
    cv::Mat Rcv(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Rcv.at<double>(r, c) = T_c_w.linear()(r, c);
    cv::Rodrigues(Rcv, rvec);
    tvec = (cv::Mat_<double>(3, 1) << T_c_w.translation().x(), T_c_w.translation().y(), T_c_w.translation().z());
    std::vector<int> inliers;
    ok = cv::solvePnPRansac(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, true, 200,
                            static_cast<float>(config_.max_reprojection_px / focal_), 0.999, inliers,
                            cv::SOLVEPNP_ITERATIVE);
    ok = ok && static_cast<int>(inliers.size()) >= config_.min_pnp_inliers;
    if (ok) {
      cv::Rodrigues(rvec, Rcv);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) T_c_w.linear()(r, c) = Rcv.at<double>(r, c);
        T_c_w.translation()(r) = tvec.at<double>(r);
      }
      ok = T_c_w.matrix().allFinite();
    }
  }
  if (!ok) {
    start_segment(stamp_ns, frame_index);
    return true;
  }
  window_.push_back(make_keyframe(stamp_ns, frame_index, T_c_w.inverse()));
  triangulate_new(geometry::deg2rad(config_.min_triangulation_deg));
  run_window_ba();
  while (static_cast<int>(window_.size()) > config_.window) finalize_front();
  prune_points();
  return true;
}

int MonocularSfm::triangulate_new(double min_angle_rad) {
  const SfmKeyframe& cur = window_.back();
  int made = 0;
  std::vector<Isometry3> poses;
  std::vector<Eigen::Vector2d> obs;
  const double max_err = config_.max_reprojection_px / focal_;
  for (std::size_t i = 0; i < cur.track_ids.size(); ++i) {
    const std::int64_t id = cur.track_ids[i];
    auto pit = points_.find(id);
    if (pit != points_.end() && pit->second.valid) continue;
    poses.clear();
    obs.clear();
    for (const auto& kf : window_) {
      auto it = kf.index.find(id);
      if (it == kf.index.end()) continue;
      poses.push_back(kf.T_world_camera.inverse());
      obs.push_back(kf.xy[it->second]);
    }
    if (poses.size() < 2) continue;
    const TriangulationResult tr = triangulate(poses, obs);
    if (!tr.ok || tr.max_angle_rad < min_angle_rad || tr.max_error_norm > max_err) continue;
    points_[id] = MapPoint{tr.X_world, true};
    ++made;
  }
  return made;
}

void MonocularSfm::run_window_ba() {
  if (window_.size() < 3) return;
  BaProblem prob;
  std::unordered_map<std::int64_t, int> point_index;
  std::vector<std::int64_t> point_ids;
  for (std::size_t k = 0; k < window_.size(); ++k) {
    prob.T_cam_world.push_back(window_[k].T_world_camera.inverse());
    prob.pose_fixed.push_back(k == 0);
  }
  for (std::size_t k = 0; k < window_.size(); ++k) {
    const auto& kf = window_[k];
    for (std::size_t i = 0; i < kf.track_ids.size(); ++i) {
      auto pit = points_.find(kf.track_ids[i]);
      if (pit == points_.end() || !pit->second.valid) continue;
      auto [it, inserted] = point_index.try_emplace(kf.track_ids[i], static_cast<int>(prob.points.size()));
      if (inserted) {
        prob.points.push_back(pit->second.X);
        point_ids.push_back(kf.track_ids[i]);
      }
      prob.observations.push_back(BaObservation{static_cast<int>(k), it->second, kf.xy[i]});
    }
  }
  if (prob.observations.empty()) return;
  const double base_before = (window_[1].T_world_camera.translation() - window_[0].T_world_camera.translation()).norm();
  bundle_adjust(prob, config_.ba);
  // Gauge: the first pose is fixed; restore the scale of the first window step.
  const Isometry3 T_w_c0 = prob.T_cam_world[0].inverse();
  const double base_after = (prob.T_cam_world[1].inverse().translation() - T_w_c0.translation()).norm();
  const double f = base_after > 1e-12 ? base_before / base_after : 1.0;
  auto rescale = [&](const Vec3& p_w) { return T_w_c0.translation() + f * (p_w - T_w_c0.translation()); };
  for (std::size_t k = 1; k < window_.size(); ++k) {
    Isometry3 T = prob.T_cam_world[k].inverse();
    T.translation() = rescale(T.translation());
    window_[k].T_world_camera = T;
  }
  for (std::size_t j = 0; j < prob.points.size(); ++j) points_[point_ids[j]].X = rescale(prob.points[j]);
  // Outlier tracks: any window observation far off after BA invalidates the point.
  const double max_err = 3 * config_.max_reprojection_px / focal_;
  double s2 = 0;
  int n = 0;
  for (const auto& o : prob.observations) {
    const std::int64_t id = point_ids[o.point];
    MapPoint& mp = points_[id];
    const Eigen::Vector2d r = reprojection_residual(window_[o.pose].T_world_camera.inverse(), mp.X, o.xy);
    if (r.norm() > max_err) mp.valid = false;
    else { s2 += r.squaredNorm(); ++n; }
  }
  last_ba_rms_px_ = n ? std::sqrt(s2 / n) * focal_ : -1;
}

void MonocularSfm::finalize_front() {
  const SfmKeyframe& kf = window_.front();
  // A segment's lone first keyframe (never initialised) carries no geometry; drop it.
  const bool has_geometry = initialized_ || window_.size() > 1;
  if (has_geometry) {
    FinalKeyframe out;
    out.id = kf.id;
    out.segment = kf.segment;
    out.stamp_ns = kf.stamp_ns;
    out.frame_index = kf.frame_index;
    out.T_world_camera = kf.T_world_camera;
    const Isometry3 T_c_w = kf.T_world_camera.inverse();
    for (std::size_t i = 0; i < kf.track_ids.size(); ++i) {
      auto pit = points_.find(kf.track_ids[i]);
      if (pit == points_.end() || !pit->second.valid) continue;
      out.points_camera.push_back(T_c_w * pit->second.X);
      out.points_px.push_back(kf.px[i]);
    }
    finalized_.push_back(std::move(out));
  }
  window_.pop_front();
}

void MonocularSfm::prune_points() {
  std::unordered_set<std::int64_t> live;
  for (const auto& kf : window_)
    for (auto id : kf.track_ids) live.insert(id);
  for (const auto& f : tracker_.features()) live.insert(f.id);
  for (auto it = points_.begin(); it != points_.end();) {
    if (!live.count(it->first)) it = points_.erase(it);
    else ++it;
  }
}

void MonocularSfm::flush() {
  while (!window_.empty()) finalize_front();
  points_.clear();
  initialized_ = false;
}

std::vector<FinalKeyframe> MonocularSfm::take_finalized() {
  std::vector<FinalKeyframe> out;
  out.swap(finalized_);
  return out;
}

}  // namespace galibr::camera
