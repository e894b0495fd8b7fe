#include "drivers/kitti/kitti_extrinsic.hpp"

#include "core/geometry/se3.hpp"

#include <cmath>
#include <string>

namespace galibr::drivers {
namespace {

void require_rotation(const Mat3& R, const std::string& where, const std::string& key) {
  if ((R * R.transpose() - Mat3::Identity()).norm() > 1e-4 || std::abs(R.determinant() - 1) > 1e-4)
    throw InputError(where, "'" + key + "' is not a rotation matrix");
}

}  // namespace

Isometry3 kitti_raw_T_camera_lidar(const KittiCalibFile& cam_to_cam, const KittiCalibFile& velo_to_cam,
                                   int camera) {
  const std::string pkey = "P_rect_0" + std::to_string(camera);
  const RectifiedCamera cam = decompose_projection(cam_to_cam.matrix3x4(pkey), 0, 0,
                                                   cam_to_cam.where() + " (" + pkey + ")");
  const Mat3 R_rect = cam_to_cam.matrix3x3("R_rect_00");
  require_rotation(R_rect, cam_to_cam.where(), "R_rect_00");
  const Mat3 R = velo_to_cam.matrix3x3("R");
  require_rotation(R, velo_to_cam.where(), "R");
  const Vec3 T = velo_to_cam.vector3("T");
  // [I | t] * R_rect_00 * [R | T]; the rotation part R_rect*R is re-orthonormalised only to remove
  // the rounding of the 7-digit files (changes it by < 1e-6).
  Isometry3 Tr = Isometry3::Identity();
  Tr.linear() = R;
  Tr.translation() = T;
  Isometry3 Rr = Isometry3::Identity();
  Rr.linear() = R_rect;
  Isometry3 It = Isometry3::Identity();
  It.translation() = cam.t_rect;
  Isometry3 out = It * Rr * Tr;
  out.linear() = geometry::nearest_rotation(out.linear());
  return out;
}

Isometry3 kitti_odometry_T_camera_lidar(const KittiCalibFile& calib, int camera) {
  const std::string pkey = "P" + std::to_string(camera);
  const Eigen::Matrix<double, 3, 4> Tr = calib.matrix3x4("Tr");
  require_rotation(Tr.leftCols<3>(), calib.where(), "Tr");
  const RectifiedCamera cam =
      decompose_projection(calib.matrix3x4(pkey), 0, 0, calib.where() + " (" + pkey + ")");
  Isometry3 out = Isometry3::Identity();
  out.linear() = geometry::nearest_rotation(Tr.leftCols<3>());
  out.translation() = Tr.col(3) + cam.t_rect;
  return out;
}

std::filesystem::path find_kitti_raw_calib_dir(const std::filesystem::path& dir) {
  std::filesystem::path p = std::filesystem::absolute(dir).lexically_normal();
  for (int up = 0; up <= 3 && !p.empty(); ++up) {
    if (std::filesystem::exists(p / "calib_cam_to_cam.txt")) return p;
    if (p == p.parent_path()) break;
    p = p.parent_path();
  }
  return {};
}

}  // namespace galibr::drivers
