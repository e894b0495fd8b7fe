#include "drivers/kitti/kitti_calib.hpp"

#include "drivers/io/text_file.hpp"

#include <cmath>
#include <sstream>

namespace galibr::drivers {

KittiCalibFile KittiCalibFile::load(const std::filesystem::path& path) {
  return parse(read_text_file(path), path.string());
}

KittiCalibFile KittiCalibFile::parse(const std::string& text, const std::string& where) {
  KittiCalibFile file;
  file.where_ = where;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon);
    while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
    std::istringstream values(line.substr(colon + 1));
    std::vector<double> numbers;
    std::string token;
    bool numeric = true;
    while (values >> token) {
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0' || !std::isfinite(v)) {
        numeric = false;
        break;
      }
      numbers.push_back(v);
    }
    if (numeric) file.values_[key] = std::move(numbers);
    else file.bad_[key] = line.substr(colon + 1);
  }
  return file;
}

std::vector<double> KittiCalibFile::get(const std::string& key, std::size_t count) const {
  const auto it = values_.find(key);
  if (it == values_.end()) {
    if (bad_.count(key))
      throw InputError(where_, "key '" + key + "' does not hold numbers (expected " +
                                   std::to_string(count) + " values)");
    throw InputError(where_, "missing calibration key '" + key + "' (expected " +
                                 std::to_string(count) + " values)");
  }
  if (it->second.size() != count)
    throw InputError(where_, "key '" + key + "' has " + std::to_string(it->second.size()) +
                                 " values, expected " + std::to_string(count));
  return it->second;
}

Eigen::Matrix<double, 3, 4> KittiCalibFile::matrix3x4(const std::string& key) const {
  const auto v = get(key, 12);
  Eigen::Matrix<double, 3, 4> m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<std::size_t>(4 * r + c)];
  return m;
}

Mat3 KittiCalibFile::matrix3x3(const std::string& key) const {
  const auto v = get(key, 9);
  Mat3 m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = v[static_cast<std::size_t>(3 * r + c)];
  return m;
}

Vec3 KittiCalibFile::vector3(const std::string& key) const {
  const auto v = get(key, 3);
  return Vec3(v[0], v[1], v[2]);
}

RectifiedCamera decompose_projection(const Eigen::Matrix<double, 3, 4>& P, int width, int height,
                                     const std::string& where) {
  const Mat3 K = P.leftCols<3>();
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0) || std::abs(K(1, 0)) > 1e-9 || std::abs(K(2, 0)) > 1e-9 ||
      std::abs(K(2, 1)) > 1e-9 || std::abs(K(2, 2) - 1.0) > 1e-9)
    throw InputError(where, "rectified projection matrix is not of the form K [I | t] with K = "
                            "[fx s cx; 0 fy cy; 0 0 1]");
  RectifiedCamera cam;
  cam.intrinsics.width = width;
  cam.intrinsics.height = height;
  cam.intrinsics.fx = K(0, 0);
  cam.intrinsics.fy = K(1, 1);
  cam.intrinsics.cx = K(0, 2);
  cam.intrinsics.cy = K(1, 2);
  cam.intrinsics.distortion_model = "plumb_bob";
  cam.intrinsics.distortion.clear();  // rectified images: no distortion
  cam.t_rect = K.triangularView<Eigen::Upper>().solve(P.col(3));
  return cam;
}

}  // namespace galibr::drivers
