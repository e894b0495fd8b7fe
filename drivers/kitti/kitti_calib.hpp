#pragma once
// KITTI calibration text files: one "key: v0 v1 ..." per line (calib.txt, calib_cam_to_cam.txt,
// calib_velo_to_cam.txt). Non-numeric values (calib_time) are kept as text only.
#include "core/types.hpp"
#include "drivers/io/input_error.hpp"

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace galibr::drivers {

class KittiCalibFile {
 public:
  static KittiCalibFile load(const std::filesystem::path& path);
  static KittiCalibFile parse(const std::string& text, const std::string& where);

  bool has(const std::string& key) const { return values_.count(key) != 0; }
  // The values of `key`; InputError naming the file when absent or not `count` numbers.
  std::vector<double> get(const std::string& key, std::size_t count) const;
  Eigen::Matrix<double, 3, 4> matrix3x4(const std::string& key) const;
  Mat3 matrix3x3(const std::string& key) const;
  Vec3 vector3(const std::string& key) const;
  const std::string& where() const { return where_; }

 private:
  std::string where_;
  std::map<std::string, std::vector<double>> values_;
  std::map<std::string, std::string> bad_;  // keys whose values did not parse as numbers
};

// K = P[:, :3] and t = K^-1 * P[:, 3], the exact decomposition P = K [I | t] of a rectified
// projection matrix. Throws InputError (naming `where`) when K is not upper-triangular pinhole.
struct RectifiedCamera {
  CameraIntrinsics intrinsics;
  Vec3 t_rect;  // offset of camera k from the rectified reference camera 0, in camera k's frame
};
RectifiedCamera decompose_projection(const Eigen::Matrix<double, 3, 4>& P, int width, int height,
                                     const std::string& where);

}  // namespace galibr::drivers
