#include "drivers/io/yaml_matrix.hpp"

#include "core/geometry/se3.hpp"
#include "drivers/io/input_error.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace galibr::drivers {

YAML::Node load_yaml_mapping(const std::string& text, const std::string& where, const std::string& not_a_mapping) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(where, std::string("malformed YAML: ") + e.what());
  }
  if (!root.IsMap()) throw InputError(where, not_a_mapping);
  return root;
}

Isometry3 yaml_to_isometry(const YAML::Node& node, const std::string& key, const std::string& where) {
  if (!node) throw InputError(where, "missing key '" + key + "' (expected a 4x4 list of lists)");
  if (!node.IsSequence() || node.size() != 4)
    throw InputError(where, "'" + key + "' must be a list of 4 rows of 4 numbers");
  Mat4 M;
  for (std::size_t r = 0; r < 4; ++r) {
    const YAML::Node row = node[r];
    if (!row.IsSequence() || row.size() != 4)
      throw InputError(where, "'" + key + "' row " + std::to_string(r) + " must hold 4 numbers");
    for (std::size_t c = 0; c < 4; ++c) {
      double v = 0;
      try {
        v = row[c].as<double>();
      } catch (const YAML::Exception&) {
        throw InputError(where, "'" + key + "' row " + std::to_string(r) + " holds a non-number");
      }
      if (!std::isfinite(v)) throw InputError(where, "'" + key + "' holds a non-finite value");
      M(static_cast<int>(r), static_cast<int>(c)) = v;
    }
  }
  if (std::abs(M(3, 0)) > 1e-9 || std::abs(M(3, 1)) > 1e-9 || std::abs(M(3, 2)) > 1e-9 ||
      std::abs(M(3, 3) - 1) > 1e-9)
    throw InputError(where, "'" + key + "' last row must be [0, 0, 0, 1]");
  const Mat3 R = M.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0)
    throw InputError(where, "'" + key + "' rotation part is not a rotation matrix (R R^T != I)");
  Isometry3 T = Isometry3::Identity();
  T.linear() = geometry::nearest_rotation(R);
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

std::string isometry_to_yaml(const std::string& key, const Isometry3& T) {
  std::ostringstream o;
  o << std::setprecision(17) << key << ":\n";
  const Mat4 M = T.matrix();
  for (int r = 0; r < 4; ++r) {
    o << "  - [";
    for (int c = 0; c < 4; ++c) o << (c ? ", " : "") << (r == 3 ? (c == 3 ? 1.0 : 0.0) : M(r, c));
    o << "]\n";
  }
  return o.str();
}

}  // namespace galibr::drivers
