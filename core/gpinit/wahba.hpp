#pragma once
// Wahba's problem: the rotation R that best maps a set of weighted unit directions `from` onto
// `to` (to ≈ R·from), solved in closed form by SVD, with the covariance of the left rotation
// perturbation (in the `to` frame) from the directions' angular sigmas.
#include "core/types.hpp"

#include <vector>

namespace galibr::gpinit {

struct DirectionPair {
  Vec3 from = Vec3::UnitX();
  Vec3 to = Vec3::UnitX();
  double sigma_rad = 0.01;  // angular 1-sigma of the pair
};

struct WahbaResult {
  bool ok = false;
  Mat3 R = Mat3::Identity();
  Mat3 covariance = Mat3::Identity() * 1e6;  // of the rotation vector, `to` frame
  double rms_rad = 0;                         // RMS residual angle
};

WahbaResult solve_wahba(const std::vector<DirectionPair>& pairs);

// Angle between R·from and to.
double residual_angle(const Mat3& R, const DirectionPair& pair);

}  // namespace galibr::gpinit
