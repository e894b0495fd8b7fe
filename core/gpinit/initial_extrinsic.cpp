#include "core/gpinit/initial_extrinsic.hpp"

#include "core/geometry/se3.hpp"
#include "core/gpinit/hand_eye.hpp"
#include "core/gpinit/joint_motion.hpp"
#include "core/gpinit/keyframe_chords.hpp"
#include "core/gpinit/local_ground.hpp"
#include "core/gpinit/wahba.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace galibr::gpinit {

namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

Vec3 robust_mean_direction(const std::vector<Vec3>& dirs) {
  Vec3 m;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> c;
    for (const auto& d : dirs) c.push_back(d(a));
    m(a) = median_of(c);
  }
  return m.normalized();
}

double angle(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// Least squares H x = g restricted to the well-observed eigen-directions of H (information >=
// min_info); along the others x stays at the prior x0 = [0 0 0 1] (no lever arm, scale 1), which
// is what "unobservable: zero with a large sigma" means. `cov` (optional) gets the covariance:
// 1/lambda on observed directions, the prior's variance on the others. The scale is measured in
// metres at `scale_length_m` (the camera height) so that one threshold in metres applies to all.
Eigen::Vector4d solve_observable(const Eigen::Matrix4d& H_in, const Eigen::Vector4d& g_in, double min_info,
                                 double scale_length_m, Eigen::Matrix4d* cov, const InitialExtrinsicConfig& cfg) {
  const Eigen::Vector4d D(1, 1, 1, scale_length_m);
  const Eigen::Matrix4d H = D.cwiseInverse().asDiagonal() * H_in * D.cwiseInverse().asDiagonal();
  const Eigen::Vector4d g = D.cwiseInverse().asDiagonal() * g_in;
  const Eigen::Vector4d x0(0, 0, 0, scale_length_m);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(H);
  const Eigen::Vector4d r0 = g - H * x0;
  Eigen::Vector4d x = x0;
  Eigen::Matrix4d C = Eigen::Matrix4d::Zero();
  const double prior_s = cfg.scale_prior_sigma * scale_length_m;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector4d v = es.eigenvectors().col(i);
    const double lambda = es.eigenvalues()(i);
    if (lambda >= min_info) {
      x += v * (v.dot(r0) / lambda);
      C += v * v.transpose() / lambda;
    } else {
      C += v * v.transpose() * (v.head<3>().squaredNorm() * cfg.prior_sigma_m * cfg.prior_sigma_m + v(3) * v(3) * prior_s * prior_s);
    }
  }
  if (cov) *cov = D.cwiseInverse().asDiagonal() * C * D.cwiseInverse().asDiagonal();
  return D.cwiseInverse().asDiagonal() * x;
}

}  // namespace

Isometry3 ground_pose(const Vec3& normal, double height, const Vec3& motion) {
  const Vec3 z = normal.normalized();
  Vec3 x = motion - motion.dot(z) * z;
  if (x.norm() < 1e-9) x = (std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()) - z * z.x();
  x.normalize();
  const Vec3 y = z.cross(x);
  Mat3 R_s_g;
  R_s_g.col(0) = x;
  R_s_g.col(1) = y;
  R_s_g.col(2) = z;
  Isometry3 T = Isometry3::Identity();
  T.linear() = R_s_g.transpose();
  T.translation() = Vec3(0, 0, height);
  return T;
}

Isometry3 combine_ground_poses(const Isometry3& T_ground_lidar, const Isometry3& T_ground_camera) {
  return T_ground_camera.inverse() * T_ground_lidar;
}

