#include "core/refine/time_offset_confound.hpp"

#include <cmath>

namespace galibr::refine {

std::array<double, 3> time_offset_translation_sigma(const std::vector<Vec3>& velocity_camera, double sigma_t_s) {
  std::array<double, 3> out{{0, 0, 0}};
  if (velocity_camera.empty()) return out;
  Vec3 sum_sq = Vec3::Zero();
  for (const Vec3& v : velocity_camera) sum_sq += v.cwiseProduct(v);
  const Vec3 rms = (sum_sq / static_cast<double>(velocity_camera.size())).cwiseSqrt();
  for (int i = 0; i < 3; ++i) out[static_cast<std::size_t>(i)] = std::abs(sigma_t_s) * rms(i);
  return out;
}

}  // namespace galibr::refine
