#pragma once
// Constant-velocity motion compensation ("deskew") of one sweep.
//
// With the body pose at the reference time t_ref and a constant twist over the sweep (linear velocity
// v_b and angular velocity w, both in the body frame at t_ref), a point p measured at t_ref + tau is,
// in the body frame at t_ref:
//     p_ref = Exp(w * tau) * p + v_b * tau.
// (R(t) = R_ref Exp(w (t - t_ref)), position(t) = position_ref + R_ref v_b (t - t_ref).)
// Exp is evaluated by its Taylor series to 4th order, exact to < 1e-6 rad for |w tau| < 0.2 rad.
// With an angular acceleration a over the sweep (w the rate at t_ref), the rotation is taken as
// Exp(w tau + a tau^2 / 2) (first order in the rate's change, which is small within a sweep).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>

namespace galibr::lidar {

inline Eigen::Vector3f deskew_point(const Eigen::Vector3f& p, float tau, const Eigen::Vector3f& v_body,
                                    const Eigen::Vector3f& omega) {
  const Eigen::Vector3f phi = omega * tau;
  const float th2 = phi.squaredNorm();
  const float a = 1.0f - th2 / 6.0f;          // sin(th)/th
  const float b = 0.5f - th2 / 24.0f;         // (1-cos(th))/th^2
  const Eigen::Vector3f c1 = phi.cross(p);
  const Eigen::Vector3f c2 = phi.cross(c1);
  return p + a * c1 + b * c2 + v_body * tau;
}

// The same with a constant angular acceleration alpha over the sweep (omega at the reference time).
inline Eigen::Vector3f deskew_point(const Eigen::Vector3f& p, float tau, const Eigen::Vector3f& v_body,
                                    const Eigen::Vector3f& omega, const Eigen::Vector3f& alpha) {
  const Eigen::Vector3f phi = omega * tau + (0.5f * tau * tau) * alpha;
  const float th2 = phi.squaredNorm();
  const float a = 1.0f - th2 / 6.0f;
  const float b = 0.5f - th2 / 24.0f;
  const Eigen::Vector3f c1 = phi.cross(p);
  const Eigen::Vector3f c2 = phi.cross(c1);
  return p + a * c1 + b * c2 + v_body * tau;
}

// Deskews n points in place of out[] (out may alias in).
void deskew(const Eigen::Vector3f* in, const float* tau, std::size_t n, const Eigen::Vector3f& v_body,
            const Eigen::Vector3f& omega, Eigen::Vector3f* out);
// With a constant angular acceleration alpha over the sweep (omega at the reference time).
inline void deskew(const Eigen::Vector3f* in, const float* tau, std::size_t n, const Eigen::Vector3f& v_body,
                   const Eigen::Vector3f& omega, const Eigen::Vector3f& alpha, Eigen::Vector3f* out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = deskew_point(in[i], tau[i], v_body, omega, alpha);
}

}  // namespace galibr::lidar
