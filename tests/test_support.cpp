#include "tests/test_support.hpp"

#include <cstdlib>
#include <iostream>
#include <random>
#include <vector>

namespace galibr::test {

namespace {

// Removes the temporary directories a test made once the test has passed; a failed test's
// directories are kept (and named on stderr) so that what it wrote can be inspected.
// Directories made outside any test (suite set-up) go when the test program ends.
class TempDirCleaner : public ::testing::EmptyTestEventListener {
 public:
  void add(const std::filesystem::path& dir, bool inside_test) {
    (inside_test ? test_dirs_ : program_dirs_).push_back(dir);
  }

  void OnTestEnd(const ::testing::TestInfo& info) override {
    if (info.result()->Failed()) {
      for (const auto& d : test_dirs_) std::cerr << "kept the failed test's files: " << d << "\n";
    } else {
      remove(test_dirs_);
    }
    test_dirs_.clear();
  }

  void OnTestProgramEnd(const ::testing::UnitTest&) override {
    remove(test_dirs_);
    remove(program_dirs_);
  }

 private:
  static void remove(std::vector<std::filesystem::path>& dirs) {
    for (const auto& d : dirs) {
      std::error_code ec;
      std::filesystem::remove_all(d, ec);
    }
    dirs.clear();
  }

  std::vector<std::filesystem::path> test_dirs_;
  std::vector<std::filesystem::path> program_dirs_;
};

TempDirCleaner& cleaner() {
  // Owned by gtest's listener list once appended (gtest deletes it at exit).
  static TempDirCleaner* instance = [] {
    auto* c = new TempDirCleaner;
    ::testing::UnitTest::GetInstance()->listeners().Append(c);
    return c;
  }();
  return *instance;
}

}  // namespace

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
  cleaner().add(dir, info != nullptr);
  return dir;
}

}  // namespace galibr::test
