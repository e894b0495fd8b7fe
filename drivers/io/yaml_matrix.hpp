#pragma once
// 4x4 rigid transforms as YAML lists of lists (row-major), as in the result file and truth.yaml.
#include "core/types.hpp"

#include <yaml-cpp/yaml.h>

#include <string>

namespace galibr::drivers {

// InputError(where, ...) naming `key` unless `node` is 4 rows of 4 finite numbers forming a rigid
// transform (rotation orthonormal to 1e-6 after rounding to the written precision, last row 0 0 0 1).
Isometry3 yaml_to_isometry(const YAML::Node& node, const std::string& key, const std::string& where);
// Block-style emission: "key:\n  - [a, b, c, d]\n ..." with 17 significant digits.
std::string isometry_to_yaml(const std::string& key, const Isometry3& T);

}  // namespace galibr::drivers
