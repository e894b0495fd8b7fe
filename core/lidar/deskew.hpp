#pragma once
// Constant-velocity motion compensation ("deskew") of one sweep.
//
// With the body pose at the reference time t_ref and a constant twist over the sweep (linear velocity
// v_b and angular velocity w, both in the body frame at t_ref), a point p measured at t_ref + tau is,
// in the body frame at t_ref:
//     p_ref = Exp(w * tau) * p + v_b * tau.
// (R(t) = R_ref Exp(w (t - t_ref)), position(t) = position_ref + R_ref v_b (t - t_ref).)
// Exp is evaluated by its Taylor series to 4th order, exact to < 1e-6 rad for |w tau| < 0.2 rad.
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

// Deskews n points in place of out[] (out may alias in).
void deskew(const Eigen::Vector3f* in, const float* tau, std::size_t n, const Eigen::Vector3f& v_body,
            const Eigen::Vector3f& omega, Eigen::Vector3f* out);

}  // namespace galibr::lidar
