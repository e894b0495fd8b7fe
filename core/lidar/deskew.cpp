#include "core/lidar/deskew.hpp"

namespace galibr::lidar {

void deskew(const Eigen::Vector3f* in, const float* tau, std::size_t n, const Eigen::Vector3f& v_body,
            const Eigen::Vector3f& omega, Eigen::Vector3f* out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = deskew_point(in[i], tau[i], v_body, omega);
}

}  // namespace galibr::lidar
