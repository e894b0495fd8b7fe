#include "core/camera/bundle_adjustment.hpp"

#include "core/geometry/se3.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <cmath>

namespace galibr::camera {

namespace {

using Mat23 = Eigen::Matrix<double, 2, 3>;
using Mat26 = Eigen::Matrix<double, 2, 6>;
using Mat66 = Eigen::Matrix<double, 6, 6>;
using Mat63 = Eigen::Matrix<double, 6, 3>;

double huber_cost(double r2, double k) {
  const double r = std::sqrt(r2);
  return r <= k ? r2 : 2 * k * r - k * k;
}

double total_cost(const BaProblem& p, double k) {
  double c = 0;
  for (const auto& o : p.observations) {
    const Vec3 Xc = p.T_cam_world[o.pose] * p.points[o.point];
    if (Xc.z() <= 1e-9) {
      c += huber_cost(1.0, k);
      continue;
    }
    const Eigen::Vector2d r(Xc.x() / Xc.z() - o.xy.x(), Xc.y() / Xc.z() - o.xy.y());
    c += huber_cost(r.squaredNorm(), k);
  }
  return c;
}

}  // namespace

double reprojection_rms_px(const BaProblem& p, double focal_px) {
  if (p.observations.empty()) return 0;
  double s = 0;
  for (const auto& o : p.observations) {
    const Vec3 Xc = p.T_cam_world[o.pose] * p.points[o.point];
    if (Xc.z() <= 1e-9) { s += 1.0; continue; }
    s += Eigen::Vector2d(Xc.x() / Xc.z() - o.xy.x(), Xc.y() / Xc.z() - o.xy.y()).squaredNorm();
  }
  return std::sqrt(s / p.observations.size()) * focal_px;
}

BaSummary bundle_adjust(BaProblem& p, const BundleAdjustmentConfig& cfg) {
  BaSummary sum;
  sum.initial_rms_px = reprojection_rms_px(p, cfg.focal_px);
  const int np = static_cast<int>(p.T_cam_world.size());
  const int nl = static_cast<int>(p.points.size());
  if (p.pose_fixed.size() != p.T_cam_world.size()) p.pose_fixed.assign(np, false);
  std::vector<int> pose_var(np, -1);
  int nvar = 0;
  for (int i = 0; i < np; ++i)
    if (!p.pose_fixed[i]) pose_var[i] = nvar++;
  const double k = cfg.huber_px / cfg.focal_px;
  // Observations grouped by point.
  std::vector<std::vector<int>> by_point(nl);
  for (int i = 0; i < static_cast<int>(p.observations.size()); ++i) by_point[p.observations[i].point].push_back(i);

  double lambda = cfg.initial_lambda;
  double cost = total_cost(p, k);
  for (int it = 0; it < cfg.max_iterations; ++it) {
    sum.iterations = it + 1;
    Eigen::MatrixXd Hpp = Eigen::MatrixXd::Zero(6 * nvar, 6 * nvar);
    Eigen::VectorXd bp = Eigen::VectorXd::Zero(6 * nvar);
    std::vector<Eigen::Matrix3d> Hll(nl, Eigen::Matrix3d::Zero());
    std::vector<Vec3> bl(nl, Vec3::Zero());
    std::vector<Mat63> Hpl(p.observations.size(), Mat63::Zero());
    for (int oi = 0; oi < static_cast<int>(p.observations.size()); ++oi) {
      const auto& o = p.observations[oi];
      const Isometry3& T = p.T_cam_world[o.pose];
      const Vec3 Xc = T * p.points[o.point];
      if (Xc.z() <= 1e-6) continue;
      const double iz = 1.0 / Xc.z();
      const Eigen::Vector2d r(Xc.x() * iz - o.xy.x(), Xc.y() * iz - o.xy.y());
      Mat23 Jproj;
      Jproj << iz, 0, -Xc.x() * iz * iz, 0, iz, -Xc.y() * iz * iz;
      const double rn = r.norm();
      const double w = rn <= k ? 1.0 : k / rn;  // IRLS Huber weight
      const Mat23 Jl = Jproj * T.linear();
      Hll[o.point] += w * Jl.transpose() * Jl;
      bl[o.point] -= w * Jl.transpose() * r;
      const int v = pose_var[o.pose];
      if (v >= 0) {
        Mat26 Jp;
        Jp.leftCols<3>() = Jproj;
        Jp.rightCols<3>() = -Jproj * geometry::skew(Xc);
        Hpp.block<6, 6>(6 * v, 6 * v) += w * Jp.transpose() * Jp;
        bp.segment<6>(6 * v) -= w * Jp.transpose() * r;
        Hpl[oi] = w * Jp.transpose() * Jl;
      }
    }
    bool improved = false;
    for (int attempt = 0; attempt < 6 && !improved; ++attempt) {
      // Damped system, Schur complement on points.
      Eigen::MatrixXd S = Hpp;
      Eigen::VectorXd g = bp;
      for (int i = 0; i < 6 * nvar; ++i) S(i, i) += lambda * (Hpp(i, i) + 1e-9);
      std::vector<Eigen::Matrix3d> Hll_inv(nl);
      for (int j = 0; j < nl; ++j) {
        Eigen::Matrix3d H = Hll[j];
        for (int d = 0; d < 3; ++d) H(d, d) += lambda * H(d, d) + 1e-12;
        Hll_inv[j] = H.inverse();
        if (!Hll_inv[j].allFinite()) Hll_inv[j].setZero();
        const auto& obs = by_point[j];
        for (int a : obs) {
          const int va = pose_var[p.observations[a].pose];
          if (va < 0) continue;
          const Mat63 WaHinv = Hpl[a] * Hll_inv[j];
          g.segment<6>(6 * va) -= WaHinv * bl[j];
          for (int b : obs) {
            const int vb = pose_var[p.observations[b].pose];
            if (vb < 0) continue;
            S.block<6, 6>(6 * va, 6 * vb) -= WaHinv * Hpl[b].transpose();
          }
        }
      }
      Eigen::VectorXd dp = Eigen::VectorXd::Zero(6 * nvar);
      if (nvar > 0) {
        Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
        dp = ldlt.solve(g);
        if (!dp.allFinite()) { lambda *= 10; continue; }
      }
      BaProblem trial = p;
      for (int i = 0; i < np; ++i) {
        const int v = pose_var[i];
        if (v < 0) continue;
        trial.T_cam_world[i] = geometry::se3_exp(dp.segment<6>(6 * v)) * p.T_cam_world[i];
      }
      for (int j = 0; j < nl; ++j) {
        Vec3 rhs = bl[j];
        for (int a : by_point[j]) {
          const int va = pose_var[p.observations[a].pose];
          if (va >= 0) rhs -= Hpl[a].transpose() * dp.segment<6>(6 * va);
        }
        trial.points[j] = p.points[j] + Hll_inv[j] * rhs;
      }
      const double new_cost = total_cost(trial, k);
      if (new_cost < cost) {
        const double rel = (cost - new_cost) / std::max(cost, 1e-30);
        p = std::move(trial);
        cost = new_cost;
        lambda = std::max(lambda / 3, 1e-7);
        improved = true;
        if (rel < 1e-6) it = cfg.max_iterations;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  sum.final_rms_px = reprojection_rms_px(p, cfg.focal_px);
  return sum;
}

}  // namespace galibr::camera