InitialExtrinsic solve_initial_extrinsic(const std::vector<GpKeyframe>& kfs, const InitialExtrinsicConfig& cfg) {
  InitialExtrinsic out;
  const int n = static_cast<int>(kfs.size());
  out.plane_kept.assign(n, false);
  // Motions over chords of one SfM segment (keyframe_chords.hpp, motion_chord_s; 0: the next
  // keyframe). Over a single 0.1 s step of a walking robot the LiDAR odometry's step direction is
  // off by ~18 deg RMS, over >= 0.5 s chords by < 1 deg; the camera's is within 0.3 deg either way.
  // A chord of m steps shares each step with the m - 1 chords around it: its direction and
  // lever-arm sigmas are inflated by sqrt(m), so that the chords carry about the information of
  // independent steps (non-overlapping chords instead leave 4-5 rows in a 6 s window: measured, no
  // init); a whole-run chord shares no step.
  struct Motion {
    RelativeMotion m;
    bool kept = true;
    double sigma_m = 0.01;
    double overlap = 1;  // sqrt(keyframe steps in the chord): sigma inflation
    int k = 0;           // index of the chord's first keyframe
  };
  std::vector<Motion> motions;
  std::vector<ChordKeyframe> chord_keys(kfs.size());
  for (int k = 0; k < n; ++k) chord_keys[k] = ChordKeyframe{kfs[k].stamp_ns, kfs[k].segment, kfs[k].lidar_step_ok};
  for (const KeyframeChord& c : keyframe_chords(chord_keys, cfg.motion_chord_s)) {
    const int k = c.first, j = c.last;
    Motion mo;
    const Isometry3 dl = kfs[k].T_world_lidar.inverse() * kfs[j].T_world_lidar;
    const Isometry3 dc = kfs[k].T_world_camera.inverse() * kfs[j].T_world_camera;
    mo.m = RelativeMotion{dl.linear(), dl.translation(), dc.linear(), dc.translation()};
    if (dl.translation().norm() < cfg.min_step_m || dc.translation().norm() < 1e-6) continue;
    mo.overlap = c.whole_run ? 1.0 : std::sqrt(static_cast<double>(c.steps()));
    mo.sigma_m = (cfg.step_sigma_m + cfg.step_sigma_rel * dl.translation().norm()) * mo.overlap;
    mo.k = k;
    motions.push_back(mo);
  }
  // Planes: consensus on the camera normals first (wrong planes are tens of degrees off).
  std::vector<int> planes;
  for (int k = 0; k < n; ++k)
    if (kfs[k].camera_plane_ok && kfs[k].lidar_plane_ok) planes.push_back(k);
  if (!planes.empty()) {
    std::vector<Vec3> nc;
    for (int k : planes) nc.push_back(kfs[k].n_c);
    Vec3 center = robust_mean_direction(nc);
    for (int pass = 0; pass < 2; ++pass) {
      Vec3 acc = Vec3::Zero();
      for (int k : planes)
        if (angle(kfs[k].n_c, center) < cfg.consensus_rad) acc += kfs[k].n_c;
      if (acc.norm() > 0) center = acc.normalized();
    }
    for (int k : planes) out.plane_kept[k] = angle(kfs[k].n_c, center) < cfg.consensus_rad;
  }
  auto count_planes = [&] { return static_cast<int>(std::count(out.plane_kept.begin(), out.plane_kept.end(), true)); };
  out.max_turn_rad = 0;
  for (const auto& mo : motions) out.max_turn_rad = std::max(out.max_turn_rad, geometry::so3_log(mo.m.R_l).norm());

  double sig_n = cfg.normal_sigma_rad, sig_v = cfg.motion_sigma_rad;
  Vec3 t_l_c = Vec3::Zero();
  double scale = 1.0;
  Mat3 R = Mat3::Identity();
  Mat3 R_rows = Mat3::Identity();  // the rotation the last pass's ground rows were linearised at
  WahbaResult wr;
  Eigen::Matrix4d cov_x = Eigen::Matrix4d::Identity();
  // A direction of [t_l_c, scale] is solved only when the data make it known to observed_sigma_m
  // (after the keyframe-correlation inflation); the others keep the prior (t = 0, scale = 1).
  const double min_info = cfg.keyframe_correlation / (cfg.observed_sigma_m * cfg.observed_sigma_m);
  Eigen::Matrix3d info_ground = Eigen::Matrix3d::Zero(), info_he = Eigen::Matrix3d::Zero();
  double sig_g = 0.02;
  int ground_rows = 0;
  // LiDAR ground normal/offset where the camera sees the ground (lesson 4: the scan's own plane
  // averages a wider area; road camber or terrain curvature tilts it against the camera's patch).
  // First pass: the scan's plane; later passes: the local plane under the camera's ground points
  // placed with the current estimate.
  std::vector<Vec3> n_loc(n);
  std::vector<double> d_loc(n);
  for (int k = 0; k < n; ++k) { n_loc[k] = kfs[k].n_l; d_loc[k] = kfs[k].d_l; }
  std::vector<GroundIndex> ground_index(n);  // built on first use
  JointMotionResult joint;                    // the joint rotation + lever-arm solve (last iteration)
  // Last pass's ground rows (keyframe, local LiDAR plane, mean camera point): the split-half height.
  struct GroundUsed {
    int k;
    Vec3 n_l, m_c;
    double d_l;
  };
  std::vector<GroundUsed> ground_used;
  for (int iter = 0; iter < cfg.iterations; ++iter) {
    if (iter > 0 && cfg.local_normals) {
      const Mat3 R_l_c = R.transpose();
      for (int k = 0; k < n; ++k) {
        n_loc[k] = kfs[k].n_l;
        d_loc[k] = kfs[k].d_l;
        if (!kfs[k].camera_plane_ok || kfs[k].camera_ground.empty()) continue;
        std::vector<Vec3> pl;
        pl.reserve(kfs[k].camera_ground.size());
        for (const auto& p : kfs[k].camera_ground) pl.push_back(R_l_c * (scale * p) + t_l_c);
        local_plane(kfs[k], ground_index[k], pl, cfg.local_radius_m, cfg.min_local_points, &n_loc[k], &d_loc[k]);
      }
    }
    // --- rotation ---
    std::vector<DirectionPair> pairs;
    for (int k = 0; k < n; ++k)
      if (out.plane_kept[k]) pairs.push_back(DirectionPair{n_loc[k], kfs[k].n_c, sig_n});
    for (const auto& mo : motions)
      if (mo.kept) {
        RelativeMotion m = mo.m;
        m.p_c *= scale;
        pairs.push_back(motion_direction_pair(m, t_l_c, sig_v * mo.overlap));
      }
    std::vector<RelativeMotion> kept_m;
    for (const auto& mo : motions)
      if (mo.kept) kept_m.push_back(mo.m);
    const auto axes = rotation_axis_pairs(kept_m, cfg.min_turn_rad, cfg.axis_sigma_rad_at_1rad);
    out.turns_used = static_cast<int>(axes.size());
    pairs.insert(pairs.end(), axes.begin(), axes.end());
    if (count_planes() < cfg.min_planes) {
      // Name the sensor that lacks the ground: a pair needs both planes, and a LiDAR that sees no
      // ground must not be reported as a camera problem.
      const auto lidar_planes = std::count_if(kfs.begin(), kfs.end(), [](const auto& kf) { return kf.lidar_plane_ok; });
      if (lidar_planes < cfg.min_planes) {
        out.reason_code = ReasonCode::kNoGround;
        out.reason = "LiDAR ground plane found at only " + std::to_string(lidar_planes) + " of " + std::to_string(n) +
                     " keyframes (need " + std::to_string(cfg.min_planes) + ")";
      } else {
        out.reason_code = ReasonCode::kNoCameraGround;
        out.reason = "camera ground plane consistent in only " + std::to_string(count_planes()) + " keyframes (need " +
                     std::to_string(cfg.min_planes) + ")";
      }
      return out;
    }
    if (std::count_if(motions.begin(), motions.end(), [](const Motion& m) { return m.kept; }) < cfg.min_motions) {
      out.reason_code = ReasonCode::kNotEnoughData;
      out.reason = "too few keyframe motions with both sensors (" + std::to_string(motions.size()) + ")";
      return out;
    }
    wr = solve_wahba(pairs);
    if (!wr.ok) {
      out.reason_code = ReasonCode::kDegenerateDirection;
      out.reason = "ground normal and motion directions do not fix the rotation";
      return out;
    }
    R = wr.R;
    // --- consensus on residuals, sigma re-estimation ---
    std::vector<double> rn, rv;
    for (int k = 0; k < n; ++k)
      if (kfs[k].camera_plane_ok && kfs[k].lidar_plane_ok && iter > 0)
        rn.push_back(angle(R * n_loc[k], kfs[k].n_c));
    for (const auto& mo : motions) {
      RelativeMotion m = mo.m;
      m.p_c *= scale;
      rv.push_back(residual_angle(R, motion_direction_pair(m, t_l_c, 1)));
    }
    if (iter > 0) {
      std::vector<double> kept_rn;
      for (int k = 0; k < n; ++k)
        if (out.plane_kept[k]) kept_rn.push_back(angle(R * n_loc[k], kfs[k].n_c));
      const double s = std::max(1.4826 * median_of(kept_rn), 0.1 * cfg.reject_floor_rad);
      const double thr = std::max(cfg.reject_sigmas * s, cfg.reject_floor_rad);
      for (int k = 0; k < n; ++k)
        if (out.plane_kept[k] && angle(R * n_loc[k], kfs[k].n_c) > thr) out.plane_kept[k] = false;
      double s2 = 0;
      int c = 0;
      for (int k = 0; k < n; ++k)
        if (out.plane_kept[k]) { s2 += std::pow(angle(R * n_loc[k], kfs[k].n_c), 2); ++c; }
      if (c > 1) sig_n = std::max(std::sqrt(s2 / (c - 1)), 1e-4);
    }
    {
      const double s = std::max(1.4826 * median_of(rv), 1e-4);
      const double thr = std::max(cfg.reject_sigmas * s, cfg.reject_floor_rad);
      double s2 = 0;
      int c = 0;
      for (std::size_t i = 0; i < motions.size(); ++i) {
        motions[i].kept = rv[i] <= thr;
        if (motions[i].kept) { s2 += rv[i] * rv[i]; ++c; }
      }
      if (c > 1) sig_v = std::max(std::sqrt(s2 / (c - 1)), 1e-4);
    }
    // --- translation and scale: x = [t_l_c, scale] ---
    Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
    Eigen::Vector4d g = Eigen::Vector4d::Zero();
    info_ground.setZero();
    info_he.setZero();
    const Mat3 R_l_c = R.transpose();
    struct Row {
      Eigen::Vector4d a;
      double b;
      double sigma;
      bool ground;
      Vec3 n_l = Vec3::UnitZ(), m_c = Vec3::Zero();  // ground rows: local LiDAR plane, mean camera point
      double d_l = 0;
    };
    std::vector<Row> rows;
    ground_used.clear();
    for (int k = 0; k < n; ++k) {
      if (!out.plane_kept[k] || kfs[k].camera_ground.empty()) continue;
      std::vector<Vec3> pl;
      pl.reserve(kfs[k].camera_ground.size());
      for (const auto& p : kfs[k].camera_ground) pl.push_back(R_l_c * (scale * p) + t_l_c);
      Vec3 nl = kfs[k].n_l;
      double dl = kfs[k].d_l;
      local_plane(kfs[k], ground_index[k], pl, cfg.local_radius_m, cfg.min_local_points, &nl, &dl);
      Vec3 mean_c = Vec3::Zero();
      for (const auto& p : kfs[k].camera_ground) mean_c += p;
      mean_c /= static_cast<double>(kfs[k].camera_ground.size());
      Row r;
      r.a.head<3>() = nl;
      r.a(3) = nl.dot(R_l_c * mean_c);
      r.b = -dl;
      if (cfg.pointwise_ground_rows) {
        std::vector<Vec3> q;
        q.reserve(kfs[k].camera_ground.size());
        for (const auto& p : kfs[k].camera_ground) q.push_back(R_l_c * p);
        Vec3 pn;
        double pnq = 0, pd = 0;
        if (pointwise_ground(kfs[k], ground_index[k], pl, q, cfg.local_radius_m, cfg.min_local_points, &pn, &pnq, &pd)) {
          r.a.head<3>() = pn;
          r.a(3) = pnq;
          r.b = -pd;
        }
      }
      r.sigma = sig_g;
      r.ground = true;
      r.n_l = nl;
      r.d_l = dl;
      r.m_c = mean_c;
      rows.push_back(r);
      ground_used.push_back(GroundUsed{k, nl, mean_c, dl});
    }
    ground_rows = static_cast<int>(rows.size());
    for (const auto& mo : motions) {
      if (!mo.kept) continue;
      Eigen::Matrix<double, 3, 4> A;
      Vec3 b;
      lever_arm_rows(mo.m, R, &A, &b);
      for (int i = 0; i < 3; ++i) rows.push_back(Row{A.row(i).transpose(), b(i), mo.sigma_m, false});
    }
    // The camera's metric scale (the LiDAR-chord scale, pipeline) is corrected from the hand-eye
    // rows' step lengths only. The ground rows do not observe it (only height - camera height x
    // scale, along one direction), so a ground-row bias moved the scale with the height (sim
    // car_rural seed 6: correction 0.9885, 1.9 cm at the camera height): their scale column moves
    // to the known side, at the current scale. Tenth session, h car_rural 1-8 2.93 / 1.30 / 1.11 /
    // 1.18 / 2.64 / 8.53 / 3.40 / 6.02 -> 2.89 / -1.18 / 1.08 / 0.79 / 2.03 / 6.83 / 1.91 / 1.28 cm,
    // KITTI 0.39 -> 0.15 cm.
    for (auto& r : rows)
      if (r.ground) {
        r.b -= r.a(3) * scale;
        r.a(3) = 0;
      }
    // Length at which the scale acts: the camera's mean height (the ground rows' lever on it).
    double scale_length = 0;
    int nh = 0;
    for (int k = 0; k < n; ++k)
      if (out.plane_kept[k]) { scale_length += kfs[k].d_c; ++nh; }
    scale_length = nh ? std::max(0.3, scale_length / nh) : 1.0;
    // IRLS with Huber on the standardised residuals; the ground sigma is re-estimated.
    Eigen::Vector4d x;
    x << t_l_c, scale;
    for (int irls = 0; irls < 4; ++irls) {
      H.setZero();
      g.setZero();
      for (const auto& r : rows) {
        const double s = r.ground ? sig_g : r.sigma;
        const double e = (r.a.dot(x) - r.b) / s;
        const double w = (std::abs(e) <= 2.0 ? 1.0 : 2.0 / std::abs(e)) / (s * s);
        H += w * r.a * r.a.transpose();
        g += w * r.a * r.b;
      }
      x = solve_observable(H, g, min_info, scale_length, nullptr, cfg);
      std::vector<double> eg;
      for (const auto& r : rows)
        if (r.ground) eg.push_back(std::abs(r.a.dot(x) - r.b));
      if (eg.size() > 2) sig_g = std::max(1.4826 * median_of(eg), 0.003);
    }
    t_l_c = x.head<3>();
    scale = x(3);
    // Information per source (t part) and posterior covariance, inflated by the residual scatter
    // of the motion rows and the keyframe correlation.
    double chi2 = 0;
    int nm = 0;
    for (const auto& r : rows) {
      const double s = r.ground ? sig_g : r.sigma;
      const Eigen::Vector3d a3 = r.a.head<3>();
      (r.ground ? info_ground : info_he) += a3 * a3.transpose() / (s * s);
      if (!r.ground) { chi2 += std::pow((r.a.dot(x) - r.b) / s, 2); ++nm; }
    }
    const double mscale = nm > 4 ? std::max(1.0, chi2 / (nm - 4)) : 1.0;
    info_he /= mscale;
    Eigen::Matrix4d Hs = Eigen::Matrix4d::Zero();
    for (const auto& r : rows) {
      const double s = r.ground ? sig_g : r.sigma * std::sqrt(mscale);
      Hs += r.a * r.a.transpose() / (s * s);
    }
    Eigen::Matrix4d cov_unit;
    solve_observable(Hs, Eigen::Vector4d::Zero(), min_info, scale_length, &cov_unit, cfg);
    cov_x = cov_unit * cfg.keyframe_correlation;
    // --- rotation and lever arm jointly (joint_motion.hpp): on a curve, yaw and the forward lever
    // arm are nearly one direction of the problem, which the alternation above does not separate.
    joint = JointMotionResult{};
    R_rows = R;
    if (cfg.joint_lever_arm) {
      JointMotionInput ji;
      ji.R_camera_lidar = R;
      ji.t_lidar_camera = t_l_c;
      ji.scale = scale;
      for (int k = 0; k < n; ++k)
        if (out.plane_kept[k]) ji.normals.push_back(DirectionPair{n_loc[k], kfs[k].n_c, sig_n});
      ji.axes = axes;
      for (const auto& mo : motions)
        if (mo.kept) ji.motions.push_back(JointMotionRow{mo.m, sig_v * mo.overlap, mo.sigma_m * std::sqrt(mscale)});
      for (const auto& r : rows)
        if (r.ground) {
          JointGroundRow jg;
          jg.a = r.a;
          jg.b = r.b;
          jg.sigma_m = sig_g;
          ji.ground.push_back(jg);
        }
      ji.scale_length_m = scale_length;
      JointMotionConfig jc;
      jc.min_info = min_info;
      jc.prior_sigma_m = cfg.prior_sigma_m;
      jc.scale_prior_sigma = cfg.scale_prior_sigma;
      jc.lever_arm_min_turn_rad = cfg.lever_arm_from_turns ? cfg.min_turn_rad : 0.0;
      jc.unsolved_variance_is_prior = cfg.unsolved_variance_is_prior;
      joint = solve_joint_motion(ji, jc);
      // The ground rows were linearised at the alternation's rotation; relinearised at the joint
      // solve's (the far camera points' height follows the rotation) and solved again, so that the
      // height is the one for the rotation reported. The rows still do not drive the rotation.
      for (int pass = 0; cfg.ground_rows_follow_rotation && joint.ok && pass < 3; ++pass) {
        const Mat3 dR = joint.R_camera_lidar.transpose() - R.transpose();
        std::size_t gi = 0;
        for (const auto& r : rows)
          if (r.ground) {
            ji.ground[gi].b = r.b - r.n_l.dot(dR * r.m_c) * scale;
            ++gi;
          }
        ji.R_camera_lidar = joint.R_camera_lidar;
        ji.t_lidar_camera = joint.t_lidar_camera;
        const JointMotionResult again = solve_joint_motion(ji, jc);
        if (!again.ok) break;
        joint = again;
      }
      if (joint.ok) {
        R = joint.R_camera_lidar;
        t_l_c = joint.t_lidar_camera;
        scale = joint.scale;
        cov_x = joint.cov_ts * cfg.keyframe_correlation;
      }
    }
  }
  out.planes_used = count_planes();
  out.planes_rejected = static_cast<int>(std::count_if(kfs.begin(), kfs.end(), [](const GpKeyframe& k) {
                          return k.camera_plane_ok && k.lidar_plane_ok;
                        })) - out.planes_used;
  out.motions_used = static_cast<int>(std::count_if(motions.begin(), motions.end(), [](const Motion& m) { return m.kept; }));
  out.scale_correction = scale;
  out.T_camera_lidar.linear() = R;
  out.T_camera_lidar.translation() = -R * t_l_c;
  // Sigmas in the camera axes (the error metric's axes).
  const Mat3 cov_t = R * cov_x.topLeftCorner<3, 3>() * R.transpose();
  const Mat3 cov_r = (joint.ok ? joint.cov_rotation : wr.covariance) * cfg.keyframe_correlation;
  for (int i = 0; i < 3; ++i) {
    out.sigma[i] = std::sqrt(std::max(0.0, cov_t(i, i)));
    out.sigma[3 + i] = std::sqrt(std::max(0.0, cov_r(i, i)));
  }
  // Source per axis: "motion" is the joint solve's motion rows (hand-eye with the rotation free),
  // "hand-eye" the alternation's rows; "none" = the zero prior (straight motion, or curvature that
  // does not change enough along the window to separate the lever arm from the rotation).
  const Mat3 ig = R * (joint.ok ? joint.info_t_ground : info_ground) * R.transpose();
  const Mat3 ih = R * (joint.ok ? joint.info_t_motion : info_he) * R.transpose();
  const std::string motion_name = joint.ok ? "motion" : "hand-eye";
  // Joint solve: a source observes an axis when its own rows would (sigma with that source's
  // information alone, with the prior, within observed_sigma_m). The diagonals compared below do not
  // work there: the ground's large information along the LiDAR's up leaks into a tilted camera's
  // forward axis and outweighs the motion's that actually observes it.
  auto sigma_alone = [&](const Mat3& info, int i) {
    const Mat3 A = info + Mat3::Identity() / (cfg.prior_sigma_m * cfg.prior_sigma_m);
    return std::sqrt(cfg.keyframe_correlation * A.inverse()(i, i));
  };
  for (int i = 0; i < 3; ++i) {
    if (out.sigma[i] > cfg.observed_sigma_m) { out.translation_source[i] = "none"; continue; }
    if (joint.ok) {
      const bool by_ground = sigma_alone(ig, i) <= cfg.observed_sigma_m;
      const bool by_motion = sigma_alone(ih, i) <= cfg.observed_sigma_m;
      out.translation_source[i] = by_ground == by_motion ? "ground+motion" : (by_ground ? "ground" : "motion");
      continue;
    }
    const double a = ig(i, i), b = ih(i, i);
    if (a > 0.3 * (a + b) && b > 0.3 * (a + b)) out.translation_source[i] = "ground+" + motion_name;
    else out.translation_source[i] = a >= b ? "ground" : motion_name;
  }
  out.quality["gpinit_joint_lever_arm"] = joint.ok ? 1 : 0;
  out.quality["gpinit_joint_observed_dims"] = joint.ok ? joint.observed_dims : -1;
  out.quality["gpinit_joint_chi2_per_dof"] = joint.ok ? joint.chi2_per_dof : -1;
  // Window-mean ground poses of both sensors (the paper's T_g^l, T_g^c), for reporting.
  Vec3 nl = Vec3::Zero(), nc = Vec3::Zero(), vl = Vec3::Zero(), vc = Vec3::Zero();
  double hl = 0, hc = 0;
  for (int k = 0; k < n; ++k)
    if (out.plane_kept[k]) { nl += kfs[k].n_l; nc += kfs[k].n_c; hl += kfs[k].d_l; hc += kfs[k].d_c * scale; }
  for (const auto& mo : motions)
    if (mo.kept) { vl += mo.m.p_l.normalized(); vc += mo.m.p_c.normalized(); }
  if (out.planes_used > 0) {
    out.T_ground_lidar = ground_pose(nl.normalized(), hl / out.planes_used, vl);
    out.T_ground_camera = ground_pose(nc.normalized(), hc / out.planes_used, vc);
  }
  out.quality["gpinit_planes_used"] = out.planes_used;
  out.quality["gpinit_planes_rejected"] = out.planes_rejected;
  out.quality["gpinit_motions_used"] = out.motions_used;
  out.quality["gpinit_turns_used"] = out.turns_used;
  out.quality["gpinit_max_turn_deg"] = geometry::rad2deg(out.max_turn_rad);
  out.quality["gpinit_normal_sigma_deg"] = geometry::rad2deg(sig_n);
  out.quality["gpinit_motion_sigma_deg"] = geometry::rad2deg(sig_v);
  out.quality["gpinit_ground_sigma_m"] = sig_g;
  out.quality["gpinit_ground_rows"] = ground_rows;
  out.quality["gpinit_scale_correction"] = scale;
  out.quality["gpinit_lidar_height_m"] = out.planes_used ? hl / out.planes_used : -1;
  out.quality["gpinit_camera_height_m"] = out.planes_used ? hc / out.planes_used : -1;
  // --- Do both sensors agree on one rigid rotation? (a wrong init must never be carried) ---
  // The consensus and the 3-sigma rejection above are relative to the data's own scatter, so a
  // self-consistent set of wrong pairs (planes through vegetation or rocks, a drifting odometry)
  // survives them. Two checks that do not adapt to the data:
  //  (a) residuals of the kept pairs against absolute bounds: the ground normals of one patch and
  //      the motion directions of one step, seen by two rigidly mounted sensors, agree to the
  //      plane-fit / step-direction noise under the true rotation;
  //  (b) split halves: the rotation solved from the keyframes up to the middle kept plane and
  //      from those after it must agree (a rotation carried by a few keyframes or by drift does not).
  {
    // Split at the middle kept plane, so that each half holds half of the planes (a split by
    // keyframe count can leave one half with no plane, i.e. with only parallel motion directions).
    std::vector<int> kept_planes;
    for (int k = 0; k < n; ++k)
      if (out.plane_kept[k]) kept_planes.push_back(k);
    const int split_k = kept_planes.empty() ? n : kept_planes[kept_planes.size() / 2];
    std::vector<DirectionPair> half[2];
    double s2n = 0, s2v = 0;
    int cn = 0, cv = 0;
    for (int k = 0; k < n; ++k) {
      if (!out.plane_kept[k]) continue;
      const DirectionPair p{n_loc[k], kfs[k].n_c, sig_n};
      s2n += std::pow(residual_angle(R, p), 2);
      ++cn;
      half[k < split_k ? 0 : 1].push_back(p);
    }
    for (const auto& mo : motions) {
      if (!mo.kept) continue;
      RelativeMotion m = mo.m;
      m.p_c *= scale;
      const DirectionPair p = motion_direction_pair(m, t_l_c, sig_v);
      s2v += std::pow(residual_angle(R, p), 2);
      ++cv;
      half[mo.k < split_k ? 0 : 1].push_back(p);
    }
    const double rms_n = cn ? std::sqrt(s2n / cn) : 0, rms_v = cv ? std::sqrt(s2v / cv) : 0;
    out.quality["gpinit_normal_rms_deg"] = geometry::rad2deg(rms_n);
    out.quality["gpinit_motion_rms_deg"] = geometry::rad2deg(rms_v);
    const WahbaResult h0 = solve_wahba(half[0]), h1 = solve_wahba(half[1]);
    const bool halves_ok = h0.ok && h1.ok;
    const Vec3 split_rot = halves_ok ? Vec3(geometry::so3_log(h0.R * h1.R.transpose())) : Vec3::Zero();
    const double split = halves_ok ? split_rot.norm() : -1;
    out.quality["gpinit_split_half_deg"] = split >= 0 ? geometry::rad2deg(split) : -1;
    // Data-driven sigma floors from the same two halves (half their difference; two independent
    // halves of sigma s * sqrt(2) differ by 2 s RMS): the rotation about each camera axis, and the
    // height as the mean signed distance of the camera ground points to the local LiDAR plane under
    // the final solution, first half against second half.
    const Vec3 floor_rot = halves_ok ? Vec3(0.5 * split_rot.cwiseAbs()) : Vec3(-Vec3::Ones());
    double hsum[2] = {0, 0};
    int hcnt[2] = {0, 0};
    const Mat3 R_l_c = R.transpose();
    for (const auto& gu : ground_used) {
      const int h = gu.k < split_k ? 0 : 1;
      hsum[h] += gu.n_l.dot(R_l_c * (scale * gu.m_c) + t_l_c) + gu.d_l;
      ++hcnt[h];
    }
    const double floor_h = hcnt[0] > 0 && hcnt[1] > 0 ? 0.5 * std::abs(hsum[0] / hcnt[0] - hsum[1] / hcnt[1]) : -1;
    for (int i = 0; i < 3; ++i) out.quality["gpinit_floor_rot_" + std::to_string(i) + "_deg"] = floor_rot[i] >= 0 ? geometry::rad2deg(floor_rot[i]) : -1;
    out.quality["gpinit_floor_height_m"] = floor_h;
    // Two heights the data give under other, equally defensible ground models, at the final
    // rotation and scale (their difference from the solved height is an error the formal
    // covariance does not model; both are shared by all keyframes, so they do not average out):
    //  - rows: the mean ground-row residual with the rows at the reported rotation instead of the
    //    one they were solved at (the joint solve moves the rotation; 0.1 deg at 10 m = 1.7 cm);
    //  - pointwise: every camera point against the LiDAR plane at that point alone instead of one
    //    plane through the LiDAR ground under all of them (curved ground, sim car_rural).
    double rows_sum = 0, pw_sum = 0;
    int rows_cnt = 0, pw_cnt = 0;
    for (const auto& gu : ground_used) {
      rows_sum += gu.n_l.dot((R_l_c - R_rows.transpose()) * (scale * gu.m_c));
      ++rows_cnt;
      const GpKeyframe& kf = kfs[gu.k];
      std::vector<Vec3> pl, q;
      pl.reserve(kf.camera_ground.size());
      q.reserve(kf.camera_ground.size());
      for (const auto& p : kf.camera_ground) {
        q.push_back(R_l_c * p);
        pl.push_back(scale * q.back() + t_l_c);
      }
      Vec3 un, pn;
      double ud = 0, pnq = 0, pd = 0;
      Vec3 mean_c = Vec3::Zero();
      for (const auto& p : kf.camera_ground) mean_c += p;
      mean_c /= static_cast<double>(std::max<std::size_t>(kf.camera_ground.size(), 1));
      if (!local_plane(kf, ground_index[gu.k], pl, cfg.local_radius_m, cfg.min_local_points, &un, &ud)) continue;
      if (!pointwise_ground(kf, ground_index[gu.k], pl, q, cfg.local_radius_m, cfg.min_local_points, &pn, &pnq, &pd))
        continue;
      const double r_union = un.dot(R_l_c * (scale * mean_c) + t_l_c) + ud;
      const double r_pw = pn.dot(t_l_c) + pnq * scale + pd;
      pw_sum += r_union - r_pw;
      ++pw_cnt;
    }
    const double model_rows_h = rows_cnt ? std::abs(rows_sum / rows_cnt) : -1;
    const double model_pw_h = pw_cnt >= 3 ? std::abs(pw_sum / pw_cnt) : -1;
    out.quality["gpinit_model_rows_height_m"] = model_rows_h;
    out.quality["gpinit_model_pointwise_height_m"] = model_pw_h;
    if (cfg.sigma_model_height) {
      if (model_rows_h > 0) out.sigma[1] = std::hypot(out.sigma[1], model_rows_h);
      if (model_pw_h > 0) out.sigma[1] = std::hypot(out.sigma[1], model_pw_h);
    }
    // Two rotation-model terms the formal covariance does not hold (shared by all keyframes):
    //  - elevation (reported only): the mean elevation of the camera's step directions over its own
    //    ground normal minus the LiDAR's over its own (rigid sensors agree on it under any extrinsic),
    //    a rotation about the axis across the travel (LiDAR up x travel); it also holds the camera
    //    plane's tilt on curved ground (sim car_rural 6: 0.85 deg for a 0.18 deg error), too wide;
    //  - models: the joint solve's rotation against the alternation's (Wahba) rotation.
    Vec3 nl_loc = Vec3::Zero(), nc_sum = Vec3::Zero(), vl_sum = Vec3::Zero();
    for (int k = 0; k < n; ++k)
      if (out.plane_kept[k]) { nl_loc += n_loc[k]; nc_sum += kfs[k].n_c; }
    double elev_sum = 0;
    int elev_cnt = 0;
    if (nl_loc.norm() > 0 && nc_sum.norm() > 0) {
      nl_loc.normalize();
      nc_sum.normalize();
      for (const auto& mo : motions) {
        if (!mo.kept) continue;
        RelativeMotion m = mo.m;
        m.p_c *= scale;
        const DirectionPair p = motion_direction_pair(m, t_l_c, sig_v);
        elev_sum += std::asin(std::clamp(p.to.dot(nc_sum), -1.0, 1.0)) - std::asin(std::clamp(p.from.dot(nl_loc), -1.0, 1.0));
        vl_sum += p.from;
        ++elev_cnt;
      }
    }
    const double model_elev = elev_cnt >= 3 ? elev_sum / elev_cnt : 0;
    const Vec3 across_l = nl_loc.cross(vl_sum);
    const Vec3 elev_axis = across_l.norm() > 0 ? Vec3(R * across_l.normalized()) : Vec3::Zero();
    const Vec3 model_rot = joint.ok ? Vec3(geometry::so3_log(R * R_rows.transpose())) : Vec3::Zero();
    out.quality["gpinit_model_elevation_deg"] = geometry::rad2deg(model_elev);
    for (int i = 0; i < 3; ++i) {
      out.quality["gpinit_model_elevation_axis_" + std::to_string(i)] = elev_axis[i];
      out.quality["gpinit_model_rotation_" + std::to_string(i) + "_deg"] = geometry::rad2deg(model_rot[i]);
    }
    if (cfg.sigma_model_rotation)
      for (int i = 0; i < 3; ++i) out.sigma[3 + i] = std::hypot(out.sigma[3 + i], model_rot[i]);
    std::string bad;
    char buf[160];
    if (rms_n > cfg.max_normal_rms_rad) {
      std::snprintf(buf, sizeof buf, "ground normals disagree by %.2f deg RMS (bound %.2f)", geometry::rad2deg(rms_n),
                    geometry::rad2deg(cfg.max_normal_rms_rad));
      bad = buf;
    } else if (rms_v > cfg.max_motion_rms_rad) {
      std::snprintf(buf, sizeof buf, "motion directions disagree by %.2f deg RMS (bound %.2f)",
                    geometry::rad2deg(rms_v), geometry::rad2deg(cfg.max_motion_rms_rad));
      bad = buf;
    } else if (split < 0) {
      bad = "one half of the keyframes does not fix the rotation on its own";
    } else if (split > cfg.max_split_half_rad) {
      std::snprintf(buf, sizeof buf, "the two halves of the keyframes give rotations %.2f deg apart (bound %.2f)",
                    geometry::rad2deg(split), geometry::rad2deg(cfg.max_split_half_rad));
      bad = buf;
    }
    if (!bad.empty()) {
      out.ok = false;
      out.reason_code = ReasonCode::kSubsetDisagreement;
      out.reason = "LiDAR and camera do not agree on one rotation: " + bad;
      return out;
    }
  }
  out.ok = true;
  out.reason_code = ReasonCode::kNone;
  out.reason = "GP-init from " + std::to_string(out.planes_used) + " ground planes, " +
               std::to_string(out.motions_used) + " motions, " + std::to_string(out.turns_used) + " turns";
  return out;
}

}  // namespace galibr::gpinit
