#pragma once
// YAML helpers shared by the readers (result file, truth.yaml, camera_info): parsing a document into a
// mapping, required typed keys, and 4x4 rigid transforms as lists of lists (row-major). All errors are
// InputError naming `where`.
#include "core/types.hpp"
#include "drivers/io/input_error.hpp"

#include <yaml-cpp/yaml.h>

#include <string>

namespace galibr::drivers {

// Parses `text`; InputError(where, "malformed YAML: ...") when it does not parse and
// InputError(where, not_a_mapping) when the document is not a mapping.
YAML::Node load_yaml_mapping(const std::string& text, const std::string& where, const std::string& not_a_mapping);

// root[key] as T; InputError naming the key when it is missing or has the wrong type.
template <typename T>
T required_yaml(const YAML::Node& root, const std::string& key, const std::string& where) {
  const YAML::Node n = root[key];
  if (!n) throw InputError(where, "missing key '" + key + "'");
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(where, "key '" + key + "' has the wrong type");
  }
}

// InputError(where, ...) naming `key` unless `node` is 4 rows of 4 finite numbers forming a rigid
// transform (rotation orthonormal to 1e-6 after rounding to the written precision, last row 0 0 0 1).
Isometry3 yaml_to_isometry(const YAML::Node& node, const std::string& key, const std::string& where);
// Block-style emission: "key:\n  - [a, b, c, d]\n ..." with 17 significant digits.
std::string isometry_to_yaml(const std::string& key, const Isometry3& T);

}  // namespace galibr::drivers
