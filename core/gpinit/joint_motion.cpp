#include "core/gpinit/joint_motion.hpp"

#include "core/geometry/se3.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace galibr::gpinit {

namespace {

using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;
using Mat7 = Eigen::Matrix<double, 7, 7>;
using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;

// Kinds of residual block, for the per-source information.
enum class Block { kRotation, kMotion, kGround };

struct Residuals {
  VecX r;                   // standardised, unweighted
  std::vector<int> start;   // first row of each block
  std::vector<int> size;    // rows of each block
  std::vector<Block> kind;
};

// Standardised residuals at rotation R (camera <- LiDAR) and x = [t_l_c, s].
// dir_factor multiplies every step-direction sigma (re-estimated from the joint's own residuals).
Residuals residuals(const JointMotionInput& in, const Mat3& R, const Vec4& x, double dir_factor) {
  Residuals out;
  std::vector<double> r;
  auto block = [&](Block kind, int rows) {
    out.start.push_back(static_cast<int>(r.size()));
    out.size.push_back(rows);
    out.kind.push_back(kind);
  };
  auto push_pair = [&](const DirectionPair& p) {
    block(Block::kRotation, 3);
    const Vec3 e = (R * p.from.normalized() - p.to.normalized()) / p.sigma_rad;
    for (int i = 0; i < 3; ++i) r.push_back(e(i));
  };
  for (const auto& p : in.normals) push_pair(p);
  for (const auto& p : in.axes) push_pair(p);
  const Vec3 t = x.head<3>();
  const double s = x(3);
  for (const auto& m : in.motions) {
    const Vec3 u = (m.motion.R_l - Mat3::Identity()) * t + m.motion.p_l;
    const Vec3 w = s * (R.transpose() * m.motion.p_c);
    const double nu = u.norm(), nw = w.norm();
    // Two blocks (own Huber weights): the step direction and (optionally) the step length.
    block(Block::kMotion, 3);
    const bool ok = nu > 1e-9 && nw > 1e-9;
    const Vec3 uh = ok ? Vec3(u / nu) : Vec3::Zero();
    const Vec3 dir = ok ? Vec3(uh.cross(w / nw) / (dir_factor * m.sigma_direction_rad)) : Vec3::Zero();
    for (int i = 0; i < 3; ++i) r.push_back(dir(i));
    if (!in.step_length_rows) continue;
    block(Block::kMotion, 1);
    r.push_back(ok ? (uh.dot(w) - nu) / m.sigma_length_m : 0.0);
  }
  for (const auto& g : in.ground) {
    block(Block::kGround, 1);
    r.push_back((g.a.dot(x) - g.b) / g.sigma_m);
  }
  out.r = Eigen::Map<const VecX>(r.data(), static_cast<Eigen::Index>(r.size()));
  return out;
}

// Huber weight per row (one weight for all rows of a block, from the block's norm).
VecX huber_weights(const Residuals& res, double k) {
  VecX w = VecX::Ones(res.r.size());
  for (std::size_t b = 0; b < res.start.size(); ++b) {
    const double e = res.r.segment(res.start[b], res.size[b]).norm();
    if (e > k) w.segment(res.start[b], res.size[b]).setConstant(k / e);
  }
  return w;
}

// Numeric Jacobian of the standardised residuals with respect to [theta (left perturbation of R),
// x scaled by D (x_scaled = D x)]: 7 columns.
MatX jacobian(const JointMotionInput& in, const Mat3& R, const Vec4& x, const Vec4& D, double f) {
  const int rows = static_cast<int>(residuals(in, R, x, f).r.size());
  MatX J(rows, 7);
  for (int c = 0; c < 7; ++c) {
    const double h = 1e-6;
    Mat3 Rp = R, Rm = R;
    Vec4 xp = x, xm = x;
    if (c < 3) {
      Vec3 d = Vec3::Zero();
      d(c) = h;
      Rp = geometry::so3_exp(d) * R;
      Rm = geometry::so3_exp(-d) * R;
    } else {
      xp(c - 3) += h / D(c - 3);
      xm(c - 3) -= h / D(c - 3);
    }
    J.col(c) = (residuals(in, Rp, xp, f).r - residuals(in, Rm, xm, f).r) / (2 * h);
  }
  return J;
}

double prior_variance(const Vec4& v, const JointMotionConfig& cfg, double L) {
  return v.head<3>().squaredNorm() * cfg.prior_sigma_m * cfg.prior_sigma_m +
         v(3) * v(3) * std::pow(cfg.scale_prior_sigma * L, 2);
}

// Robust scale of the standardised step-direction residuals (2-D: the median norm of a unit
// 2-D Gaussian is 1.1774).
double direction_scale(const Residuals& res) {
  std::vector<double> e;
  for (std::size_t b = 0; b < res.start.size(); ++b)
    if (res.kind[b] == Block::kMotion && res.size[b] == 3) e.push_back(res.r.segment(res.start[b], 3).norm());
  if (e.size() < 3) return 1;
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  return e[e.size() / 2] / 1.1774;
}

}  // namespace

