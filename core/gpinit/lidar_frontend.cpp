#include "core/gpinit/lidar_frontend.hpp"

#include "core/geometry/se3.hpp"
#include "core/lidar/deskew.hpp"

#include <algorithm>
#include <cmath>

namespace galibr::gpinit {

namespace {

// The window's input for one scan: its odometry pose and its plane.
GroundSample ground_sample(std::int64_t stamp_ns, const Isometry3& T_world_lidar, const lidar::GroundPlane& plane,
                           bool degenerate) {
  GroundSample s;
  s.stamp_ns = stamp_ns;
  s.R_world_sensor = T_world_lidar.linear();
  s.p_world_sensor = T_world_lidar.translation();
  s.has_ground = plane.valid;
  s.normal = plane.normal;
  s.offset = plane.d;
  s.degenerate = degenerate;
  return s;
}

// Rotation taking the unit normal n onto +z (minimal rotation).
Mat3 level_from_normal(const Vec3& n) {
  return Eigen::Quaterniond::FromTwoVectors(n.normalized(), Vec3::UnitZ()).toRotationMatrix();
}

}  // namespace

LidarFrontend::LidarFrontend(const LidarFrontendConfig& config)
    : config_(config),
      odometry_(config.odometry),
      travel_(config.travel),
      clusterer_(config.clusters),
      plane_(config.plane),
      window_(config.window),
      late_plane_(config.plane) {
  const std::size_t cap = std::max<std::size_t>(config.plane.max_candidates, 16);
  late_raw_.reserve(cap);
  late_pts_.reserve(cap);
  late_tau_.reserve(cap);
  late_labels_.assign(cap, lidar::PointLabel::kGround);
}

void LidarFrontend::reset() {
  odometry_.reset();
  window_.reset();
  result_ = LidarFrameResult{};
  have_level_ = false;
  R_level_.setIdentity();
  have_prev_ = false;
  have_late_ = have_before_late_ = false;
  late_raw_.clear();
  late_tau_.clear();
}

std::size_t LidarFrontend::memory_bytes() const {
  return odometry_.memory_bytes() + travel_.memory_bytes() + clusterer_.memory_bytes() + plane_.memory_bytes() +
         window_.memory_bytes() + late_plane_.memory_bytes() +
         (late_raw_.capacity() + late_pts_.capacity()) * sizeof(Eigen::Vector3f) + late_tau_.capacity() * sizeof(float) +
         late_labels_.capacity() * sizeof(lidar::PointLabel) + sizeof(*this);
}

const LidarFrameResult& LidarFrontend::process(const LidarScan& scan) {
  result_.odometry = odometry_.process(scan);
  const auto& pts = odometry_.deskewed();

  // Ground segmentation, levelled by the last good plane (a first pass levels the very first scan).
  const Mat3 R_level = (config_.level_with_last_plane && have_level_) ? R_level_ : Mat3::Identity();
  result_.ground = travel_.segment(pts.data(), pts.size(), R_level);
  result_.plane = plane_.fit(pts.data(), travel_.labels().data(), pts.size());
  if (config_.level_with_last_plane && !have_level_ && result_.plane.valid) {
    const Mat3 R1 = level_from_normal(result_.plane.normal);
    if ((R1 - Mat3::Identity()).norm() > 1e-3) {
      result_.ground = travel_.segment(pts.data(), pts.size(), R1);
      result_.plane = plane_.fit(pts.data(), travel_.labels().data(), pts.size());
    }
  }
  if (result_.plane.valid) {
    R_level_ = level_from_normal(result_.plane.normal);
    have_level_ = true;
  }

  if (config_.clusters_enabled) clusterer_.run(pts.data(), travel_.labels().data(), pts.size());
  result_.clusters = static_cast<int>(clusterer_.clusters().size());

  // Pose to ground for this scan (heading from its own motion since the previous scan).
  const Isometry3& T = result_.odometry.T_world_lidar;
  Vec3 motion = have_prev_ ? Vec3(T.linear().transpose() * (T.translation() - prev_pose_.translation()))
                           : Vec3(result_.odometry.velocity_world);
  if (motion.norm() < 1e-6) motion = T.linear().transpose() * result_.odometry.velocity_world;
  result_.has_ground_pose = result_.plane.valid;
  if (result_.plane.valid) {
    result_.T_lidar_ground = sensor_from_ground(result_.plane.normal, result_.plane.d, motion);
    result_.height = result_.plane.d;
    result_.roll = lidar::plane_roll(result_.plane.normal);
    result_.pitch = lidar::plane_pitch(result_.plane.normal);
  }
  prev_pose_ = T;
  have_prev_ = true;

  if (!config_.window_centred_twist) {
    result_.window_plane = result_.plane;
    result_.window = window_.add(
        ground_sample(result_.odometry.stamp_ns, T, result_.plane, result_.odometry.degenerate));
    return result_;
  }
  // One scan late: the previous scan's plane with the centred twist, then keep this scan for the next.
  if (have_late_) {
    const GroundSample sample = late_sample(T, result_.odometry.stamp_ns);
    result_.window_plane = late_plane_.last();
    result_.window = window_.add(sample);
  } else {
    result_.window_plane = lidar::GroundPlane{};
    result_.window = window_.status();
  }
  before_late_pose_ = late_pose_;
  before_late_stamp_ns_ = late_stamp_ns_;
  have_before_late_ = have_late_;
  store_late(scan);
  return result_;
}

void LidarFrontend::store_late(const LidarScan& scan) {
  // This scan's ground candidates as the plane estimator would select them (ground label, horizontal
  // radius, uniform stride to at most max_candidates), kept raw with their times from the sweep middle.
  const auto& pts = odometry_.deskewed();
  const auto& labels = travel_.labels();
  const auto& src = odometry_.source_index();
  const std::size_t n = std::min({pts.size(), labels.size(), src.size()});
  const double t_mid = 1e-9 * static_cast<double>(result_.odometry.stamp_ns - scan.stamp_ns);
  late_raw_.clear();
  late_tau_.clear();
  lidar::for_each_plane_candidate(config_.plane, pts.data(), labels.data(), n, late_raw_.capacity(), [&](std::size_t i) {
    const LidarPoint& q = scan.points[src[i]];
    late_raw_.emplace_back(q.x, q.y, q.z);
    late_tau_.push_back(static_cast<float>(static_cast<double>(q.time_s) - t_mid));
  });
  late_pose_ = result_.odometry.T_world_lidar;
  late_stamp_ns_ = result_.odometry.stamp_ns;
  late_degenerate_ = result_.odometry.degenerate;
  have_late_ = true;
}

GroundSample LidarFrontend::late_sample(const Isometry3& T_next, std::int64_t stamp_next_ns) {
  // Centred twist of scan k-1 (body frame) from the poses k-2 and k; one-sided (k-1, k) without k-2.
  const Isometry3& T0 = have_before_late_ ? before_late_pose_ : late_pose_;
  const std::int64_t t0 = have_before_late_ ? before_late_stamp_ns_ : late_stamp_ns_;
  const double dt = 1e-9 * static_cast<double>(stamp_next_ns - t0);
  Vec3 w = Vec3::Zero(), v = Vec3::Zero();
  if (dt > 0 && config_.odometry.deskew) {
    // Body-frame rotation increments; the increment's axis is the same in the frames on both its ends.
    Vec3 phi = geometry::so3_log(late_pose_.linear().transpose() * T_next.linear());
    if (have_before_late_) phi += geometry::so3_log(T0.linear().transpose() * late_pose_.linear());
    w = phi / dt;
    v = late_pose_.linear().transpose() * (T_next.translation() - T0.translation()) / dt;
  }
  const Eigen::Vector3f wf = w.cast<float>(), vf = v.cast<float>();
  late_pts_.resize(late_raw_.size());
  for (std::size_t i = 0; i < late_raw_.size(); ++i) late_pts_[i] = lidar::deskew_point(late_raw_[i], late_tau_[i], vf, wf);
  const lidar::GroundPlane& pl = late_plane_.fit(late_pts_.data(), late_labels_.data(), late_pts_.size());
  return ground_sample(late_stamp_ns_, late_pose_, pl, late_degenerate_);
}

}  // namespace galibr::gpinit
