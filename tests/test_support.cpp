#include "tests/test_support.hpp"

#include <cstdlib>
#include <random>

namespace galibr::test {

std::filesystem::path shared_data() {
  if (const char* env = std::getenv("GALIBR_SHARED_DATA")) return env;
  return GALIBR_SHARED_DATA;
}

std::filesystem::path binary(const std::string& name) {
  return std::filesystem::path(GALIBR_BIN_DIR) / name;
}

std::filesystem::path temp_dir(const std::string& tag) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = tag;
  if (info) name += std::string("_") + info->test_suite_name() + "_" + info->name();
  for (char& c : name)
    if (c == '/') c = '_';
  std::random_device rd;
  auto dir = std::filesystem::temp_directory_path() / ("galibr_test_" + name + "_" + std::to_string(rd()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace galibr::test
