#include "drivers/io/camera_info_yaml.hpp"

#include "drivers/io/text_file.hpp"
#include "drivers/io/yaml_matrix.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace galibr::drivers {
namespace {

std::vector<double> matrix_data(const YAML::Node& root, const std::string& key, std::size_t min_count,
                                std::size_t max_count, const std::string& where) {
  const YAML::Node n = root[key];
  if (!n || !n.IsMap()) throw InputError(where, "missing key '" + key + "' (expected {rows, cols, data})");
  const YAML::Node data = n["data"];
  if (!data || !data.IsSequence()) throw InputError(where, "'" + key + ".data' must be a list of numbers");
  std::vector<double> v;
  try {
    for (const auto& x : data) v.push_back(x.as<double>());
  } catch (const YAML::Exception&) {
    throw InputError(where, "'" + key + ".data' must be a list of numbers");
  }
  if (v.size() < min_count || v.size() > max_count)
    throw InputError(where, "'" + key + ".data' has " + std::to_string(v.size()) + " values, expected " +
                                (min_count == max_count ? std::to_string(min_count)
                                                        : std::to_string(min_count) + ".." + std::to_string(max_count)));
  for (double x : v)
    if (!std::isfinite(x)) throw InputError(where, "'" + key + ".data' holds a non-finite value");
  if (n["rows"] && n["cols"]) {
    try {
      const auto rc = static_cast<std::size_t>(n["rows"].as<int>() * n["cols"].as<int>());
      if (rc != v.size())
        throw InputError(where, "'" + key + "': rows*cols = " + std::to_string(rc) + " but data has " +
                                    std::to_string(v.size()) + " values");
    } catch (const YAML::Exception&) {
      throw InputError(where, "'" + key + "': rows/cols must be integers");
    }
  }
  return v;
}

}  // namespace

CameraIntrinsics parse_camera_info_yaml(const std::string& text, const std::string& where) {
  const YAML::Node root = load_yaml_mapping(text, where, "expected a ROS camera_info YAML mapping");
  CameraIntrinsics c;
  c.width = required_yaml<int>(root, "image_width", where);
  c.height = required_yaml<int>(root, "image_height", where);
  if (c.width <= 0 || c.height <= 0) throw InputError(where, "image_width/image_height must be positive");
  const auto K = matrix_data(root, "camera_matrix", 9, 9, where);
  if (!(K[0] > 0) || !(K[4] > 0) || K[3] != 0 || K[6] != 0 || K[7] != 0 || std::abs(K[8] - 1) > 1e-9)
    throw InputError(where, "camera_matrix must be [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  c.fx = K[0];
  c.fy = K[4];
  c.cx = K[2];
  c.cy = K[5];
  c.distortion_model = root["distortion_model"] ? required_yaml<std::string>(root, "distortion_model", where) : "plumb_bob";
  if (c.distortion_model != "plumb_bob" && c.distortion_model != "rational_polynomial" &&
      c.distortion_model != "equidistant" && c.distortion_model != "none")
    throw InputError(where, "distortion_model '" + c.distortion_model +
                                "' unknown (expected plumb_bob, rational_polynomial, equidistant or none)");
  if (root["distortion_coefficients"]) {
    c.distortion = matrix_data(root, "distortion_coefficients", 0, 14, where);
    if (c.distortion_model == "plumb_bob" && !c.distortion.empty() && c.distortion.size() != 5 &&
        c.distortion.size() != 4)
      throw InputError(where, "plumb_bob needs 4 or 5 distortion coefficients");
    if (c.distortion_model == "equidistant" && !c.distortion.empty() && c.distortion.size() != 4)
      throw InputError(where, "equidistant needs 4 distortion coefficients");
  }
  bool all_zero = true;
  for (double d : c.distortion) all_zero = all_zero && d == 0;
  if (all_zero) c.distortion.clear();
  return c;
}

CameraIntrinsics read_camera_info_yaml(const std::filesystem::path& path) {
  return parse_camera_info_yaml(read_text_file(path), path.string());
}

std::string format_camera_info_yaml(const CameraIntrinsics& c, const std::string& camera_name) {
  std::ostringstream o;
  o << std::setprecision(17);
  const auto list = [&](const std::vector<double>& v) {
    o << "[";
    for (std::size_t i = 0; i < v.size(); ++i) o << (i ? ", " : "") << v[i];
    o << "]";
  };
  o << "image_width: " << c.width << "\nimage_height: " << c.height << "\ncamera_name: " << camera_name
    << "\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: ";
  list({c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1});
  std::vector<double> d = c.distortion;
  const std::string model = c.distortion_model.empty() ? "plumb_bob" : c.distortion_model;
  if (d.empty() && model == "plumb_bob") d.assign(5, 0.0);
  o << "\ndistortion_model: " << model << "\ndistortion_coefficients:\n  rows: 1\n  cols: " << d.size()
    << "\n  data: ";
  list(d);
  o << "\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: ";
  list({1, 0, 0, 0, 1, 0, 0, 0, 1});
  o << "\nprojection_matrix:\n  rows: 3\n  cols: 4\n  data: ";
  list({c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0});
  o << "\n";
  return o.str();
}

void write_camera_info_yaml(const std::filesystem::path& path, const CameraIntrinsics& intrinsics,
                            const std::string& camera_name) {
  write_file_atomic(path, format_camera_info_yaml(intrinsics, camera_name));
}

}  // namespace galibr::drivers
