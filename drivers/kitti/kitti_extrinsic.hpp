#pragma once
// KITTI ground-truth extrinsics, derived exactly as KITTI defines the projection.
//  Raw:      x_img = P_rect_0k * R_rect_00 * Tr_velo_to_cam * X_velo  (R_rect_00 as 4x4)
//            => T_camk_rect_velo = [I | t] * R_rect_00 * Tr_velo_to_cam,  t = K^-1 * P_rect_0k[:,3]
//  Odometry: x_img = Pk * Tr * X_velo  =>  T_camk_velo = [I | t] * Tr,  t = K^-1 * Pk[:,3]
#include "core/types.hpp"
#include "drivers/kitti/kitti_calib.hpp"

#include <filesystem>

namespace galibr::drivers {

// `cam_to_cam` = calib_cam_to_cam.txt (R_rect_00, P_rect_0k), `velo_to_cam` = calib_velo_to_cam.txt (R, T).
Isometry3 kitti_raw_T_camera_lidar(const KittiCalibFile& cam_to_cam, const KittiCalibFile& velo_to_cam,
                                   int camera);
// `calib` = odometry calib.txt (Pk, Tr).
Isometry3 kitti_odometry_T_camera_lidar(const KittiCalibFile& calib, int camera);

// Folder of a raw drive's calibration: `dir` itself or the nearest parent holding
// calib_cam_to_cam.txt; empty when none (up to 3 levels up).
std::filesystem::path find_kitti_raw_calib_dir(const std::filesystem::path& dir);

}  // namespace galibr::drivers