JointMotionResult solve_joint_motion(const JointMotionInput& in, const JointMotionConfig& cfg) {
  JointMotionResult out;
  if (in.motions.empty() || in.normals.empty()) return out;
  const double L = std::max(in.scale_length_m, 1e-3);
  const Vec4 D(1, 1, 1, L);
  // Prior, scaled: t = 0, s = 1 (or s held at the input when the scale is not solved).
  const Vec4 x0s(0, 0, 0, L * (in.solve_scale ? 1.0 : in.scale));
  const int nx = in.solve_scale ? 4 : 3;  // solved components of x
  const Vec4 prior_sigma_s(cfg.prior_sigma_m, cfg.prior_sigma_m, cfg.prior_sigma_m, cfg.scale_prior_sigma * L);
  Mat3 R = in.R_camera_lidar;
  Vec4 x;
  x << in.t_lidar_camera, in.scale;
  double f = 1;  // step-direction sigma factor
  // Gauss-Newton over [theta, y] with x_scaled = x0s + B y. with_prior: the prior as rows too.
  auto gauss_newton = [&](const Eigen::Matrix<double, 4, Eigen::Dynamic>& B, bool with_prior) -> bool {
    const int k = static_cast<int>(B.cols());
    VecX y = B.transpose() * (D.cwiseProduct(x) - x0s);  // B is orthonormal
    auto x_of = [&](const VecX& yy) -> Vec4 { return D.cwiseInverse().cwiseProduct(x0s + B * yy); };
    x = x_of(y);
    for (int it = 0; it < cfg.iterations; ++it) {
      const Residuals res = residuals(in, R, x, f);
      const VecX w = huber_weights(res, cfg.huber_k).cwiseSqrt();
      const MatX J7 = jacobian(in, R, x, D, f);
      MatX J(J7.rows(), 3 + k);
      J.leftCols<3>() = J7.leftCols<3>();
      if (k > 0) J.rightCols(k) = J7.rightCols<4>() * B;
      const MatX Jw = w.asDiagonal() * J;
      const VecX rw = w.cwiseProduct(res.r);
      MatX H = Jw.transpose() * Jw;
      VecX g = -Jw.transpose() * rw;
      if (with_prior && k > 0) {
        const Vec4 xs = D.cwiseProduct(x) - x0s;
        const Vec4 ip = prior_sigma_s.cwiseProduct(prior_sigma_s).cwiseInverse();
        H.bottomRightCorner(k, k) += B.transpose() * ip.asDiagonal() * B;
        g.tail(k) -= B.transpose() * ip.cwiseProduct(xs);
      }
      const VecX delta = H.ldlt().solve(g);
      if (!delta.allFinite()) return false;
      R = geometry::so3_exp(delta.head<3>()) * R;
      if (k > 0) y += delta.tail(k);
      x = x_of(y);
      if (delta.head<3>().norm() < 1e-9 && (k == 0 || delta.tail(k).norm() < 1e-7)) break;
    }
    return true;
  };
  // Pass 0: everything free under the weak prior, to measure the step-direction scatter of the joint
  // model (the alternation's scatter includes the bias of the lever arm it could not solve). Then the
  // observed subspace of [t, s] at that scatter, solved with the unobserved directions at the prior.
  // The re-estimated factor never takes a step direction below min_direction_sigma_rad.
  double min_sigma = 1e9;
  for (const auto& m : in.motions) min_sigma = std::min(min_sigma, m.sigma_direction_rad);
  const double f_min = cfg.min_direction_sigma_rad / std::max(min_sigma, 1e-12);
  if (!gauss_newton(Eigen::Matrix4d::Identity().leftCols(nx), true)) return out;
  f = std::max(f_min, f * direction_scale(residuals(in, R, x, f)));
  // The observability decision's input (lever_arm_min_turn_rad): tilts (rotation and ground normal
  // components away from the mean LiDAR ground normal) below the threshold removed; rotations about
  // the normal (turns) kept.
  JointMotionInput in_turns = in;
  if (cfg.lever_arm_min_turn_rad > 0) {
    Vec3 up = Vec3::Zero();
    for (const auto& p : in.normals) up += p.from.normalized();
    up.normalize();
    for (auto& m : in_turns.motions) {
      Vec3 w = geometry::so3_log(m.motion.R_l);
      const Vec3 tilt = w - w.dot(up) * up;
      if (tilt.norm() < cfg.lever_arm_min_turn_rad) w -= tilt;
      m.motion.R_l = geometry::so3_exp(w);
    }
    for (auto& g : in_turns.ground) {
      const Vec3 n = g.a.head<3>();
      const double len = n.norm();
      if (len <= 0 || std::acos(std::clamp(n.dot(up) / len, -1.0, 1.0)) >= cfg.lever_arm_min_turn_rad) continue;
      g.a.head<3>() = len * up;
    }
  }
  Eigen::Matrix<double, 4, Eigen::Dynamic> Vo;  // observed directions of x (scaled)
  for (int pass = 0; pass < 2; ++pass) {
    {
      const Residuals res = residuals(in, R, x, f);
      const VecX w = huber_weights(res, cfg.huber_k);
      const MatX J = w.cwiseSqrt().asDiagonal() * jacobian(in_turns, R, x, D, f);
      const Mat7 H = J.transpose() * J;
      const Mat3 Hrr = H.topLeftCorner<3, 3>();
      Eigen::FullPivLU<Mat3> lu(Hrr);
      if (!lu.isInvertible()) return out;
      Mat4 S = H.bottomRightCorner<4, 4>() - H.bottomLeftCorner<4, 3>() * lu.solve(H.topRightCorner<3, 4>());
      if (!in.solve_scale) {  // s held: its row and column out, so no eigen-direction carries it
        S.row(3).setZero();
        S.col(3).setZero();
      }
      Eigen::SelfAdjointEigenSolver<Mat4> es(S);
      std::vector<int> obs;
      for (int i = 0; i < 4; ++i)
        if (es.eigenvalues()(i) >= cfg.min_info && (in.solve_scale || std::abs(es.eigenvectors()(3, i)) < 0.5))
          obs.push_back(i);
      Vo.resize(4, static_cast<Eigen::Index>(obs.size()));
      for (std::size_t j = 0; j < obs.size(); ++j) Vo.col(static_cast<Eigen::Index>(j)) = es.eigenvectors().col(obs[j]);
    }
    if (!gauss_newton(Vo, false)) return out;
    f = std::max(f_min, f * direction_scale(residuals(in, R, x, f)));
  }
  R = geometry::nearest_rotation(R);
  // Covariance: the data's information plus the prior along the unobserved directions of x.
  // The scale counts as a parameter here even when it is held in the estimate: the ground rows
  // observe height and scale together, and the height's sigma must carry the scale's uncertainty.
  // The held scale came from the alternation's rows, which include the step lengths, so the step
  // length rows are in the covariance even when the estimate does not use them.
  JointMotionInput in_cov = in;
  in_cov.step_length_rows = true;
  const Residuals res = residuals(in_cov, R, x, f);
  const VecX w = huber_weights(res, cfg.huber_k);
  const MatX J = w.cwiseSqrt().asDiagonal() * jacobian(in_cov, R, x, D, f);
  Mat7 H = J.transpose() * J;
  // Directions of [t, s] with Schur information below min_info get the prior's variance.
  {
    Eigen::FullPivLU<Mat3> lu(H.topLeftCorner<3, 3>());
    if (!lu.isInvertible()) return out;
    const Mat4 S = H.bottomRightCorner<4, 4>() - H.bottomLeftCorner<4, 3>() * lu.solve(H.topRightCorner<3, 4>());
    Eigen::SelfAdjointEigenSolver<Mat4> es(S);
    for (int i = 0; i < 4; ++i) {
      if (es.eigenvalues()(i) >= cfg.min_info) continue;
      const Vec4 v = es.eigenvectors().col(i);
      H.bottomRightCorner<4, 4>() += v * v.transpose() / prior_variance(v, cfg, L);
    }
  }
  if (cfg.unsolved_variance_is_prior) {
    // The solved space is t (and s when solved); its directions U outside Vo are held at the prior.
    // In a basis [rotation, U, rest of x], U's information is replaced by what makes U's marginal the
    // prior's and leaves the others' marginal covariance = their covariance given U plus the effect
    // of U's prior through their correlation with U (a yaw the held lever arm can bias keeps that):
    //   H_UU = H_UR H_RR^-1 H_RU + prior^-1   (R: every other parameter).
    Mat4 Q = Mat4::Zero();
    for (int i = 0; i < nx; ++i) Q(i, i) = 1;
    Q -= Vo * Vo.transpose();
    Eigen::SelfAdjointEigenSolver<Mat4> eq(Q);
    std::vector<int> held, rest;
    for (int i = 0; i < 4; ++i) (eq.eigenvalues()(i) >= 0.5 ? held : rest).push_back(i);
    if (!held.empty()) {
      Mat4 E;  // columns: U first, then the rest of x's space
      int c = 0;
      for (int i : held) E.col(c++) = eq.eigenvectors().col(i);
      for (int i : rest) E.col(c++) = eq.eigenvectors().col(i);
      Mat7 B = Mat7::Identity();
      B.bottomRightCorner<4, 4>() = E;
      Mat7 Ht = B.transpose() * H * B;  // order: rotation (3), U (nu), rest (4 - nu)
      const int nu = static_cast<int>(held.size());
      std::vector<int> ri = {0, 1, 2};
      for (int i = 3 + nu; i < 7; ++i) ri.push_back(i);
      const int nr = static_cast<int>(ri.size());
      MatX Hrr(nr, nr), Hur(nu, nr);
      for (int i = 0; i < nr; ++i)
        for (int j = 0; j < nr; ++j) Hrr(i, j) = Ht(ri[i], ri[j]);
      for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nr; ++j) Hur(i, j) = Ht(3 + i, ri[j]);
      Eigen::FullPivLU<MatX> lur(Hrr);
      if (!lur.isInvertible()) return out;
      const MatX Huu = Hur * lur.solve(Hur.transpose());
      for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nu; ++j)
          Ht(3 + i, 3 + j) = Huu(i, j) + (i == j ? 1.0 / prior_variance(E.col(i), cfg, L) : 0.0);
      H = B * Ht * B.transpose();
    }
  }
  Eigen::FullPivLU<Mat7> luH(H);
  if (!luH.isInvertible()) return out;
  const Mat7 C = luH.inverse();
  out.cov_rotation = C.topLeftCorner<3, 3>();
  const Vec4 Di = D.cwiseInverse();
  out.cov_ts = Di.asDiagonal() * C.bottomRightCorner<4, 4>() * Di.asDiagonal();
  for (std::size_t b = 0; b < res.start.size(); ++b) {
    if (res.kind[b] == Block::kRotation) continue;
    const MatX Jt = J.block(res.start[b], 3, res.size[b], 3);
    (res.kind[b] == Block::kGround ? out.info_t_ground : out.info_t_motion) += Jt.transpose() * Jt;
  }
  const double dof = std::max<double>(1.0, static_cast<double>(res.r.size()) - 3 - static_cast<double>(Vo.cols()));
  out.chi2_per_dof = res.r.cwiseProduct(w.cwiseSqrt()).squaredNorm() / dof;
  out.observed_dims = static_cast<int>(Vo.cols());
  out.R_camera_lidar = R;
  out.t_lidar_camera = x.head<3>();
  out.scale = x(3);
  out.ok = R.allFinite() && x.allFinite() && C.allFinite();
  return out;
}

}  // namespace galibr::gpinit
