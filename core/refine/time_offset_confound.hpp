#pragma once
// While the rig moves, a LiDAR-camera time offset dt shifts the LiDAR points in the camera's view by
// v*dt, which edge matching cannot tell from a change of the lever arm: on straight motion the
// translation along the direction of travel and the time offset are one unknown. With the offset
// known to +-sigma_t (time sync, the clock-offset estimator), the translation is known no better
// than the speed times sigma_t along each axis. This is what bounds a calibration on a fast vehicle
// (7.5 m/s * 5 ms = 3.8 cm), however well the edges agree.
#include "core/types.hpp"

#include <array>
#include <vector>

namespace galibr::refine {

// Per camera axis: sigma_t times the RMS of that component of the rig's velocity at the keyframes
// (velocities in the camera frame, m/s). Zeros when no velocity is given.
std::array<double, 3> time_offset_translation_sigma(const std::vector<Vec3>& velocity_camera, double sigma_t_s);

}  // namespace galibr::refine
