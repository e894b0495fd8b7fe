#pragma once
// GP-init: the rotation and the lever arm solved jointly from every keyframe motion.
//
// Over one keyframe interval the camera origin moves by (in the LiDAR frame at the interval start)
//   u = p_l + (R_l - I) t_l_c                     (LiDAR motion + turn x lever arm)
// and the camera sees that motion as s R_c_l^T p_c (p_c: SfM step, metric; s: scale correction).
// On a curve the second term turns the camera's motion direction against the LiDAR's by about
// t_forward x curvature. Solving the rotation with t fixed (Wahba) and then t with the rotation fixed
// does not separate the two when every step turns a little: yaw and forward lever arm are then nearly
// one direction of the problem. Here they are one Gauss-Newton problem over
//   [rotation perturbation (3), t_l_c (3), s]
// with the residuals
//   - ground normals  R n_l - n_c                       (rotation; sigma of the plane normals)
//   - turn axes       R a_l - a_c                       (rotation; turns above the axis threshold)
//   - motion direction u^ x (s R^T p_c)^                (rotation and the lever arm across the motion)
//   - motion length   u^ . (s R^T p_c) - |u|            (lever arm along the motion and the scale)
//   - ground rows     a . [t, s] - b                    (height; linearised at the start rotation, held)
// The yaw and the forward lever arm separate where the curvature changes along the window (a straight
// part and a curve, curves of different radius). A direction of [t, s] the data do not observe (the
// Schur complement of the rotation has information below min_info along it) is held at the prior
// (t = 0, s = 1) and gets the prior's variance; the rotation's covariance includes that prior, so a
// yaw that the lever arm can still bias says so in its sigma.
#include "core/gpinit/hand_eye.hpp"
#include "core/types.hpp"

#include <Eigen/Core>

#include <vector>

namespace galibr::gpinit {

struct JointMotionRow {
  RelativeMotion motion;
  double sigma_direction_rad = 0.01;  // angular sigma of the step direction
  double sigma_length_m = 0.02;       // sigma of the step length
};

struct JointGroundRow {  // a . [t_l_c, s] = b
  Eigen::Vector4d a = Eigen::Vector4d::Zero();
  double b = 0;
  double sigma_m = 0.02;
};

struct JointMotionInput {
  Mat3 R_camera_lidar = Mat3::Identity();  // start (from Wahba)
  Vec3 t_lidar_camera = Vec3::Zero();
  double scale = 1;
  std::vector<DirectionPair> normals;  // from = LiDAR normal, to = camera normal
  std::vector<DirectionPair> axes;     // turn axes
  std::vector<JointMotionRow> motions;
  std::vector<JointGroundRow> ground;
  double scale_length_m = 1;  // length at which the scale acts (camera height): one threshold in metres
  // The scale correction held at `scale` (the alternation's) and only step directions used: the
  // velocity directions need no scale, and the step lengths couple the scale with the lateral lever
  // arm on curves (rover_yard: with both on, the scale correction went 0.990 -> 0.977 against a
  // true 0.996 and the height error up by 0.4 cm on average).
  bool solve_scale = false;
  bool step_length_rows = false;
};

struct JointMotionConfig {
  double min_info = 300;       // information (1/m^2, scale at scale_length_m) of an observed direction
  double prior_sigma_m = 0.5;  // lever arm prior sigma along unobserved directions
  double scale_prior_sigma = 0.2;
  double huber_k = 2.0;        // on standardised residuals
  // Floor of a step direction's sigma after re-estimation from the residuals (a monocular SfM step
  // direction is not known better than this; noise-free input would otherwise claim any lever arm
  // its rotations excite).
  double min_direction_sigma_rad = 0.0017;  // 0.1 deg
  // Which directions of the lever arm are solved is decided from turns only: in that decision a
  // motion's tilt (its rotation's component away from the mean LiDAR ground normal) below this is
  // no rotation, and a ground row's normal within this of the mean is the mean (0: off). A planar
  // turn moves the chord's direction with the forward lever arm (x turn) but hardly with the lateral
  // one (on a circular arc not at all: it changes only the chord's length, which the estimate does
  // not use; only changes of curvature within a chord turn its direction), and every ground
  // row sees the lever arm along one normal; the lateral lever arm then reached the solve only
  // through the roll wobble of a legged robot's gait or of rough terrain (0.4-2 deg RMS over 1 s
  // chords on sim quadruped_forest / rover_yard): millimetres against the odometry's and the
  // planes' own errors (lateral 6-14 cm off at sigma 3-8 cm).
  double lever_arm_min_turn_rad = 0;
  // A direction of t that is not solved (held at the prior) gets the prior's variance, not the
  // information of the rows the estimate does not use (step lengths) or whose rotation is no turn.
  bool unsolved_variance_is_prior = false;
  int iterations = 10;
};

struct JointMotionResult {
  bool ok = false;
  Mat3 R_camera_lidar = Mat3::Identity();
  Vec3 t_lidar_camera = Vec3::Zero();
  double scale = 1;
  Mat3 cov_rotation = Mat3::Zero();                     // left perturbation, camera frame (rad^2)
  Eigen::Matrix4d cov_ts = Eigen::Matrix4d::Zero();      // [t_l_c (LiDAR frame), s]
  Mat3 info_t_ground = Mat3::Zero(), info_t_motion = Mat3::Zero();  // per source, t part, LiDAR frame
  int observed_dims = 0;                                 // of [t, s]
  double chi2_per_dof = 0;
};

JointMotionResult solve_joint_motion(const JointMotionInput& input, const JointMotionConfig& config = {});

}  // namespace galibr::gpinit
