#include "core/gpinit/lidar_frontend.hpp"

#include <cmath>

namespace galibr::gpinit {

namespace {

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
      window_(config.window) {}

void LidarFrontend::reset() {
  odometry_.reset();
  window_.reset();
  result_ = LidarFrameResult{};
  have_level_ = false;
  R_level_.setIdentity();
  have_prev_ = false;
}

std::size_t LidarFrontend::memory_bytes() const {
  return odometry_.memory_bytes() + travel_.memory_bytes() + clusterer_.memory_bytes() + plane_.memory_bytes() +
         window_.memory_bytes() + sizeof(*this);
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

  GroundSample sample;
  sample.stamp_ns = result_.odometry.stamp_ns;
  sample.R_world_sensor = T.linear();
  sample.p_world_sensor = T.translation();
  sample.has_ground = result_.plane.valid;
  sample.normal = result_.plane.normal;
  sample.offset = result_.plane.d;
  sample.degenerate = result_.odometry.degenerate;
  result_.window = window_.add(sample);
  return result_;
}

}  // namespace galibr::gpinit
