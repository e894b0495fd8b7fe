#pragma once
// One LiDAR + camera frame in the layouts of PJLab-ADG's OpenCalib lidar2camera samples:
//  - "json": an image (*.png / *.jpg, not mask.*), one *.pcd, `*-intrinsic.json` (cam_K 3x3,
//    cam_dist 4 or 5 values, img_dist_w / img_dist_h) and `*-extrinsic.json` (sensor_calib 4x4,
//    LiDAR -> camera);
//  - "calib.txt": calib.jpg / calib.png, calib.pcd and calib.txt with lines `K: 9 values`,
//    `D: 4 or 5 values`, `T: 12 values` (3x4 row-major, LiDAR -> camera).
// The extrinsic in these files is the authors' reference, not an independent ground truth; the
// calibrator never reads it (only `galibr frame` uses it, to measure against).
#include "core/types.hpp"
#include "drivers/pcd/pcd_reader.hpp"

#include <opencv2/core.hpp>

#include <filesystem>
#include <string>

namespace galibr::drivers {

struct OpenCalibFrame {
  std::string layout;  // "json" or "calib.txt"
  std::filesystem::path image_path, cloud_path;
  cv::Mat image;
  CameraIntrinsics intrinsics;
  PcdCloud cloud;
  Isometry3 T_camera_lidar_reference = Isometry3::Identity();
};

// Throws InputError naming the file and field when the folder is not one of the layouts above, a
// file is malformed, or the intrinsics' image size differs from the image's.
OpenCalibFrame read_opencalib_frame(const std::filesystem::path& dir);

}  // namespace galibr::drivers
